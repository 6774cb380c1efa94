#include "sparse_cholesky.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "complex_kernels.h"
#include "second_thread.h"

namespace cplslam {
namespace {

template <typename Scalar>
constexpr int cholmod_xtype() {
  return std::is_same_v<Scalar, double> ? CHOLMOD_REAL : CHOLMOD_COMPLEX;
}

// A non-owning cholmod_sparse view of a compressed Eigen lower triangle.
template <typename Scalar>
cholmod_sparse view_of(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SuiteSparse_long>& m, int stype = -1) {
  if (!m.isCompressed()) throw std::logic_error("SparseCholesky: matrix must be compressed");
  cholmod_sparse a;
  std::memset(&a, 0, sizeof(a));
  a.nrow = static_cast<size_t>(m.rows());
  a.ncol = static_cast<size_t>(m.cols());
  a.nzmax = static_cast<size_t>(m.nonZeros());
  a.p = const_cast<SuiteSparse_long*>(m.outerIndexPtr());
  a.i = const_cast<SuiteSparse_long*>(m.innerIndexPtr());
  a.x = const_cast<Scalar*>(m.valuePtr());
  a.stype = stype;  // -1: the lower triangle holds the matrix, +1: the upper
  a.itype = CHOLMOD_LONG;
  a.xtype = cholmod_xtype<Scalar>();
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  return a;
}

template <typename Scalar>
cholmod_dense view_of(Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>& m) {
  cholmod_dense d;
  std::memset(&d, 0, sizeof(d));
  d.nrow = static_cast<size_t>(m.rows());
  d.ncol = static_cast<size_t>(m.cols());
  d.nzmax = d.nrow * d.ncol;
  d.d = d.nrow;
  d.x = m.data();
  d.xtype = cholmod_xtype<Scalar>();
  d.dtype = CHOLMOD_DOUBLE;
  return d;
}

}  // namespace

template <typename Scalar>
SparseCholesky<Scalar>::SparseCholesky() {
  cholmod_l_start(&common_);
  // AMD only: METIS is slower to order these very sparse graph matrices.
  common_.nmethods = 1;
  common_.method[0].ordering = CHOLMOD_AMD;
  common_.postorder = 1;
  common_.final_ll = 1;  // LL' so that a failed pivot means "not PD"
  common_.quick_return_if_not_posdef = 1;
  common_.print = 0;
}

template <typename Scalar>
SparseCholesky<Scalar>::~SparseCholesky() {
  if (factor_ != nullptr) cholmod_l_free_factor(&factor_, &common_);
  for (cholmod_dense** d : {&x_, &y_work_, &e_work_})
    if (*d != nullptr) cholmod_l_free_dense(d, &common_);
  cholmod_l_finish(&common_);
}

template <typename Scalar>
typename SparseCholesky<Scalar>::Index SparseCholesky<Scalar>::rows() const {
  if (up_looking_ != nullptr) return up_looking_->size();
  return factor_ == nullptr ? 0 : static_cast<Index>(factor_->n);
}

template <typename Scalar>
void SparseCholesky<Scalar>::clear() {
  if (factor_ != nullptr) cholmod_l_free_factor(&factor_, &common_);
  up_looking_.reset();
  factorized_ = false;
}

template <typename Scalar>
void SparseCholesky<Scalar>::analyze(const SparseMatrix& lower) {
  clear();
  stype_ = -1;
  cholmod_sparse a = view_of(lower);
  factor_ = cholmod_l_analyze(&a, &common_);
  if (factor_ == nullptr)
    throw std::runtime_error("CHOLMOD analyze failed (status " + std::to_string(common_.status) + ")");
  flops_ = common_.fl;
  nonzeros_ = common_.lnz;
}

template <typename Scalar>
void SparseCholesky<Scalar>::analyze_prepermuted(const SparseMatrix& upper) {
  clear();
  stype_ = 1;
  cholmod_sparse a = view_of(upper, stype_);
  common_.method[0].ordering = CHOLMOD_NATURAL;
  common_.postorder = 0;
  factor_ = cholmod_l_analyze(&a, &common_);
  common_.method[0].ordering = CHOLMOD_AMD;
  common_.postorder = 1;
  if (factor_ == nullptr)
    throw std::runtime_error("CHOLMOD analyze (natural ordering) failed (status " + std::to_string(common_.status) +
                             ")");
  flops_ = common_.fl;
  nonzeros_ = common_.lnz;
}

template <typename Scalar>
void SparseCholesky<Scalar>::analyze_prepermuted(const SparseMatrix& upper, const CholeskySymbolic& symbolic) {
  const std::size_t n = static_cast<std::size_t>(upper.cols());
  if (symbolic.size() != n || upper.rows() != upper.cols())
    throw std::logic_error("SparseCholesky: the symbolic analysis is of another size");
  if (symbolic.flops >= kSupernodalFlopsPerNonzero * symbolic.nonzeros) {
    analyze_prepermuted(upper);
    return;
  }
  clear();
  stype_ = 1;
  up_looking_ = std::make_unique<UpLookingCholesky<Scalar>>(symbolic);
  flops_ = symbolic.flops;
  nonzeros_ = symbolic.nonzeros;
}

template <typename Scalar>
bool SparseCholesky<Scalar>::factorize(const SparseMatrix& lower, const Eigen::VectorXd* diagonal_shift) {
  if (up_looking_ != nullptr) {
    factorized_ = up_looking_->factorize(lower, diagonal_shift);
    return factorized_;
  }
  if (diagonal_shift != nullptr)
    throw std::logic_error("SparseCholesky::factorize: a diagonal shift needs a factor from a kept analysis");
  if (factor_ == nullptr || factor_->n != static_cast<size_t>(lower.rows())) {
    if (stype_ > 0) throw std::logic_error("SparseCholesky: analyze_prepermuted() the new pattern first");
    analyze(lower);
  }
  cholmod_sparse a = view_of(lower, stype_);
  cholmod_l_factorize(&a, factor_, &common_);
  if (common_.status < CHOLMOD_OK)
    throw std::runtime_error("CHOLMOD factorize failed (status " + std::to_string(common_.status) + ")");
  factorized_ = factor_->minor == factor_->n;
  return factorized_;
}

namespace {

// x[i[q]] -= l[q] x_j for q in [begin, end): the forward step's scatter of
// column j (scatter_subtract_rows for K > 0).
template <int K, typename Scalar, typename X, typename Index>
CPLSLAM_KERNEL void subtract_column(X* x, const Index* i, const Scalar* l, Index begin, Index end, const X* xj,
                                    Index kk) {
  if constexpr (K > 0) {
    kernels::scatter_subtract_rows<K>(x, i, l, begin, end, xj);
  } else {
    for (Index q = begin; q < end; ++q)
      for (Index c = 0; c < kk; ++c) x[i[q] * kk + c] -= l[q] * xj[c];
  }
}

// x_j /= L(j, j); false if x_j is then zero (nothing to subtract).
template <typename X, typename Index>
CPLSLAM_KERNEL bool divide_row(X* xj, double d, Index kk) {
  bool zero = true;
  for (Index c = 0; c < kk; ++c) {
    xj[c] /= d;
    zero = zero && xj[c] == X(0);
  }
  return !zero;
}

// One column's step of L^H X = B: x_j -= column j's rows below j, conjugated,
// times their x (gathered), then x_j /= L(j, j).
template <int K, typename Simplicial, typename X, typename Index>
CPLSLAM_KERNEL void backward_column(const Simplicial& f, X* x, Index kk, Index j) {
  X* xj = x + j * kk;
  if constexpr (K > 0) {
    kernels::gather_subtract_rows<K>(xj, f.i, f.x, f.p[j] + 1, f.p[j] + f.nz[j], x);
  } else {
    for (Index q = f.p[j] + 1; q < f.p[j] + f.nz[j]; ++q) {
      const auto v = kernels::conj_of(f.x[q]);
      const X* xi = x + f.i[q] * kk;
      for (Index c = 0; c < kk; ++c) xj[c] -= v * xi[c];
    }
  }
  const double d = std::real(f.x[f.p[j]]);
  for (Index c = 0; c < kk; ++c) xj[c] /= d;
}

// L X = B (forward) or L^H X = B in place, X row by row with K columns (K = 0:
// k at run time); the simplicial LL' layout (SparseCholesky::Simplicial).
template <bool Adjoint, int K, typename Simplicial, typename X, typename Index>
CPLSLAM_KERNEL void triangular_rows(const Simplicial& f, X* x, Index k) {
  const Index kk = K > 0 ? K : k;
  for (Index step = 0; step < f.n; ++step) {
    const Index j = Adjoint ? f.n - 1 - step : step;
    if (Adjoint) {
      backward_column<K>(f, x, kk, j);
    } else if (divide_row(x + j * kk, std::real(f.x[f.p[j]]), kk)) {
      subtract_column<K>(x, f.i, f.x, f.p[j] + 1, f.p[j] + f.nz[j], x + j * kk, kk);
    }
  }
}

template <bool Adjoint, typename Simplicial, typename X, typename Index>
CPLSLAM_KERNEL void triangular_rows_of(const Simplicial& f, X* x, Index k) {
  if (k == 1) triangular_rows<Adjoint, 1>(f, x, k);
  else if (k == 2) triangular_rows<Adjoint, 2>(f, x, k);
  else triangular_rows<Adjoint, 0>(f, x, k);
}

// The same substitutions split for two threads (the factor's analysis's
// solve_partition, balanced by entries, SplitWork::kSolve): forward,
// both sets of subtrees at once, each column subtracted from its own set's
// rows in x and from the rest's rows in a spill array of its set's, then the
// rest's rows, each with both spills added first; backward, the rest first,
// then both sets at once (a column gathers from its own set and the rest).
// The backward pass computes what triangular_rows does, bit for bit; the
// forward pass adds the rest's terms in another order, but the same one with
// one thread or two.
template <typename Simplicial, typename X, typename Index>
struct SplitSolve {
  const Simplicial& f;
  X* x;
  Index k;
  X* spill[2];  // n * k each, zero outside a forward pass
};

enum class SplitPhase { kForwardSet0, kForwardSet1, kForwardRest, kBackwardRest, kBackwardSet0, kBackwardSet1 };

template <int K, typename Simplicial, typename X, typename Index>
CPLSLAM_KERNEL void split_phase_rows(const SplitSolve<Simplicial, X, Index>& s, SplitPhase phase) {
  const Simplicial& f = s.f;
  const SubtreePartition& split = *f.split;
  const Index kk = K > 0 ? K : s.k;
  X* x = s.x;
  const auto set_of = [&](SplitPhase p) {
    return p == SplitPhase::kForwardSet0 || p == SplitPhase::kBackwardSet0 ? 0 : 1;
  };
  switch (phase) {
    case SplitPhase::kForwardSet0:
    case SplitPhase::kForwardSet1: {
      const int set = set_of(phase);
      X* spill = s.spill[set];
      for (const int jj : split.rows[static_cast<std::size_t>(set)]) {
        const Index j = jj;
        X* xj = x + j * kk;
        if (!divide_row(xj, std::real(f.x[f.p[j]]), kk)) continue;
        const Index own_end = f.p[j] + split.own_rows[static_cast<std::size_t>(j)];
        subtract_column<K>(x, f.i, f.x, f.p[j] + 1, own_end, xj, kk);
        subtract_column<K>(spill, f.i, f.x, own_end, f.p[j] + f.nz[j], xj, kk);
      }
      return;
    }
    case SplitPhase::kForwardRest: {
      const auto row = [&](Index j) {
        X* xj = x + j * kk;
        X* s0 = s.spill[0] + j * kk;
        X* s1 = s.spill[1] + j * kk;
        for (Index c = 0; c < kk; ++c) {
          xj[c] = (xj[c] + s0[c]) + s1[c];
          s0[c] = s1[c] = X(0);
        }
        if (divide_row(xj, std::real(f.x[f.p[j]]), kk))
          subtract_column<K>(x, f.i, f.x, f.p[j] + 1, f.p[j] + f.nz[j], xj, kk);
      };
      for (const int j : split.rest) row(j);
      for (Index j = split.covered; j < f.n; ++j) row(j);  // rows added since the split
      return;
    }
    case SplitPhase::kBackwardRest:
      for (Index j = f.n - 1; j >= split.covered; --j) backward_column<K>(f, x, kk, j);
      for (auto j = split.rest.rbegin(); j != split.rest.rend(); ++j) backward_column<K>(f, x, kk, Index(*j));
      return;
    case SplitPhase::kBackwardSet0:
    case SplitPhase::kBackwardSet1: {
      const std::vector<int>& rows = split.rows[static_cast<std::size_t>(set_of(phase))];
      for (auto j = rows.rbegin(); j != rows.rend(); ++j) backward_column<K>(f, x, kk, Index(*j));
      return;
    }
  }
}

template <typename Simplicial, typename X, typename Index>
CPLSLAM_KERNEL void split_phase_of(const SplitSolve<Simplicial, X, Index>& s, SplitPhase phase) {
  if (s.k == 1) split_phase_rows<1>(s, phase);
  else if (s.k == 2) split_phase_rows<2>(s, phase);
  else split_phase_rows<0>(s, phase);
}

// Both compiled copies (complex_kernels.h), chosen for this CPU.
template <typename Simplicial, typename X, typename Index>
void split_phase(const SplitSolve<Simplicial, X, Index>& s, SplitPhase phase) {
  kernels::dispatch([&]() CPLSLAM_KERNEL_LAMBDA { split_phase_of(s, phase); });
}

// The spill arrays of the calling thread's forward passes, zero between them.
template <typename X>
X* spill_array(int which, std::size_t size) {
  thread_local std::vector<X> spill[2];
  std::vector<X>& v = spill[which];
  if (v.size() < size) v.resize(size, X(0));
  return v.data();
}

// Both compiled copies (complex_kernels.h), chosen for this CPU; split over
// two threads if the factor was.
template <bool Adjoint, typename Simplicial, typename X, typename Index>
void triangular_rows(const Simplicial& f, X* x, Index k) {
  if (f.split != nullptr && k > 0) {
    const std::size_t size = static_cast<std::size_t>(f.n) * static_cast<std::size_t>(k);
    const SplitSolve<Simplicial, X, Index> s{f, x, k, {spill_array<X>(0, size), spill_array<X>(1, size)}};
    if (Adjoint) {
      split_phase(s, SplitPhase::kBackwardRest);
      run_beside([&] { split_phase(s, SplitPhase::kBackwardSet1); }, [&] { split_phase(s, SplitPhase::kBackwardSet0); });
    } else {
      run_beside([&] { split_phase(s, SplitPhase::kForwardSet1); }, [&] { split_phase(s, SplitPhase::kForwardSet0); });
      split_phase(s, SplitPhase::kForwardRest);
    }
    return;
  }
  kernels::dispatch([&]() CPLSLAM_KERNEL_LAMBDA { triangular_rows_of<Adjoint>(f, x, k); });
}

}  // namespace

template <typename Scalar>
typename SparseCholesky<Scalar>::DenseMatrix SparseCholesky<Scalar>::solve_system(int system,
                                                                                 const DenseMatrix& rhs) const {
  if (up_looking_ != nullptr) {  // by rows, the factor's own layout
    using RowMajor = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const Simplicial f = simplicial("solve");
    RowMajor x = rhs;
    const Index k = static_cast<Index>(x.cols());
    if (system == CHOLMOD_A || system == CHOLMOD_L) triangular_rows<false>(f, x.data(), k);
    if (system == CHOLMOD_A || system == CHOLMOD_Lt) triangular_rows<true>(f, x.data(), k);
    return x;
  }
  // CHOLMOD does not write B; the view only needs a non-const pointer.
  cholmod_dense bv = view_of(const_cast<DenseMatrix&>(rhs));
  if (cholmod_l_solve2(system, factor_, &bv, nullptr, &x_, nullptr, &y_work_, &e_work_, &common_) == 0)
    throw std::runtime_error("CHOLMOD solve failed");
  return Eigen::Map<DenseMatrix>(static_cast<Scalar*>(x_->x), rhs.rows(), rhs.cols());
}

template <typename Scalar>
typename SparseCholesky<Scalar>::DenseMatrix SparseCholesky<Scalar>::solve(const DenseMatrix& rhs) const {
  if (!factorized_) throw std::logic_error("SparseCholesky::solve without a successful factorization");
  return solve_system(CHOLMOD_A, rhs);
}

template <typename Scalar>
typename SparseCholesky<Scalar>::DenseMatrix SparseCholesky<Scalar>::solve_lower(const DenseMatrix& rhs) const {
  if (!factorized_ || stype_ <= 0 || (up_looking_ == nullptr && !factor_->is_ll))
    throw std::logic_error("SparseCholesky::solve_lower needs a pre-permuted LL' factor");
  return solve_system(CHOLMOD_L, rhs);
}

template <typename Scalar>
typename SparseCholesky<Scalar>::DenseMatrix SparseCholesky<Scalar>::solve_lower_adjoint(
    const DenseMatrix& rhs) const {
  if (!factorized_ || stype_ <= 0 || (up_looking_ == nullptr && !factor_->is_ll))
    throw std::logic_error("SparseCholesky::solve_lower_adjoint needs a pre-permuted LL' factor");
  return solve_system(CHOLMOD_Lt, rhs);
}

template <typename Scalar>
void SparseCholesky<Scalar>::solve_lower_sparse(const SparseVector& b, SparseVector* x) const {
  const Simplicial f = simplicial("solve_lower_sparse");
  const std::size_t n = static_cast<std::size_t>(f.n);
  const Index *p = f.p, *nz = f.nz, *i = f.i;
  const Scalar* l = f.x;
  if (sparse_work_.size() != n) {
    sparse_work_.assign(n, Scalar(0));
    on_path_.assign(n, 0);
  }
  // The pattern: from each row of b up the elimination tree (the parent of
  // column j is its first row below the diagonal; CHOLMOD's simplicial
  // layout stores the diagonal first and the rows sorted).
  x->clear();
  for (const auto& [row, value] : b) {
    for (Index j = row; j >= 0 && on_path_[static_cast<std::size_t>(j)] == 0;
         j = nz[j] > 1 ? i[p[j] + 1] : Index{-1}) {
      on_path_[static_cast<std::size_t>(j)] = 1;
      x->emplace_back(j, Scalar(0));
    }
    sparse_work_[static_cast<std::size_t>(row)] += value;
  }
  std::sort(x->begin(), x->end(), [](const auto& u, const auto& v) { return u.first < v.first; });
  // A column's x_j is final once every column before it on the paths has
  // been subtracted (children precede parents).
  for (auto& [j, value] : *x) {
    const std::size_t sj = static_cast<std::size_t>(j);
    const Scalar xj = sparse_work_[sj] / l[p[j]];
    for (Index k = p[j] + 1; k < p[j] + nz[j]; ++k) sparse_work_[static_cast<std::size_t>(i[k])] -= l[k] * xj;
    value = xj;
    sparse_work_[sj] = Scalar(0);
    on_path_[sj] = 0;
  }
}


template <typename Scalar>
typename SparseCholesky<Scalar>::Simplicial SparseCholesky<Scalar>::simplicial(const char* caller) const {
  if (factorized_ && up_looking_ != nullptr)
    return {up_looking_->size(), up_looking_->column_starts(), up_looking_->column_counts(),
            up_looking_->row_indices(), up_looking_->values(), up_looking_->solve_split()};
  if (!factorized_ || stype_ <= 0 || factor_->is_super || !factor_->is_ll)
    throw std::logic_error(std::string("SparseCholesky::") + caller + " needs a pre-permuted simplicial LL' factor");
  return {static_cast<Index>(factor_->n), static_cast<const Index*>(factor_->p), static_cast<const Index*>(factor_->nz),
          static_cast<const Index*>(factor_->i), static_cast<const Scalar*>(factor_->x), nullptr};
}

template <typename Scalar>
void SparseCholesky<Scalar>::solve_lower_rows(std::complex<double>* x, Index k) const {
  triangular_rows<false>(simplicial("solve_lower_rows"), x, k);
}

template <typename Scalar>
void SparseCholesky<Scalar>::solve_lower_adjoint_rows(std::complex<double>* x, Index k) const {
  triangular_rows<true>(simplicial("solve_lower_adjoint_rows"), x, k);
}

template <typename Scalar>
Eigen::MatrixXcd SparseCholesky<Scalar>::solve_complex(const Eigen::MatrixXcd& rhs) const {
  if constexpr (std::is_same_v<Scalar, double>) {
    const Eigen::Index r = rhs.cols();
    Eigen::MatrixXd stacked(rhs.rows(), 2 * r);
    stacked.leftCols(r) = rhs.real();
    stacked.rightCols(r) = rhs.imag();
    const Eigen::MatrixXd x = solve(stacked);
    Eigen::MatrixXcd out(rhs.rows(), r);
    out.real() = x.leftCols(r);
    out.imag() = x.rightCols(r);
    return out;
  } else {
    return solve(rhs);
  }
}

template <typename Scalar>
double SparseCholesky<Scalar>::factor_nonzeros() const {
  return nonzeros_;
}

template <typename Scalar>
double SparseCholesky<Scalar>::factor_flops() const {
  return flops_;
}

template <typename Scalar>
std::vector<typename SparseCholesky<Scalar>::Index> SparseCholesky<Scalar>::column_counts() const {
  if (up_looking_ != nullptr) {
    const Index* c = up_looking_->column_counts();
    return std::vector<Index>(c, c + up_looking_->size());
  }
  if (factor_ == nullptr || factor_->is_super) return {};
  const auto* c = static_cast<const Index*>(factor_->ColCount);
  return std::vector<Index>(c, c + factor_->n);
}

template <typename Scalar>
void permute_symmetric(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SuiteSparse_long>& triangle,
                       const std::vector<SuiteSparse_long>& pinv, SuiteSparse_long size,
                       Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SuiteSparse_long>* out) {
  using Index = SuiteSparse_long;
  const Index n = triangle.cols();
  if (!triangle.isCompressed()) throw std::logic_error("permute_symmetric: matrix must be compressed");
  if (static_cast<Index>(pinv.size()) != n || triangle.rows() != n)
    throw std::logic_error("permute_symmetric: permutation size mismatch");
  const Index* outer = triangle.outerIndexPtr();
  const Index* inner = triangle.innerIndexPtr();
  const Scalar* value = triangle.valuePtr();
  out->resize(size, size);
  out->resizeNonZeros(triangle.nonZeros());
  Index* out_outer = out->outerIndexPtr();
  std::fill(out_outer, out_outer + size + 1, Index{0});
  for (Index c = 0; c < n; ++c)
    for (Index p = outer[c]; p < outer[c + 1]; ++p) ++out_outer[std::max(pinv[inner[p]], pinv[c]) + 1];
  for (Index c = 0; c < size; ++c) out_outer[c + 1] += out_outer[c];
  std::vector<Index> next(out_outer, out_outer + size);
  Index* out_inner = out->innerIndexPtr();
  Scalar* out_value = out->valuePtr();
  for (Index c = 0; c < n; ++c) {
    const Index pc = pinv[c];
    for (Index p = outer[c]; p < outer[c + 1]; ++p) {
      const UpperEntry e = upper_entry(pinv[inner[p]], pc);
      const Index k = next[static_cast<std::size_t>(e.col)]++;
      out_inner[k] = e.row;
      out_value[k] = e.conjugate ? kernels::conj_of(value[p]) : value[p];
    }
  }
  for (Index c = 0; c < size; ++c) sort_column_rows(out_outer[c], out_outer[c + 1], out_inner, out_value);
}

std::vector<SuiteSparse_long> inverse_permutation(const std::vector<SuiteSparse_long>& perm) {
  std::vector<SuiteSparse_long> pinv(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) pinv[static_cast<std::size_t>(perm[k])] = static_cast<SuiteSparse_long>(k);
  return pinv;
}

namespace {

// A CHOLMOD workspace for one ordering call, silent, released on every path.
struct QuietCholmod {
  cholmod_common common;
  QuietCholmod() {
    cholmod_l_start(&common);
    common.print = 0;
  }
  ~QuietCholmod() { cholmod_l_finish(&common); }
  QuietCholmod(const QuietCholmod&) = delete;
  QuietCholmod& operator=(const QuietCholmod&) = delete;
};

}  // namespace

std::vector<SuiteSparse_long> amd_ordering(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>& lower) {
  std::vector<SuiteSparse_long> perm(static_cast<std::size_t>(lower.rows()));
  if (perm.empty()) return perm;
  QuietCholmod cholmod;
  cholmod_sparse a = view_of(lower);
  if (cholmod_l_amd(&a, nullptr, 0, perm.data(), &cholmod.common) == 0)
    throw std::runtime_error("CHOLMOD AMD ordering failed");
  return perm;
}

std::vector<SuiteSparse_long> nested_dissection_ordering(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>& lower) {
  const std::size_t n = static_cast<std::size_t>(lower.rows());
  std::vector<SuiteSparse_long> perm(n), component_parent(n), component(n);
  if (perm.empty()) return perm;
  QuietCholmod cholmod;
  cholmod_sparse a = view_of(lower);
  const SuiteSparse_long components = cholmod_l_nested_dissection(
      &a, nullptr, 0, perm.data(), component_parent.data(), component.data(), &cholmod.common);
  const int status = cholmod.common.status;
  if (components < 0 || status < CHOLMOD_OK)
    throw std::runtime_error("CHOLMOD nested dissection ordering failed (status " + std::to_string(status) + ")");
  return perm;
}

template class SparseCholesky<double>;
template class SparseCholesky<std::complex<double>>;
template void permute_symmetric(const Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>&,
                                const std::vector<SuiteSparse_long>&, SuiteSparse_long,
                                Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>*);
template void permute_symmetric(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, SuiteSparse_long>&,
                                const std::vector<SuiteSparse_long>&, SuiteSparse_long,
                                Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, SuiteSparse_long>*);

}  // namespace cplslam
