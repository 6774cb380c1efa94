// The data matrix M~ of (QP), Eq. (14): M = Q - Theta^H Lambda^-1 Theta, the
// Schur complement of Gamma~ onto the rotations. M is dense and never formed:
// it is applied through a sparse Cholesky factorization of Lambda (CHOLMOD).
// Lambda and Theta's rows are in Lambda's fill-reducing order (P Lambda P^T,
// P Theta: M is the same), so CHOLMOD factors and solves without permuting.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <cstddef>
#include <vector>

#include "problem_matrices.h"
#include "sparse_cholesky.h"

namespace cplslam {

class DataMatrix {
 public:
  // Factors Lambda; throws std::runtime_error if it is not positive definite
  // (impossible for a connected graph with positive weights).
  explicit DataMatrix(const ProblemMatrices& problem);

  // M Y for Y in C^{n x r}.
  Eigen::MatrixXcd apply(const Eigen::MatrixXcd& y) const;
  // M itself, n x n, from its products with the identity's columns: for
  // dense checks and tests only (O(n^2) memory).
  Eigen::MatrixXcd dense() const;
  // Translations and landmarks minimizing F for fixed rotations, Eq. (13):
  // beta = -Lambda^-1 Theta z.
  Eigen::VectorXcd recover_beta(const Eigen::VectorXcd& z) const;

  const ProblemMatrices& problem() const { return problem_; }
  std::size_t dimension() const { return problem_.num_poses; }
  long num_products() const { return products_; }

 private:
  const ProblemMatrices& problem_;
  SparseCholesky<double> lambda_factor_;
  mutable long products_ = 0;
  mutable std::vector<std::complex<double>> work_;  // apply()'s Theta Y, row by row
};

}  // namespace cplslam
