// Compressed-column assembly from (row, column, value) terms with duplicates
// summed and rows sorted, as Eigen's setFromTriplets gives, in one counting
// pass by column and an insertion sort per column: these graph matrices hold a
// handful of entries per column, and Eigen's version builds and transposes a
// row-major copy first (two scatters over the whole matrix).
#pragma once

#include <Eigen/SparseCore>
#include <algorithm>
#include <vector>

namespace cplslam {

// Sorts the rows of one column [begin, end) of a compressed matrix's arrays in
// place (insertion sort: these columns hold a handful of entries).
template <typename Scalar, typename Index>
void sort_column_rows(Index begin, Index end, Index* inner, Scalar* value) {
  for (Index a = begin + 1; a < end; ++a) {
    const Index row = inner[a];
    const Scalar v = value[a];
    Index b = a;
    for (; b > begin && inner[b - 1] > row; --b) {
      inner[b] = inner[b - 1];
      value[b] = value[b - 1];
    }
    inner[b] = row;
    value[b] = v;
  }
}

template <typename Scalar, typename Index>
void assemble_columns(Index rows, Index cols, const std::vector<Eigen::Triplet<Scalar, Index>>& terms,
                      Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>* out) {
  out->resize(rows, cols);
  out->resizeNonZeros(static_cast<Index>(terms.size()));
  Index* outer = out->outerIndexPtr();
  Index* inner = out->innerIndexPtr();
  Scalar* value = out->valuePtr();
  std::fill(outer, outer + cols + 1, Index{0});
  for (const auto& t : terms) ++outer[t.col() + 1];
  for (Index c = 0; c < cols; ++c) outer[c + 1] += outer[c];
  std::vector<Index> next(outer, outer + cols);
  for (const auto& t : terms) {
    const Index k = next[static_cast<std::size_t>(t.col())]++;
    inner[k] = t.row();
    value[k] = t.value();
  }
  // Sort each column by row, sum duplicates, and close the gaps they leave.
  Index write = 0;
  for (Index c = 0; c < cols; ++c) {
    const Index begin = outer[c], end = outer[c + 1];
    sort_column_rows(begin, end, inner, value);
    outer[c] = write;
    for (Index a = begin; a < end; ++a) {
      if (write > outer[c] && inner[write - 1] == inner[a]) {
        value[write - 1] += value[a];
      } else {
        inner[write] = inner[a];
        value[write] = value[a];
        ++write;
      }
    }
  }
  outer[cols] = write;
  out->resizeNonZeros(write);
}

}  // namespace cplslam
