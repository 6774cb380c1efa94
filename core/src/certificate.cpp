#include "certificate.h"

#include <Spectra/SymEigsSolver.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "data_matrix.h"
#include "solve_interruption.h"

namespace cplslam {
namespace {

// (S - sigma I)^-1 in the real embedding of C^n as R^2n ([re; im]), for
// Spectra. The inverse is applied by solving K(sigma) [a'; a] = [0; b].
class ShiftedInverseOp {
 public:
  using Scalar = double;
  ShiftedInverseOp(const AugmentedSystem& system, const std::function<bool()>* interrupted)
      : system_(system), interrupted_(interrupted), n_(static_cast<Eigen::Index>(system.num_poses())) {}
  Eigen::Index rows() const { return 2 * n_; }
  Eigen::Index cols() const { return 2 * n_; }
  void perform_op(const double* x_in, double* y_out) const {
    stop_if_interrupted(interrupted_);  // (out of Spectra's compute())
    Eigen::MatrixXcd b(n_, 1);
    for (Eigen::Index k = 0; k < n_; ++k) b(k, 0) = {x_in[k], x_in[n_ + k]};
    const Eigen::MatrixXcd x = system_.solve_rotation_block(b);
    for (Eigen::Index k = 0; k < n_; ++k) {
      y_out[k] = x(k, 0).real();
      y_out[n_ + k] = x(k, 0).imag();
    }
  }

 private:
  const AugmentedSystem& system_;
  const std::function<bool()>* interrupted_;
  Eigen::Index n_;
};

}  // namespace

double s_product_roundoff(double problem_scale, std::size_t n) {
  return 1e1 * std::numeric_limits<double>::epsilon() * problem_scale * std::sqrt(static_cast<double>(n));
}

CertificateChecker::CertificateChecker(const ProblemMatrices& problem, AugmentedSystem& system)
    : problem_(problem), system_(system) {}

bool CertificateChecker::factor_shifted(const Eigen::VectorXd& lambda, double sigma) {
  // K(sigma) has rotation block Q - diag(lambda) - sigma I.
  return system_.factorize(-lambda.array() - sigma, this);
}

bool CertificateChecker::is_positive_definite(const Eigen::VectorXd& lambda, double eta) {
  return factor_shifted(lambda, -eta);
}

MinEigenpair CertificateChecker::min_eigenpair(const Eigen::VectorXd& lambda, double eta,
                                               const std::function<bool()>* interrupted) {
  MinEigenpair out;
  const Eigen::Index n = static_cast<Eigen::Index>(problem_.num_poses);
  // lambda_min(S) >= lambda_min(M) - max(lambda) >= -max(lambda) since M >= 0;
  // so sigma below -max(lambda) always factors. Step down geometrically from
  // -eta to find a shift close below lambda_min (fast Lanczos convergence).
  const double floor_shift = -std::max(lambda.maxCoeff(), eta) * 1.01 - eta;
  double sigma = -2 * eta;
  bool ok = false;
  while (sigma > floor_shift) {
    stop_if_interrupted(interrupted);
    if ((ok = factor_shifted(lambda, sigma))) break;
    sigma *= 4;
  }
  if (!ok) {
    stop_if_interrupted(interrupted);
    sigma = floor_shift;
    if (!factor_shifted(lambda, sigma)) return out;  // M not PSD numerically
  }
  ShiftedInverseOp op(system_, interrupted);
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

SmallestEigenpairs CertificateChecker::smallest_eigenpairs(const DataMatrix& m, const Eigen::VectorXd& lambda,
                                                           double eta, int count,
                                                           const std::function<bool()>& interrupted,
                                                           const Eigen::MatrixXcd* start) {
  constexpr int kExtraVectors = 8;  // past `count`: the last wanted converges at ratio theta_count / theta_p
  constexpr int kMaxIterations = 500;
  constexpr int kMinWarmIterations = 2;  // a direction the start lacks: see below
  SmallestEigenpairs out;
  const Eigen::Index n = static_cast<Eigen::Index>(problem_.num_poses);
  const Eigen::Index wanted = std::min<Eigen::Index>(count, n);
  const Eigen::Index p = std::min<Eigen::Index>(wanted + kExtraVectors, n);
  const double sigma = -2 * eta;
  if (wanted <= 0 || !factor_shifted(lambda, sigma)) return out;
  std::mt19937 random(1);
  std::normal_distribution<double> normal;
  Eigen::MatrixXcd v(n, p);
  for (Eigen::Index j = 0; j < p; ++j)
    for (Eigen::Index i = 0; i < n; ++i) v(i, j) = {normal(random), normal(random)};
  // A warm start replaces the wanted columns only. The random rest keeps a
  // component along every eigenvector, which each iteration amplifies by
  // (theta_p - sigma) / (theta - sigma) against the unwanted ones: huge for
  // a null direction (sigma = -2 eta) after even one, and at least two run.
  // (Even from an invariant subspace missing the wanted ones, round-off
  // along null(S), lifted so, changes the wanted set until all converge:
  // relaxation_exactness_test.)
  const bool warm = start != nullptr && start->rows() == n && start->cols() > 0;
  if (warm) {
    const Eigen::Index w = std::min<Eigen::Index>(wanted, start->cols());
    v.leftCols(w) = start->leftCols(w);
  }
  const int min_iterations = warm ? kMinWarmIterations : 1;
  // Residuals stop at the round-off of S v (as the staircase's gradient does).
  const double floor = s_product_roundoff(problem_.scale, static_cast<std::size_t>(n));
  Eigen::MatrixXcd sv;
  Eigen::VectorXd theta;
  Eigen::VectorXd residuals(wanted);  // of the wanted Ritz pairs, at the last iteration
  while (out.iterations < kMaxIterations) {
    if (interrupted && interrupted()) {
      out.interrupted = true;  // (values and vectors left empty)
      return out;
    }
    ++out.iterations;
    const Eigen::HouseholderQR<Eigen::MatrixXcd> qr(system_.solve_rotation_block(v));  // (S - sigma I)^-1 V
    v = qr.householderQ() * Eigen::MatrixXcd::Identity(n, p);
    sv = m.apply(v) - lambda.asDiagonal() * v;
    Eigen::MatrixXcd h = v.adjoint() * sv;
    h = 0.5 * (h + h.adjoint()).eval();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> ritz(h);
    if (ritz.info() != Eigen::Success) return out;
    theta = ritz.eigenvalues();
    v = v * ritz.eigenvectors();
    sv = sv * ritz.eigenvectors();
    bool done = true;
    for (Eigen::Index j = 0; j < wanted; ++j) {
      residuals(j) = (sv.col(j) - theta(j) * v.col(j)).norm();
      done = done && residuals(j) <= std::max(1e-3 * std::max(std::abs(theta(j)), eta), floor);
    }
    if (done && out.iterations >= min_iterations) {
      out.converged = true;
      break;
    }
  }
  out.values = theta.head(wanted);
  out.residuals = residuals;
  out.basis = std::move(v);
  return out;
}

}  // namespace cplslam
