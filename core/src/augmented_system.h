// One sparse factorization of the augmented matrix of Gamma~ (see
// AugmentedMatrix), shared by the Appendix C preconditioner (rotation block
// shifted by +delta) and the certificate (shifted by eta - lambda): they use
// the same pattern, so one symbolic analysis and one factor's memory serve
// both. Whoever factors last owns the numeric factor; users re-factor when
// they find someone else's shift in it.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <utility>
#include <vector>

#include "problem_matrices.h"
#include "sparse_cholesky.h"

namespace cplslam {

class AugmentedSystem {
 public:
  explicit AugmentedSystem(const ProblemMatrices& problem);

  // Factors [[Lambda, Theta], [Theta^H, Q + diag(d)]] for `owner`; returns
  // true iff it is positive definite.
  bool factorize(const Eigen::VectorXd& d, const void* owner);
  bool owned_by(const void* owner) const { return owner_ == owner && ok_; }

  // Solves with right-hand side [0; b] and returns the rotation part: the
  // Schur complement's inverse (M + diag(d))^-1 b.
  Eigen::MatrixXcd solve_rotation_block(const Eigen::MatrixXcd& b) const;

  // The halves of a solve by the factor K = L L^H, rows in P K P^T order
  // (AugmentedMatrix::row), for UpdatedPreconditioner: for a sparse
  // right-hand side, and in place on k right-hand sides stored row by row
  // (SparseCholesky::solve_lower_rows; simplicial factors only).
  using SparseVector = SparseCholesky<std::complex<double>>::SparseVector;
  void solve_lower_sparse(const SparseVector& b, SparseVector* x) const { factor_.solve_lower_sparse(b, x); }
  void solve_lower_rows(std::complex<double>* x, long k) const { factor_.solve_lower_rows(x, k); }
  void solve_lower_adjoint_rows(std::complex<double>* x, long k) const { factor_.solve_lower_adjoint_rows(x, k); }
  const AugmentedMatrix& matrix() const { return matrix_; }

  std::size_t num_poses() const { return num_poses_; }
  std::size_t num_landmarks() const { return num_beta_ + 1 - num_poses_; }
  std::size_t size() const { return num_beta_ + num_poses_; }
  int num_factorizations() const { return factorizations_; }
  double factor_flops() const { return factor_.factor_flops(); }
  double factor_nonzeros() const { return factor_.factor_nonzeros(); }
  bool is_simplicial() const { return factor_.is_simplicial(); }

 private:
  std::size_t num_beta_, num_poses_;
  AugmentedMatrix matrix_;
  SparseCholesky<std::complex<double>> factor_;
  mutable Eigen::MatrixXcd rhs_;  // [0; b] workspace of solve_rotation_block
  mutable std::vector<std::complex<double>> rows_;  // the same, row by row (simplicial factors)
  const void* owner_ = nullptr;
  bool ok_ = false;
  int factorizations_ = 0;
};

}  // namespace cplslam
