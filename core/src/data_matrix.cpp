#include "data_matrix.h"

#include <stdexcept>

namespace cplslam {

DataMatrix::DataMatrix(const ProblemMatrices& problem) : problem_(problem) {
  if (problem.num_beta > 0) lambda_factor_.analyze(problem.lambda_lower, problem.orderings.beta);
  if (problem.num_beta > 0 && !lambda_factor_.factorize(problem.lambda_lower))
    throw std::runtime_error("translation block Lambda is not positive definite (graph not connected?)");
}

Eigen::MatrixXcd DataMatrix::apply(const Eigen::MatrixXcd& y) const {
  ++products_;
  Eigen::MatrixXcd out = problem_.q * y;
  if (problem_.num_beta == 0) return out;
  const Eigen::MatrixXcd ty = problem_.theta * y;
  out.noalias() -= problem_.theta_adjoint * lambda_factor_.solve_complex(ty);
  return out;
}

Eigen::VectorXcd DataMatrix::recover_beta(const Eigen::VectorXcd& z) const {
  if (problem_.num_beta == 0) return Eigen::VectorXcd();
  const Eigen::MatrixXcd tz = problem_.theta * z;
  return -lambda_factor_.solve_complex(tz).col(0);
}

}  // namespace cplslam
