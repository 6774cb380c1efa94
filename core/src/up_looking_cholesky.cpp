#include "up_looking_cholesky.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "complex_kernels.h"
#include "second_thread.h"

namespace cplslam {
namespace {

using kernels::conj_of;
inline double abs2(double v) { return v * v; }
inline double abs2(std::complex<double> v) { return std::norm(v); }

// The arrays factorize() works on.
template <typename Scalar>
struct Rows {
  long n;
  const long *a_outer, *a_inner;
  const Scalar* a_value;
  const double* shift;
  const long* p;
  long* li;
  const int *row_start, *columns, *offsets;
  Scalar *lx, *x;
  double* inverse_diagonal;
  // The rows to factor, in increasing order: list[first .. last - 1], or
  // first .. last - 1 themselves without a list.
  const int* list;
  long first, last;
};

// The rows of L, one by one (see the header); returns the first row whose
// pivot is not positive, or n. Each row needs the rows of its row pattern
// (its descendants in the elimination tree) done first.
template <typename Scalar>
CPLSLAM_KERNEL long factor_rows(const Rows<Scalar>& f) {
  const long* p = f.p;
  long* li = f.li;
  Scalar* lx = f.lx;
  Scalar* x = f.x;
  double* inverse_diagonal = f.inverse_diagonal;
  for (long at_row = f.first; at_row < f.last; ++at_row) {
    const long k = f.list != nullptr ? f.list[at_row] : at_row;
    // Row k of A's upper part (rows <= k of column k) into x; every row it
    // touches is in row k's pattern, so the loop below clears them all.
    for (long q = f.a_outer[k]; q < f.a_outer[k + 1]; ++q) x[f.a_inner[q]] = f.a_value[q];
    double d = std::real(x[k]) + (f.shift != nullptr ? f.shift[k] : 0.0);
    x[k] = Scalar(0);
    for (int q = f.row_start[k]; q < f.row_start[k + 1]; ++q) {
      const long j = f.columns[q];
      const long at = p[j] + f.offsets[q];  // where L(k, j) goes
      // y_j = conj(L(k, j)): final once the columns of row k's pattern below
      // j in the elimination tree are subtracted (they come first).
      const Scalar y = x[j] * inverse_diagonal[j];
      x[j] = Scalar(0);
      kernels::scatter_subtract(x, li, lx, p[j] + 1, at, y);
      d -= abs2(y);
      lx[at] = conj_of(y);
      li[at] = k;
    }
    if (!(d > 0)) return k;  // also NaN
    lx[p[k]] = Scalar(std::sqrt(d));
    li[p[k]] = k;
    inverse_diagonal[k] = 1.0 / std::real(lx[p[k]]);  // a multiply per entry of row k' > k, not a divide
  }
  return f.n;
}

// The same loop compiled for AVX (complex_kernels.h); factor_rows itself is
// the baseline copy.
#if CPLSLAM_HAS_AVX_PATH
template <typename Scalar>
CPLSLAM_TARGET_AVX long factor_rows_avx(const Rows<Scalar>& f) {
  return factor_rows(f);
}
#endif

template <typename Scalar>
long factor(const Rows<Scalar>& f) {
#if CPLSLAM_HAS_AVX_PATH
  return kernels::use_avx_copies() ? factor_rows_avx(f) : factor_rows(f);
#else
  return factor_rows(f);
#endif
}

}  // namespace

template <typename Scalar>
UpLookingCholesky<Scalar>::UpLookingCholesky(const CholeskySymbolic& symbolic)
    : symbolic_(symbolic),
      n_(static_cast<Index>(symbolic.size())),
      minor_(n_),
      p_(static_cast<std::size_t>(n_) + 1, 0),
      nz_(symbolic.column_counts.begin(), symbolic.column_counts.end()),
      work_(static_cast<std::size_t>(n_), Scalar(0)),
      inverse_diagonal_(static_cast<std::size_t>(n_), 0.0) {
  if (symbolic.row_start.size() != static_cast<std::size_t>(n_) + 1 || nz_.size() != static_cast<std::size_t>(n_))
    throw std::logic_error("UpLookingCholesky: the analysis has no row pattern for its " + std::to_string(n_) +
                           " columns");
  for (std::size_t j = 0; j < nz_.size(); ++j) p_[j + 1] = p_[j] + nz_[j];
  i_.resize(p_.back());
  x_.resize(p_.back());
}

template <typename Scalar>
bool UpLookingCholesky<Scalar>::factorize(const SparseMatrix& upper, const Eigen::VectorXd* diagonal_shift) {
  if (upper.rows() != n_ || upper.cols() != n_ || !upper.isCompressed())
    throw std::logic_error("UpLookingCholesky: a compressed " + std::to_string(n_) + " x " + std::to_string(n_) +
                           " matrix is needed");
  if (diagonal_shift != nullptr && diagonal_shift->size() != n_)
    throw std::logic_error("UpLookingCholesky: " + std::to_string(diagonal_shift->size()) + " diagonal shifts for " +
                           std::to_string(n_) + " columns");
  const double* shift = diagonal_shift != nullptr ? diagonal_shift->data() : nullptr;
  const Index* a_outer = upper.outerIndexPtr();
  const Index* a_inner = upper.innerIndexPtr();
  const Scalar* a_value = upper.valuePtr();
  if (symbolic_.size() != static_cast<std::size_t>(n_) || symbolic_.row_columns.size() != static_cast<std::size_t>(p_.back() - n_))
    throw std::logic_error("UpLookingCholesky: the analysis changed since the factor was laid out");
  const Index* p = p_.data();
  Index* li = i_.data();
  const int* row_start = symbolic_.row_start.data();
  const int* columns = symbolic_.row_columns.data();
  const int* offsets = symbolic_.row_offsets.data();
  Scalar* lx = x_.data();
  Scalar* x = work_.data();
  double* inverse_diagonal = inverse_diagonal_.data();
  for (Index k = 0; k < n_; ++k)  // rows sorted: the last one is the largest
    if (a_outer[k + 1] > a_outer[k] && a_inner[a_outer[k + 1] - 1] > k)
      throw std::logic_error("UpLookingCholesky: an entry below the diagonal in column " + std::to_string(k));
  const Rows<Scalar> all{n_, a_outer, a_inner, a_value, shift, p, li, row_start, columns, offsets, lx, x,
                         inverse_diagonal, nullptr, 0, n_};
  split_ = symbolic_.partition;
  if (split_ == nullptr) {
    minor_ = factor(all);
    return minor_ == n_;
  }
  const SubtreePartition& split = *split_;
  // The two sets of subtrees at once (each with its own dense row), then
  // their ancestors in order, as far as the first failed pivot.
  if (second_work_.size() != work_.size()) second_work_.assign(work_.size(), Scalar(0));
  Rows<Scalar> set0 = all, set1 = all, rest = all;
  set0.list = split.rows[0].data();
  set0.last = static_cast<long>(split.rows[0].size());
  set1.list = split.rows[1].data();
  set1.last = static_cast<long>(split.rows[1].size());
  set1.x = second_work_.data();
  long failed[2] = {n_, n_};
  run_beside([&] { failed[1] = factor(set1); }, [&] { failed[0] = factor(set0); });
  const long first_failed = std::min(failed[0], failed[1]);
  rest.list = split.rest.data();
  rest.last = std::lower_bound(split.rest.begin(), split.rest.end(), first_failed) - split.rest.begin();
  minor_ = factor(rest);
  if (minor_ == n_) {
    Rows<Scalar> tail = all;  // rows added since the split
    tail.first = std::min(split.covered, first_failed);
    tail.last = std::min(n_, first_failed);
    minor_ = factor(tail);
  }
  if (minor_ == n_) minor_ = first_failed;
  return minor_ == n_;
}

template class UpLookingCholesky<double>;
template class UpLookingCholesky<std::complex<double>>;

}  // namespace cplslam
