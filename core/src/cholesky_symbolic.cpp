#include "cholesky_symbolic.h"

#include <complex>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace cplslam {

namespace {

// Checks that `symbolic` covers a leading part of `upper` and sizes the
// elimination tree and column counts for all of it; returns that part's size.
template <typename Scalar>
long begin_extension(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>& upper, CholeskySymbolic* symbolic) {
  const long n = upper.cols();
  const long n0 = static_cast<long>(symbolic->size());
  if (upper.rows() != n || n < n0 || !upper.isCompressed())
    throw std::invalid_argument("extend_symbolic: a compressed square matrix of at least " + std::to_string(n0) +
                                " columns is needed, got " + std::to_string(upper.rows()) + " x " +
                                std::to_string(n));
  if (symbolic->row_start.size() != static_cast<std::size_t>(n0) + 1)
    throw std::invalid_argument("extend_symbolic: the row pattern covers " +
                                std::to_string(symbolic->row_start.size() - 1) + " rows, the analysis " +
                                std::to_string(n0));
  symbolic->parent.resize(static_cast<std::size_t>(n), -1);
  symbolic->column_counts.resize(static_cast<std::size_t>(n), 1);
  symbolic->row_start.reserve(static_cast<std::size_t>(n) + 1);
  return n0;
}

// Traces rows from, from + 1, ... of L until all n are, or until at least
// `budget` entries of L have been (at least one row), or until the flops of
// the factor (the sum of squared column counts, which only grows as rows are
// traced) pass `max_added_flops` over what they were at `from`; returns the
// next row.
template <typename Scalar>
long trace_rows(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>& upper, CholeskySymbolic* symbolic,
                long from, std::size_t budget, double max_added_flops = kNoFlopsLimit) {
  const long n = upper.cols();
  std::vector<long>& parent = symbolic->parent;
  std::vector<long>& count = symbolic->column_counts;
  std::vector<int>& row_start = symbolic->row_start;
  std::vector<int>& columns = symbolic->row_columns;
  std::vector<int>& offsets = symbolic->row_offsets;
  const long* outer = upper.outerIndexPtr();
  const long* inner = upper.innerIndexPtr();
  // Row k of L: walk up from each row i < k of column k until a node already
  // seen for this row; a root met on the way gets k as its parent.
  std::vector<long> seen(static_cast<std::size_t>(n), -1);
  // Row k's pattern in topological order (each column before its ancestors,
  // as the factorization needs): each walk's path runs from a node towards
  // the root, and a later path stops below a node of an earlier one, so the
  // paths are listed last one first, each in the order walked.
  std::vector<int> path_columns(static_cast<std::size_t>(n)), path_offsets(static_cast<std::size_t>(n));
  std::vector<std::size_t> path_start;
  std::size_t traced = 0;
  long added_flops = 0;  // (c + 1)^2 - c^2 for each count c raised
  long k = from;
  while (k < n && (k == from || (traced < budget && static_cast<double>(added_flops) <= max_added_flops))) {
    seen[static_cast<std::size_t>(k)] = k;
    std::size_t walked = 0;
    path_start.clear();
    for (long p = outer[k]; p < outer[k + 1]; ++p) {
      path_start.push_back(walked);
      for (long j = inner[p]; j < k && seen[static_cast<std::size_t>(j)] != k;) {
        const std::size_t sj = static_cast<std::size_t>(j);
        seen[sj] = k;
        path_columns[walked] = static_cast<int>(j);
        path_offsets[walked++] = static_cast<int>(count[sj]);
        added_flops += 2 * count[sj] + 1;
        ++count[sj];  // L(k, j) != 0
        if (parent[sj] < 0) parent[sj] = k;
        j = parent[sj];
      }
    }
    const std::size_t at = columns.size();
    if (at + walked > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::invalid_argument("extend_symbolic: L has 2^31 nonzeros or more");
    // Written in place (resize grows geometrically; a range insert per row
    // was 40 % of a whole analysis's instructions).
    columns.resize(at + walked);
    offsets.resize(at + walked);
    int* row_columns = columns.data() + at;
    int* row_offsets = offsets.data() + at;
    std::size_t out = 0;
    for (std::size_t end = walked, q = path_start.size(); q-- > 0; end = path_start[q])
      for (std::size_t t = path_start[q]; t < end; ++t, ++out) {
        row_columns[out] = path_columns[t];
        row_offsets[out] = path_offsets[t];
      }
    row_start.push_back(static_cast<int>(columns.size()));
    traced += walked;
    ++k;
  }
  return k;
}

// Flops, nonzeros and the split for two threads, once every row is traced.
void finish_extension(CholeskySymbolic* symbolic) {
  const long n = static_cast<long>(symbolic->size());
  symbolic->flops = 0;
  symbolic->nonzeros = 0;
  for (const long c : symbolic->column_counts) {
    symbolic->flops += static_cast<double>(c) * static_cast<double>(c);
    symbolic->nonzeros += static_cast<double>(c);
  }
  const std::shared_ptr<const SubtreePartition>& split = symbolic->partition;
  if (symbolic->flops < CholeskySymbolic::kPartitionFlops) {
    symbolic->partition.reset();
    symbolic->solve_partition.reset();
  } else if (split == nullptr || 16 * (n - split->covered) > n) {
    const EliminationForest forest(symbolic->parent);
    const auto fresh = [&](SplitWork work) {
      auto out = std::make_shared<SubtreePartition>(forest.partition(symbolic->column_counts, work));
      count_own_rows(symbolic->row_start, symbolic->row_columns, out.get());
      return out;
    };
    symbolic->partition = fresh(SplitWork::kFactorization);
    symbolic->solve_partition = fresh(SplitWork::kSolve);
  }
}

}  // namespace

template <typename Scalar>
bool extend_symbolic(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>& upper, CholeskySymbolic* symbolic,
                     double max_flops) {
  const long n0 = begin_extension(upper, symbolic);
  // The flops so far: the old columns' (complete for the old rows) and the
  // new columns' diagonals.
  const double flops = symbolic->flops + static_cast<double>(upper.cols() - n0);
  if (trace_rows(upper, symbolic, n0, std::numeric_limits<std::size_t>::max(), max_flops - flops) < upper.cols())
    return false;
  finish_extension(symbolic);
  return symbolic->flops <= max_flops;  // (the last row may have passed it)
}

template <typename Scalar>
bool extend_symbolic_partly(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>& upper,
                            CholeskySymbolic* symbolic, std::size_t max_entries) {
  const long traced_rows = static_cast<long>(symbolic->row_start.size()) - 1;
  long from = traced_rows;
  if (static_cast<long>(symbolic->size()) == traced_rows) {
    from = begin_extension(upper, symbolic);  // not under way: starts one
  } else if (static_cast<long>(symbolic->size()) != upper.cols() || !upper.isCompressed()) {
    throw std::invalid_argument("extend_symbolic_partly: an analysis under way of a matrix with " +
                                std::to_string(symbolic->size()) + " columns, continued with one of " +
                                std::to_string(upper.cols()));
  }
  if (trace_rows(upper, symbolic, from, max_entries) < upper.cols()) return false;
  finish_extension(symbolic);
  return true;
}

template bool extend_symbolic(const Eigen::SparseMatrix<double, Eigen::ColMajor, long>&, CholeskySymbolic*, double);
template bool extend_symbolic(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>&,
                              CholeskySymbolic*, double);
template bool extend_symbolic_partly(const Eigen::SparseMatrix<double, Eigen::ColMajor, long>&, CholeskySymbolic*,
                                     std::size_t);
template bool extend_symbolic_partly(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>&,
                                     CholeskySymbolic*, std::size_t);

}  // namespace cplslam
