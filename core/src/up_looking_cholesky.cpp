#include "up_looking_cholesky.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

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

// Row k of A's upper part (rows <= k of column k) into x, at the rows
// take(row) accepts; every row it touches is in row k's pattern (or is k), so
// eliminate_columns with the same `take` clears them all.
template <typename Scalar, typename Take>
CPLSLAM_KERNEL void load_row(const Rows<Scalar>& f, long k, Take take) {
  for (long q = f.a_outer[k]; q < f.a_outer[k + 1]; ++q)
    if (take(f.a_inner[q])) f.x[f.a_inner[q]] = f.a_value[q];
}

// L(k, j) for the columns j of row k's pattern that take(j) accepts, in
// topological order, each subtracted from x at the rows of column j above k
// and its |L(k, j)|^2 from *d. With Spilled, what the sets' columns spilled
// for x_j (spill0[q], spill1[q]: Outside) is added to it first.
template <bool Spilled, typename Scalar, typename Take>
CPLSLAM_KERNEL void eliminate_columns(const Rows<Scalar>& f, long k, Take take,
                                      const std::common_type_t<Scalar>* spill0,  // (not deduced: may be nullptr)
                                      const std::common_type_t<Scalar>* spill1, double* d) {
  Scalar* x = f.x;
  for (int q = f.row_start[k]; q < f.row_start[k + 1]; ++q) {
    const long j = f.columns[q];
    if (!take(j)) continue;
    const long at = f.p[j] + f.offsets[q];  // where L(k, j) goes
    // y_j = conj(L(k, j)): final once the columns of row k's pattern below
    // j in the elimination tree are subtracted (they come first).
    Scalar xj = x[j];
    if constexpr (Spilled) xj = xj + spill0[q] + spill1[q];
    const Scalar y = xj * f.inverse_diagonal[j];
    x[j] = Scalar(0);
    kernels::scatter_subtract(x, f.li, f.lx, f.p[j] + 1, at, y);
    *d -= abs2(y);
    f.lx[at] = conj_of(y);
    f.li[at] = k;
  }
}

// L(k, k) = sqrt(d), or false if d is not positive (also NaN).
template <typename Scalar>
CPLSLAM_KERNEL bool finish_row(const Rows<Scalar>& f, long k, double d) {
  if (!(d > 0)) return false;
  f.lx[f.p[k]] = Scalar(std::sqrt(d));
  f.li[f.p[k]] = k;
  f.inverse_diagonal[k] = 1.0 / std::real(f.lx[f.p[k]]);  // a multiply per entry of row k' > k, not a divide
  return true;
}

template <typename Scalar>
CPLSLAM_KERNEL double diagonal_of(const Rows<Scalar>& f, long k) {
  return std::real(f.x[k]) + (f.shift != nullptr ? f.shift[k] : 0.0);
}

// The rows of L, one by one (see the header); returns the first row whose
// pivot is not positive, or n. Each row needs the rows of its row pattern
// (its descendants in the elimination tree) done first.
template <typename Scalar>
CPLSLAM_KERNEL long factor_rows(const Rows<Scalar>& f) {
  const auto all = [](long) { return true; };
  for (long at_row = f.first; at_row < f.last; ++at_row) {
    const long k = f.list != nullptr ? f.list[at_row] : at_row;
    load_row(f, k, all);
    double d = diagonal_of(f, k);
    f.x[k] = Scalar(0);
    eliminate_columns<false>(f, k, all, nullptr, nullptr, &d);
    if (!finish_row(f, k, d)) return k;
  }
  return f.n;
}

// The rows outside both sets of a split (its rest, then the rows added since
// it), which the sets' threads start: a column's work on all rows, L(k, j)
// and what it subtracts from row k's entries to its right, is done by the
// thread that owns column j (the split balances exactly that: count^2 per
// column). A set's column has entries only in its own set's rows and in
// outside rows, whose own columns are outside too: so for an outside row k,
// its pattern's columns in set s depend on nothing but set s, and what they
// subtract lands on A(k, k) and on k's outside columns only.
template <typename Scalar>
struct Outside {
  const int* rows;  // increasing
  long count;
  const long* slot;  // row i's pattern position q spills to spill[s][slot[i] + q - row_start]
  const signed char* set_of;  // below covered: 0, 1 (a set) or 2; outside from covered on
  long covered;
  Scalar* spill[2];
  double* spill_diagonal[2];  // what set s's columns subtract from each row's A(k, k)
  bool in(long j, int set) const { return j < covered && set_of[j] == set; }
  bool outside(long j) const { return j >= covered || set_of[j] == 2; }
};

// Set `set`'s columns of the outside rows below `until` (the set's own first
// failed pivot: its rows below it are final); x is the set's dense row, zero
// before and after.
template <typename Scalar>
CPLSLAM_KERNEL void set_columns_of_outside_rows(const Rows<Scalar>& f, const Outside<Scalar>& o, int set,
                                                long until) {
  const auto in_set = [&](long j) { return o.in(j, set); };
  for (long i = 0; i < o.count; ++i) {
    const long k = o.rows[i];
    if (k >= until) break;
    load_row(f, k, in_set);
    double d = 0;  // minus what this set's columns subtract from A(k, k)
    eliminate_columns<false>(f, k, in_set, nullptr, nullptr, &d);
    const int begin = f.row_start[k];
    Scalar* row_spill = o.spill[set] + (o.slot[i] - begin);
    for (int q = begin; q < f.row_start[k + 1]; ++q) {
      const long j = f.columns[q];
      if (!o.outside(j)) continue;
      row_spill[q] = f.x[j];
      f.x[j] = Scalar(0);
    }
    o.spill_diagonal[set][i] = -d;
  }
}

// The outside rows below `until` after both sets' threads: what their
// columns spilled, then the outside columns in topological order. Returns
// the first row whose pivot is not positive, or n.
template <typename Scalar>
CPLSLAM_KERNEL long outside_rows(const Rows<Scalar>& f, const Outside<Scalar>& o, long until) {
  const auto outside = [&](long j) { return o.outside(j); };
  for (long i = 0; i < o.count; ++i) {
    const long k = o.rows[i];
    if (k >= until) break;
    load_row(f, k, outside);
    double d = diagonal_of(f, k) - o.spill_diagonal[0][i] - o.spill_diagonal[1][i];
    f.x[k] = Scalar(0);
    const int begin = f.row_start[k];
    eliminate_columns<true>(f, k, outside, o.spill[0] + (o.slot[i] - begin), o.spill[1] + (o.slot[i] - begin), &d);
    if (!finish_row(f, k, d)) return k;
  }
  return f.n;
}

// One pass of a factorization: rows (factor_rows), a set's columns of the
// outside rows, or the outside rows' own columns.
template <typename Scalar>
struct Pass {
  enum Kind { kRows, kSetColumns, kOutsideRows } kind;
  const Rows<Scalar>* rows;
  const Outside<Scalar>* outside;
  int set;
  long until;
};

template <typename Scalar>
CPLSLAM_KERNEL long run_pass(const Pass<Scalar>& pass) {
  switch (pass.kind) {
    case Pass<Scalar>::kRows:
      return factor_rows(*pass.rows);
    case Pass<Scalar>::kSetColumns:
      set_columns_of_outside_rows(*pass.rows, *pass.outside, pass.set, pass.until);
      return pass.rows->n;
    case Pass<Scalar>::kOutsideRows:
      return outside_rows(*pass.rows, *pass.outside, pass.until);
  }
  return pass.rows->n;
}

// Both compiled copies of the pass (complex_kernels.h), chosen for this CPU.
template <typename Scalar>
long run(const Pass<Scalar>& pass) {
  return kernels::dispatch([&]() CPLSLAM_KERNEL_LAMBDA { return run_pass(pass); });
}

template <typename Scalar>
long factor(const Rows<Scalar>& f) {
  return run(Pass<Scalar>{Pass<Scalar>::kRows, &f, nullptr, 0, 0});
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
  solve_split_ = symbolic_.solve_partition;
  if (split_ == nullptr) {
    minor_ = factor(all);
    return minor_ == n_;
  }
  const SubtreePartition& split = *split_;
  // Each set's thread: its rows, then its columns' share of the rows outside
  // both sets (each thread with its own dense row); then the outside rows'
  // own columns, as far as the first failed pivot.
  if (second_work_.size() != work_.size()) second_work_.assign(work_.size(), Scalar(0));
  if (outside_of_ != split_) {  // laid out once per split (the pattern is fixed for this factor)
    outside_of_ = split_;
    outside_.assign(split.rest.begin(), split.rest.end());
    for (Index k = split.covered; k < n_; ++k) outside_.push_back(static_cast<int>(k));  // added since the split
    slot_.resize(outside_.size() + 1);
    slot_[0] = 0;
    for (std::size_t i = 0; i < outside_.size(); ++i)
      slot_[i + 1] = slot_[i] + row_start[outside_[i] + 1] - row_start[outside_[i]];
    for (int s = 0; s < 2; ++s) {
      spill_[s].resize(static_cast<std::size_t>(slot_.back()));
      spill_diagonal_[s].resize(outside_.size());
    }
  }
  const Outside<Scalar> outside{outside_.data(),
                                static_cast<long>(outside_.size()),
                                slot_.data(),
                                split.set_of.data(),
                                split.covered,
                                {spill_[0].data(), spill_[1].data()},
                                {spill_diagonal_[0].data(), spill_diagonal_[1].data()}};
  Rows<Scalar> set0 = all, set1 = all;
  set0.list = split.rows[0].data();
  set0.last = static_cast<long>(split.rows[0].size());
  set1.list = split.rows[1].data();
  set1.last = static_cast<long>(split.rows[1].size());
  set1.x = second_work_.data();
  long failed[2] = {n_, n_};
  const auto set_thread = [&](const Rows<Scalar>& rows, int s) {
    failed[s] = factor(rows);
    run(Pass<Scalar>{Pass<Scalar>::kSetColumns, &rows, &outside, s, failed[s]});
  };
  run_beside([&] { set_thread(set1, 1); }, [&] { set_thread(set0, 0); });
  const long first_failed = std::min(failed[0], failed[1]);
  minor_ = run(Pass<Scalar>{Pass<Scalar>::kOutsideRows, &all, &outside, 0, first_failed});
  if (minor_ == n_) minor_ = first_failed;
  return minor_ == n_;
}

template class UpLookingCholesky<double>;
template class UpLookingCholesky<std::complex<double>>;

}  // namespace cplslam
