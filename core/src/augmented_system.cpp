#include "augmented_system.h"

namespace cplslam {

AugmentedSystem::AugmentedSystem(const ProblemMatrices& problem)
    : num_beta_(problem.num_beta), num_poses_(problem.num_poses), matrix_(problem) {
  factor_.analyze_prepermuted(matrix_.permuted_upper(), problem.augmented_symbolic);
}

bool AugmentedSystem::factorize(const Eigen::VectorXd& d, const void* owner) {
  matrix_.set_shift(d);
  ++factorizations_;
  owner_ = owner;
  // A kept analysis's factorization takes the shift apart; CHOLMOD's needs
  // it written into a copy.
  ok_ = factor_.takes_diagonal_shift() ? factor_.factorize(matrix_.permuted_upper(), &matrix_.diagonal_shift())
                                       : factor_.factorize(matrix_.shifted_upper());
  return ok_;
}

Eigen::MatrixXcd AugmentedSystem::solve_rotation_block(const Eigen::MatrixXcd& b) const {
  // [0; b] in the permuted order: only the rotation rows are ever written, so
  // the others stay zero across calls.
  const Eigen::Index size = static_cast<Eigen::Index>(num_beta_ + num_poses_);
  Eigen::MatrixXcd out(b.rows(), b.cols());
  if (factor_.is_simplicial()) {
    const Eigen::Index k = b.cols();
    rows_.assign(static_cast<std::size_t>(size * k), std::complex<double>(0));
    for (Eigen::Index r = 0; r < b.rows(); ++r)
      for (Eigen::Index c = 0; c < k; ++c) rows_[static_cast<std::size_t>(matrix_.rotation_row(static_cast<std::size_t>(r)) * k + c)] = b(r, c);
    factor_.solve_rows(rows_.data(), k);
    for (Eigen::Index r = 0; r < b.rows(); ++r)
      for (Eigen::Index c = 0; c < k; ++c) out(r, c) = rows_[static_cast<std::size_t>(matrix_.rotation_row(static_cast<std::size_t>(r)) * k + c)];
    return out;
  }
  if (rhs_.rows() != size || rhs_.cols() != b.cols()) rhs_ = Eigen::MatrixXcd::Zero(size, b.cols());
  for (Eigen::Index k = 0; k < b.rows(); ++k) rhs_.row(matrix_.rotation_row(static_cast<std::size_t>(k))) = b.row(k);
  const Eigen::MatrixXcd x = factor_.solve(rhs_);
  for (Eigen::Index k = 0; k < b.rows(); ++k) out.row(k) = x.row(matrix_.rotation_row(static_cast<std::size_t>(k)));
  return out;
}

}  // namespace cplslam
