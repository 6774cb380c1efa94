#include "cholesky_symbolic.h"

#include <complex>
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
  const long* outer = upper.outerIndexPtr();
  const long* inner = upper.innerIndexPtr();
  // Row k of L: walk up from each row i < k of column k until a node already
  // seen for this row; a root met on the way gets k as its parent.
  std::vector<long> seen(static_cast<std::size_t>(n), -1);
  for (long k = n0; k < n; ++k) {
    seen[static_cast<std::size_t>(k)] = k;
    for (long p = outer[k]; p < outer[k + 1]; ++p) {
      for (long j = inner[p]; j < k && seen[static_cast<std::size_t>(j)] != k;) {
        const std::size_t sj = static_cast<std::size_t>(j);
        seen[sj] = k;
        ++count[sj];  // L(k, j) != 0
        if (parent[sj] < 0) parent[sj] = k;
        j = parent[sj];
      }
    }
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
