#include "certificate.h"

#include <Spectra/SymEigsSolver.h>

#include <cmath>

namespace cplslam {
namespace {

// (S - sigma I)^-1 in the real embedding of C^n as R^2n ([re; im]), for
// Spectra. The inverse is applied by solving K(sigma) [a'; a] = [0; b].
class ShiftedInverseOp {
 public:
  using Scalar = double;
  ShiftedInverseOp(const SparseCholesky<std::complex<double>>& factor, Eigen::Index num_beta,
                   Eigen::Index n)
      : factor_(factor), num_beta_(num_beta), n_(n) {}
  Eigen::Index rows() const { return 2 * n_; }
  Eigen::Index cols() const { return 2 * n_; }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(num_beta_ + n_, 1);
    for (Eigen::Index k = 0; k < n_; ++k) rhs(num_beta_ + k, 0) = {x_in[k], x_in[n_ + k]};
    const Eigen::MatrixXcd x = factor_.solve(rhs);
    for (Eigen::Index k = 0; k < n_; ++k) {
      y_out[k] = x(num_beta_ + k, 0).real();
      y_out[n_ + k] = x(num_beta_ + k, 0).imag();
    }
  }

 private:
  const SparseCholesky<std::complex<double>>& factor_;
  Eigen::Index num_beta_, n_;
};

}  // namespace

CertificateChecker::CertificateChecker(const ProblemMatrices& problem)
    : problem_(problem), augmented_(problem) {
  factor_.analyze(augmented_.lower());
}

bool CertificateChecker::factor_shifted(const Eigen::VectorXd& lambda, double sigma) {
  // K(sigma) has rotation block Q - diag(lambda) - sigma I.
  augmented_.set_shift(-lambda.array() - sigma);
  ++factorizations_;
  return factor_.factorize(augmented_.lower());
}

bool CertificateChecker::is_positive_definite(const Eigen::VectorXd& lambda, double eta) {
  return factor_shifted(lambda, -eta);
}

MinEigenpair CertificateChecker::min_eigenpair(const Eigen::VectorXd& lambda, double eta) {
  MinEigenpair out;
  const Eigen::Index n = static_cast<Eigen::Index>(problem_.num_poses);
  // lambda_min(S) >= lambda_min(M) - max(lambda) >= -max(lambda) since M >= 0;
  // so sigma below -max(lambda) always factors. Step down geometrically from
  // -eta to find a shift close below lambda_min (fast Lanczos convergence).
  const double floor_shift = -std::max(lambda.maxCoeff(), eta) * 1.01 - eta;
  double sigma = -2 * eta;
  bool ok = false;
  while (sigma > floor_shift) {
    if ((ok = factor_shifted(lambda, sigma))) break;
    sigma *= 4;
  }
  if (!ok) {
    sigma = floor_shift;
    if (!factor_shifted(lambda, sigma)) return out;  // M not PSD numerically
  }
  ShiftedInverseOp op(factor_, static_cast<Eigen::Index>(problem_.num_beta), n);
  const Eigen::Index ncv = std::min<Eigen::Index>(2 * n, 20);
  Spectra::SymEigsSolver<ShiftedInverseOp> eigs(op, 1, ncv);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestAlge, 1000, 1e-8);
  if (eigs.info() != Spectra::CompInfo::Successful) return out;
  const double mu = eigs.eigenvalues()(0);
  const Eigen::VectorXd v = eigs.eigenvectors().col(0);
  out.value = sigma + 1.0 / mu;
  out.vector.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) out.vector(k) = {v(k), v(n + k)};
  out.vector.normalize();
  out.converged = true;
  return out;
}

}  // namespace cplslam
