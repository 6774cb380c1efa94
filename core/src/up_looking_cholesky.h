// Numeric LL^H factorization of a pre-permuted sparse symmetric / Hermitian
// matrix, row by row ("up-looking"), on a pattern that CholeskySymbolic
// traced beforehand. Row k of L solves L(0:k, 0:k) conj(L(k, 0:k))^T =
// A(0:k, k) by forward substitution over the columns of row k's pattern, in
// topological order (a column's entries lie above it in the elimination
// tree, so each is final before it is used), and L(k, k) is what is left
// of A(k, k). The pattern is known, so no elimination-tree walk, flag
// clearing or allocation happens per factorization, which is why this
// replaces cholmod_l_factorize for the incremental solver's simplicial
// factors (measured on intel's augmented matrix: 1.6-2.2x less time).
// With the analysis split for two threads (CholeskySymbolic::partition), each
// set of subtrees is factored on its own thread (run_beside) together with
// its columns' share of the rows outside both sets (the rest's and those
// added since the split: their entries in the set's columns, and what those
// subtract from the rest of the row, kept apart per thread), then the
// outside rows' own columns: the same factor and minor() with one thread or
// two, bit for bit; from the unsplit factorization's only by the order in
// which an outside row's terms are summed.
//
// The factor is laid out as CHOLMOD's packed simplicial LL' factor
// (column j at p[j], nz[j] entries, the diagonal first, then rows in
// increasing order), so SparseCholesky's solves read it unchanged.
#pragma once

#include <Eigen/SparseCore>
#include <complex>
#include <memory>
#include <vector>

#include "cholesky_symbolic.h"

namespace cplslam {

template <typename Scalar>
class UpLookingCholesky {
 public:
  using Index = long;
  using SparseMatrix = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>;

  // Lays out L for the pattern of `symbolic`, which every factorize() reads:
  // it must outlive them (not the solves that read the factor after).
  explicit UpLookingCholesky(const CholeskySymbolic& symbolic);

  // Factors `upper` (the upper triangle, compressed, rows sorted, of the
  // pattern analyzed) plus diag(*diagonal_shift) if given. Returns true iff
  // every pivot was positive; otherwise minor() is the first column that was
  // not, and the factor is incomplete.
  bool factorize(const SparseMatrix& upper, const Eigen::VectorXd* diagonal_shift = nullptr);

  Index size() const { return n_; }
  Index minor() const { return minor_; }
  const Index* column_starts() const { return p_.data(); }
  const Index* column_counts() const { return nz_.data(); }
  const Index* row_indices() const { return i_.data(); }
  const Scalar* values() const { return x_.data(); }
  // The split of the rows for this factor's solves (SparseCholesky), taken
  // from the analysis with the factorization's (null if none).
  const SubtreePartition* solve_split() const { return solve_split_.get(); }

 private:
  const CholeskySymbolic& symbolic_;
  Index n_ = 0;
  Index minor_ = 0;
  std::vector<Index> p_, nz_;
  // Row indices and values of L, written by factorize() (Eigen vectors:
  // allocated, not zeroed, as the pattern changes with every update).
  Eigen::Matrix<Index, Eigen::Dynamic, 1> i_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> x_;
  std::vector<Scalar> work_;  // dense row k, zero between factorizations
  std::vector<Scalar> second_work_;  // the same for the second thread's rows (SubtreePartition)
  std::vector<double> inverse_diagonal_;  // 1 / L(j, j) of the columns factored so far
  // The split factorization's rows outside both sets, where each of their
  // pattern's entries spills per set (slot_), what the sets' columns spill.
  std::vector<int> outside_;
  std::vector<long> slot_;
  std::vector<Scalar> spill_[2];
  std::vector<double> spill_diagonal_[2];
  std::shared_ptr<const SubtreePartition> outside_of_;  // the split the four above were laid out for
  std::shared_ptr<const SubtreePartition> split_;        // the split of the last factorization (or null)
  std::shared_ptr<const SubtreePartition> solve_split_;  // its analysis's split for solves (or null)
};

extern template class UpLookingCholesky<double>;
extern template class UpLookingCholesky<std::complex<double>>;

}  // namespace cplslam
