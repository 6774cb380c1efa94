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

#include "augmented_system.h"
#include "problem_matrices.h"

namespace cplslam {

struct MinEigenpair {
  double value = 0;        // lambda_min(S) estimate
  Eigen::VectorXcd vector; // unit eigenvector (the escape direction)
  bool converged = false;
};

class CertificateChecker {
 public:
  CertificateChecker(const ProblemMatrices& problem, AugmentedSystem& system);

  // True iff S + eta I is positive definite for S = M - diag(lambda).
  bool is_positive_definite(const Eigen::VectorXd& lambda, double eta);

  // Smallest eigenpair of S = M - diag(lambda), assuming it is < -eta (the
  // test above failed). Finds a shift sigma < lambda_min by factorizing
  // K(sigma), then runs Lanczos on (S - sigma I)^-1.
  MinEigenpair min_eigenpair(const Eigen::VectorXd& lambda, double eta);


 private:
  bool factor_shifted(const Eigen::VectorXd& lambda, double sigma);

  const ProblemMatrices& problem_;
  AugmentedSystem& system_;
};

}  // namespace cplslam
