#include "data_matrix.h"

#include <stdexcept>

namespace cplslam {
namespace {

using Complex = std::complex<double>;

// out += A Y for a compressed column-major A (a scatter per column of A).
void add_product(const ComplexSparse& a, const Eigen::MatrixXcd& y, Eigen::MatrixXcd& out) {
  const SpIndex* outer = a.outerIndexPtr();
  const SpIndex* inner = a.innerIndexPtr();
  const Complex* value = a.valuePtr();
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    Complex* o = out.col(j).data();
    const Complex* yj = y.col(j).data();
    for (SpIndex c = 0; c < a.outerSize(); ++c) {
      const Complex yc = yj[c];
      for (SpIndex p = outer[c]; p < outer[c + 1]; ++p) o[inner[p]] += value[p] * yc;
    }
  }
}

// out -= A^H X for a compressed column-major A (a dot product per column of A).
void subtract_adjoint_product(const ComplexSparse& a, const Eigen::MatrixXcd& x, Eigen::MatrixXcd& out) {
  const SpIndex* outer = a.outerIndexPtr();
  const SpIndex* inner = a.innerIndexPtr();
  const Complex* value = a.valuePtr();
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    Complex* o = out.col(j).data();
    const Complex* xj = x.col(j).data();
    for (SpIndex c = 0; c < a.outerSize(); ++c) {
      Complex sum = 0;
      for (SpIndex p = outer[c]; p < outer[c + 1]; ++p) sum += std::conj(value[p]) * xj[inner[p]];
      o[c] -= sum;
    }
  }
}

}  // namespace

DataMatrix::DataMatrix(const ProblemMatrices& problem) : problem_(problem) {
  if (problem.num_beta == 0) return;
  lambda_factor_.analyze_prepermuted(problem.lambda_upper, problem.lambda_symbolic);
  if (!lambda_factor_.factorize(problem.lambda_upper))
    throw std::runtime_error("translation block Lambda is not positive definite (graph not connected?)");
}

Eigen::MatrixXcd DataMatrix::apply(const Eigen::MatrixXcd& y) const {
  ++products_;
  Eigen::MatrixXcd out = Eigen::MatrixXcd::Zero(y.rows(), y.cols());
  add_product(problem_.q, y, out);
  if (problem_.num_beta == 0) return out;
  Eigen::MatrixXcd ty = Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(problem_.num_beta), y.cols());
  add_product(problem_.theta, y, ty);
  subtract_adjoint_product(problem_.theta, lambda_factor_.solve_complex(ty), out);
  return out;
}

Eigen::VectorXcd DataMatrix::recover_beta(const Eigen::VectorXcd& z) const {
  if (problem_.num_beta == 0) return Eigen::VectorXcd();
  Eigen::MatrixXcd tz = Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(problem_.num_beta), 1);
  add_product(problem_.theta, z, tz);
  const Eigen::MatrixXcd x = lambda_factor_.solve_complex(tz);
  Eigen::VectorXcd beta(x.rows());
  for (Eigen::Index i = 0; i < beta.size(); ++i) beta(i) = -x(static_cast<Eigen::Index>(problem_.beta_pinv[static_cast<std::size_t>(i)]), 0);
  return beta;
}

}  // namespace cplslam
