// Compressed-column assembly from (row, column, value) terms with duplicates
// summed and rows sorted, as Eigen's setFromTriplets gives, in one counting
// pass by column and an insertion sort per column: these graph matrices hold a
// handful of entries per column, and Eigen's version builds and transposes a
// row-major copy first (two scatters over the whole matrix).
#pragma once

#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>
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

// *out = a + b for compressed matrices with sorted rows, where a (at most
// b's size) holds the leading rows and columns: one merge per column, no
// sorting (how the incremental solver adds new measurements' terms to the
// kept matrices). `out` must be neither `a` nor `b`. Returns the first of a's
// columns whose pattern b extends (a.cols() if b only adds to a's entries
// there): the leading columns before it keep their pattern.
template <typename Scalar, typename Index>
Index add_compressed(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>& a,
                    const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>& b,
                    Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>* out) {
  if (a.rows() > b.rows() || a.cols() > b.cols() || !a.isCompressed() || !b.isCompressed())
    throw std::logic_error("add_compressed: the first matrix must be compressed and fit in the second");
  const Index cols = b.cols();
  out->resize(b.rows(), cols);
  out->resizeNonZeros(a.nonZeros() + b.nonZeros());
  const Index *ao = a.outerIndexPtr(), *ai = a.innerIndexPtr(), *bo = b.outerIndexPtr(), *bi = b.innerIndexPtr();
  const Scalar *av = a.valuePtr(), *bv = b.valuePtr();
  Index* outer = out->outerIndexPtr();
  Index* inner = out->innerIndexPtr();
  Scalar* value = out->valuePtr();
  Index w = 0;
  Index first_grown = a.cols();
  for (Index c = 0; c < cols; ++c) {
    outer[c] = w;
    const Index before = w;
    Index p = c < a.cols() ? ao[c] : 0, pe = c < a.cols() ? ao[c + 1] : 0;
    Index q = bo[c];
    const Index qe = bo[c + 1];
    while (p < pe && q < qe) {
      if (ai[p] < bi[q]) {
        inner[w] = ai[p];
        value[w++] = av[p++];
      } else if (bi[q] < ai[p]) {
        inner[w] = bi[q];
        value[w++] = bv[q++];
      } else {
        inner[w] = ai[p];
        value[w++] = av[p++] + bv[q++];
      }
    }
    for (; p < pe; ++p, ++w) {
      inner[w] = ai[p];
      value[w] = av[p];
    }
    for (; q < qe; ++q, ++w) {
      inner[w] = bi[q];
      value[w] = bv[q];
    }
    if (c < first_grown && w - before > (c < a.cols() ? ao[c + 1] - ao[c] : 0)) first_grown = c;
  }
  outer[cols] = w;
  out->resizeNonZeros(w);
  return first_grown;
}

// Terms sorted by column, then row, with duplicates summed: what
// add_in_place takes (a handful per online step, so no O(columns) arrays).
template <typename Scalar, typename Index>
std::vector<Eigen::Triplet<Scalar, Index>> summed_terms(std::vector<Eigen::Triplet<Scalar, Index>> terms) {
  std::sort(terms.begin(), terms.end(), [](const auto& x, const auto& y) {
    return x.col() != y.col() ? x.col() < y.col() : x.row() < y.row();
  });
  std::vector<Eigen::Triplet<Scalar, Index>> out;
  out.reserve(terms.size());
  for (const auto& t : terms) {
    if (!out.empty() && out.back().col() == t.col() && out.back().row() == t.row())
      out.back() = Eigen::Triplet<Scalar, Index>(t.row(), t.col(), out.back().value() + t.value());
    else
      out.push_back(t);
  }
  return out;
}

// Whether add_in_place(a, rows, cols, terms) can add `terms` (summed_terms)
// to the compressed matrix a (sorted rows): the result is rows x cols, at
// least a's size, and every term in one of a's columns is at an entry a has
// (only values change there; the columns beyond are new).
template <typename Scalar, typename Index>
bool fits_in_place(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>& a, Index rows, Index cols,
                   const std::vector<Eigen::Triplet<Scalar, Index>>& terms) {
  if (a.rows() > rows || a.cols() > cols || !a.isCompressed()) return false;
  const Index *ao = a.outerIndexPtr(), *ai = a.innerIndexPtr();
  for (const auto& t : terms) {
    if (t.row() < 0 || t.row() >= rows || t.col() < 0 || t.col() >= cols) return false;
    if (t.col() >= a.cols()) continue;
    const Index* end = ai + ao[t.col() + 1];
    const Index* at = std::lower_bound(ai + ao[t.col()], end, t.row());
    if (at == end || *at != t.row()) return false;
  }
  return true;
}

// a += terms in place, a becoming rows x cols, where fits_in_place (else
// std::logic_error, a unchanged): the kept augmented matrix and Lambda as an
// online step grows them (new variables last, so new entries land in new
// columns and the old columns only change values). New columns are appended
// with room to spare, so a stream of steps copies the arrays a logarithmic
// number of times.
template <typename Scalar, typename Index>
void add_in_place(Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>* a, Index rows, Index cols,
                  const std::vector<Eigen::Triplet<Scalar, Index>>& terms) {
  if (!fits_in_place(*a, rows, cols, terms))
    throw std::logic_error("add_in_place: the sum changes the pattern of an old column, or is smaller");
  const Index old_cols = a->cols();
  auto t = terms.begin();
  for (; t != terms.end() && t->col() < old_cols; ++t) {
    const Index* ai = a->innerIndexPtr();
    const Index* at = std::lower_bound(ai + a->outerIndexPtr()[t->col()], ai + a->outerIndexPtr()[t->col() + 1], t->row());
    a->valuePtr()[at - ai] += t->value();
  }
  auto& data = a->data();
  const Index grown = static_cast<Index>(data.size()) + static_cast<Index>(terms.end() - t);
  if (static_cast<Index>(data.allocatedSize()) < grown) data.reserve(grown - static_cast<Index>(data.size()) + grown / 2);
  a->conservativeResize(rows, cols);  // (compressed: the new columns empty)
  Index* outer = a->outerIndexPtr();
  for (Index c = old_cols; c < cols; ++c) {
    for (; t != terms.end() && t->col() == c; ++t) data.append(t->value(), t->row());
    outer[c + 1] = static_cast<Index>(data.size());
  }
}

}  // namespace cplslam
