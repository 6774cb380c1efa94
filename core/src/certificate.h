// Optimality certificate (Lemmas 2-3): S = M - Lambda with
// Lambda = Re ddiag(M Y Y^H). If S + eta I is positive definite then for every
// X feasible for (SDP), <M, X> >= tr(Lambda) - n eta: a lower bound on the
// optimum of (QP) and (SDP).
//
// Test without forming S: by the Schur complement, S + eta I > 0 iff the sparse
// augmented matrix [[Lambda_beta, Theta], [Theta^H, Q - diag(lambda) + eta I]]
// is positive definite (Lambda_beta > 0), decided by one sparse Cholesky.
// Only when it fails is an eigenvector needed (the saddle escape direction);
// it is found by shift-and-invert Lanczos (Spectra) through the same matrix.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "augmented_system.h"
#include "problem_matrices.h"

namespace cplslam {

class DataMatrix;

// Round-off of S V = M V - Lambda V for unit columns, in each column's norm:
// about eps times the heaviest entry of Gamma~ (`problem_scale`) per entry,
// so 10 eps scale sqrt(n). Residuals (the staircase's gradient, an
// eigenpair's) cannot be asked to go below it.
double s_product_roundoff(double problem_scale, std::size_t n);

struct MinEigenpair {
  double value = 0;        // lambda_min(S) estimate
  Eigen::VectorXcd vector; // unit eigenvector (the escape direction)
  bool converged = false;
};

struct SmallestEigenpairs {
  Eigen::VectorXd values;     // increasing
  Eigen::VectorXd residuals;  // ||S v - value v|| of each
  // All the iteration's Ritz vectors (n x (count + extra)), orthonormal, in
  // increasing order of their values: the first `count` are the eigenvectors,
  // the whole a start for the next call on a grown graph (rows extended).
  Eigen::MatrixXcd basis;
  // The eigenvectors: n x count (the basis's first columns).
  auto vectors() const { return basis.leftCols(values.size()); }
  int iterations = 0;
  bool converged = false;
  bool interrupted = false;  // stopped by `interrupted` (not converged)
};

class CertificateChecker {
 public:
  CertificateChecker(const ProblemMatrices& problem, AugmentedSystem& system);

  // True iff S + eta I is positive definite for S = M - diag(lambda).
  bool is_positive_definite(const Eigen::VectorXd& lambda, double eta);

  // Smallest eigenpair of S = M - diag(lambda), assuming it is < -eta (the
  // test above failed). Finds a shift sigma < lambda_min by factorizing
  // K(sigma), then runs Lanczos on (S - sigma I)^-1. `interrupted` (none:
  // never) is asked before each factorization and before each product (one
  // substitution) of the Lanczos run, which takes a median 2.7 ms, up to 12,
  // in refines of M3500c's uncertified maps: once it returns true,
  // SolveInterrupted is thrown (solve_interruption.h).
  MinEigenpair min_eigenpair(const Eigen::VectorXd& lambda, double eta,
                             const std::function<bool()>* interrupted = nullptr);

  // The `count` smallest eigenpairs of S (at most n), assuming S + eta I > 0
  // (is_positive_definite passed): block subspace iteration on
  // (S + 2 eta I)^-1 in complex arithmetic, with Rayleigh-Ritz on S (M applied
  // by `m`), until each residual is at most 1e-3 max(|value|, eta), or the
  // round-off of S v (s_product_roundoff) where that is larger.
  // Not Spectra's Lanczos as above: on C^n's real embedding every eigenvalue
  // of S is double, and a one-vector Krylov method finds one vector per
  // distinct eigenvalue, so it would miss dimensions of a null space.
  // `interrupted`, if given, is asked before each iteration (a few
  // milliseconds apart at M3500c's size): once it returns true, the
  // iteration stops, unconverged. `start` (n rows), if given: its leading
  // `count` columns start the iteration instead of random vectors (the rest
  // stay random, so that a direction the start lacks is still found), and
  // it runs at least kMinWarmIterations (e.g. the last call's basis on a
  // graph grown by a few poses: IncrementalSolver::check_exactness).
  SmallestEigenpairs smallest_eigenpairs(const DataMatrix& m, const Eigen::VectorXd& lambda, double eta,
                                         int count, const std::function<bool()>& interrupted = {},
                                         const Eigen::MatrixXcd* start = nullptr);

 private:
  bool factor_shifted(const Eigen::VectorXd& lambda, double sigma);

  const ProblemMatrices& problem_;
  AugmentedSystem& system_;
};

}  // namespace cplslam
