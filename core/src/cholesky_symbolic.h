// Symbolic Cholesky factorization of a matrix given by the pattern of its
// upper triangle, eliminated in its natural order (the matrices here are
// stored already permuted: ProblemMatrices). What CHOLMOD's analysis would
// compute (the column counts of L, its flops and nonzeros), but kept: when a
// matrix only grows by trailing rows and columns, the counts of the old ones
// stay valid and only the new rows of L are traced, so the incremental solver
// analyzes each update in time proportional to what it adds.
#pragma once

#include <Eigen/SparseCore>
#include <complex>
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include "subtree_partition.h"

namespace cplslam {

struct CholeskySymbolic {
  std::vector<long> parent;         // elimination tree, -1 at roots
  std::vector<long> column_counts;  // nonzeros of each column of L, diagonal included
  // The pattern of L by rows, what an up-looking numeric factorization
  // visits (UpLookingCholesky): row k holds the columns j < k with
  // L(k, j) != 0 at row_start[k] .. row_start[k + 1] - 1, in topological
  // order (each before its ancestors in the elimination tree), and
  // where L(k, j) sits in column j counted from its diagonal (at 0): column
  // j stores its rows in increasing order, so that offset does not change as
  // later rows are traced. 32-bit: half the memory a kept analysis copies.
  std::vector<int> row_start{0};
  std::vector<int> row_columns, row_offsets;
  double flops = 0;                 // sum of column_counts^2, as CHOLMOD's analysis reports it
  double nonzeros = 0;              // sum of column_counts
  // The rows split for a second thread (subtree_partition.h), from
  // kPartitionFlops on (else null): `partition` balances the
  // factorization's flops, `solve_partition` the solves' entries (SplitWork).
  // An extension leaves the new rows to the rest (after covered) until they
  // are 1/16 of all, then splits anew. Shared and never modified: a factor
  // keeps the splits it was factored with, whatever becomes of this analysis.
  std::shared_ptr<const SubtreePartition> partition, solve_partition;
  static constexpr double kPartitionFlops = 1e5;
  std::size_t size() const { return parent.size(); }
  // Every row traced (not an analysis under way or stopped part way).
  bool complete() const { return row_start.size() == parent.size() + 1; }
};

inline constexpr double kNoFlopsLimit = std::numeric_limits<double>::infinity();

// Extends `symbolic`, valid for the leading symbolic->size() rows and columns
// of `upper` (whose pattern there must not have changed since), to all of
// `upper`: row k of L is the part of the elimination tree reached from the
// rows of column k of `upper` (its row subtree). An empty `symbolic` gives the
// whole analysis. Throws std::invalid_argument if `upper` is smaller, or if
// L would have 2^31 nonzeros or more (the row pattern's 32-bit indices).
// Returns whether L's flops (CholeskySymbolic::flops) are at most
// `max_flops`, and stops as soon as they are known not to be: the counts
// only grow as rows are traced, so a too costly order is told apart after
// about max_flops' worth of tracing, not all of L's. `symbolic` is then an
// analysis stopped part way (not complete() unless the last row passed the
// limit), to be dropped.
template <typename Scalar>
bool extend_symbolic(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>& upper, CholeskySymbolic* symbolic,
                     double max_flops = kNoFlopsLimit);

// The same in pieces, so that an idle re-ordering can stop between them for a
// measurement (StepwiseReordering): traces the rows of L after those traced so
// far until at least `max_entries` entries of L are (at least one row), and
// returns true once all of `upper` is analyzed (then as extend_symbolic leaves
// it: the same analysis, bit for bit). Before that, `symbolic` is an analysis
// under way, to be continued only by this function with the same `upper`.
template <typename Scalar>
bool extend_symbolic_partly(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>& upper,
                            CholeskySymbolic* symbolic, std::size_t max_entries);

extern template bool extend_symbolic(const Eigen::SparseMatrix<double, Eigen::ColMajor, long>&, CholeskySymbolic*,
                                     double);
extern template bool extend_symbolic(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>&,
                                     CholeskySymbolic*, double);
extern template bool extend_symbolic_partly(const Eigen::SparseMatrix<double, Eigen::ColMajor, long>&,
                                            CholeskySymbolic*, std::size_t);
extern template bool extend_symbolic_partly(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>&,
                                            CholeskySymbolic*, std::size_t);

}  // namespace cplslam
