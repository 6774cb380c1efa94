#include "augmented_system.h"

namespace cplslam {

AugmentedSystem::AugmentedSystem(const ProblemMatrices& problem)
    : num_beta_(problem.num_beta), num_poses_(problem.num_poses), matrix_(problem) {
  factor_.analyze(matrix_.lower(), problem.orderings.augmented);
}

bool AugmentedSystem::factorize(const Eigen::VectorXd& d, const void* owner) {
  matrix_.set_shift(d);
  ++factorizations_;
  owner_ = owner;
  ok_ = factor_.factorize(matrix_.lower());
  return ok_;
}

Eigen::MatrixXcd AugmentedSystem::solve_rotation_block(const Eigen::MatrixXcd& b) const {
  const Eigen::Index nb = static_cast<Eigen::Index>(num_beta_);
  if (rhs_.rows() != nb + b.rows() || rhs_.cols() != b.cols()) rhs_ = Eigen::MatrixXcd::Zero(nb + b.rows(), b.cols());
  rhs_.bottomRows(b.rows()) = b;  // the top block stays zero
  return factor_.solve(rhs_).bottomRows(b.rows());
}

}  // namespace cplslam
