// One sparse factorization of the augmented matrix of Gamma~ (see
// AugmentedMatrix), shared by the Appendix C preconditioner (rotation block
// shifted by +delta) and the certificate (shifted by eta - lambda): they use
// the same pattern, so one symbolic analysis and one factor's memory serve
// both. Whoever factors last owns the numeric factor; users re-factor when
// they find someone else's shift in it.
#pragma once

#include <Eigen/Core>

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

  std::size_t num_poses() const { return num_poses_; }
  int num_factorizations() const { return factorizations_; }
  double factor_flops() const { return factor_.factor_flops(); }

 private:
  std::size_t num_beta_, num_poses_;
  AugmentedMatrix matrix_;
  SparseCholesky<std::complex<double>> factor_;
  mutable Eigen::MatrixXcd rhs_;  // [0; b] workspace of solve_rotation_block
  const void* owner_ = nullptr;
  bool ok_ = false;
  int factorizations_ = 0;
};

}  // namespace cplslam
