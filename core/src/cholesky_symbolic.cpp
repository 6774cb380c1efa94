#include "cholesky_symbolic.h"

#include <complex>
#include <limits>
#include <utility>
#include <stdexcept>
#include <string>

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
  // as the factorization needs): every walk's path is pushed reversed on a
  // stack that grows down from the end, so a later path, which joins an
  // earlier one below the node it stopped at, comes before it.
  std::vector<std::pair<int, int>> path, stack(static_cast<std::size_t>(n));  // (column, offset)
  for (long k = n0; k < n; ++k) {
    seen[static_cast<std::size_t>(k)] = k;
    std::size_t top = stack.size();
    for (long p = outer[k]; p < outer[k + 1]; ++p) {
      path.clear();
      for (long j = inner[p]; j < k && seen[static_cast<std::size_t>(j)] != k;) {
        const std::size_t sj = static_cast<std::size_t>(j);
        seen[sj] = k;
        path.emplace_back(static_cast<int>(j), static_cast<int>(count[sj]));
        ++count[sj];  // L(k, j) != 0
        if (parent[sj] < 0) parent[sj] = k;
        j = parent[sj];
      }
      for (auto it = path.rbegin(); it != path.rend(); ++it) stack[--top] = *it;
    }
    if (static_cast<long>(columns.size() + stack.size() - top) > std::numeric_limits<int>::max())
      throw std::invalid_argument("extend_symbolic: L has 2^31 nonzeros or more");
    for (std::size_t t = top; t < stack.size(); ++t) {
      columns.push_back(stack[t].first);
      offsets.push_back(stack[t].second);
    }
    row_start.push_back(static_cast<int>(columns.size()));
  }
  symbolic->flops = 0;
  symbolic->nonzeros = 0;
  for (const long c : count) {
    symbolic->flops += static_cast<double>(c) * static_cast<double>(c);
    symbolic->nonzeros += static_cast<double>(c);
  }
}

template void extend_symbolic(const Eigen::SparseMatrix<double, Eigen::ColMajor, long>&, CholeskySymbolic*);
template void extend_symbolic(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>&,
                              CholeskySymbolic*);

}  // namespace cplslam
