#include "cholesky_symbolic.h"

#include <complex>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace cplslam {

template <typename Scalar>
void extend_symbolic(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>& upper, CholeskySymbolic* symbolic) {
  const long n = upper.cols();
  const long n0 = static_cast<long>(symbolic->size());
  if (upper.rows() != n || n < n0 || !upper.isCompressed())
    throw std::invalid_argument("extend_symbolic: a compressed square matrix of at least " + std::to_string(n0) +
                                " columns is needed, got " + std::to_string(upper.rows()) + " x " +
                                std::to_string(n));
  std::vector<long>& parent = symbolic->parent;
  std::vector<long>& count = symbolic->column_counts;
  parent.resize(static_cast<std::size_t>(n), -1);
  count.resize(static_cast<std::size_t>(n), 1);
  std::vector<int>& row_start = symbolic->row_start;
  std::vector<int>& columns = symbolic->row_columns;
  std::vector<int>& offsets = symbolic->row_offsets;
  if (row_start.size() != static_cast<std::size_t>(n0) + 1)
    throw std::invalid_argument("extend_symbolic: the row pattern covers " + std::to_string(row_start.size() - 1) +
                                " rows, the analysis " + std::to_string(n0));
  row_start.reserve(static_cast<std::size_t>(n) + 1);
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
  for (long k = n0; k < n; ++k) {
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
  }
  symbolic->flops = 0;
  symbolic->nonzeros = 0;
  for (const long c : count) {
    symbolic->flops += static_cast<double>(c) * static_cast<double>(c);
    symbolic->nonzeros += static_cast<double>(c);
  }
  std::shared_ptr<const SubtreePartition>& split = symbolic->partition;
  if (symbolic->flops < CholeskySymbolic::kPartitionFlops) {
    split.reset();
  } else if (split == nullptr || 16 * (n - split->covered) > n) {
    auto fresh = std::make_shared<SubtreePartition>(partition_subtrees(parent, count));
    count_own_rows(row_start, columns, fresh.get());
    split = std::move(fresh);
  }
}

template void extend_symbolic(const Eigen::SparseMatrix<double, Eigen::ColMajor, long>&, CholeskySymbolic*);
template void extend_symbolic(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>&,
                              CholeskySymbolic*);

}  // namespace cplslam
