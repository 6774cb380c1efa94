#include "sparse_cholesky.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace cplslam {
namespace {

template <typename Scalar>
constexpr int cholmod_xtype() {
  return std::is_same_v<Scalar, double> ? CHOLMOD_REAL : CHOLMOD_COMPLEX;
}

// A non-owning cholmod_sparse view of a compressed Eigen lower triangle.
template <typename Scalar>
cholmod_sparse view_of(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SuiteSparse_long>& m) {
  if (!m.isCompressed()) throw std::logic_error("SparseCholesky: matrix must be compressed");
  cholmod_sparse a;
  std::memset(&a, 0, sizeof(a));
  a.nrow = static_cast<size_t>(m.rows());
  a.ncol = static_cast<size_t>(m.cols());
  a.nzmax = static_cast<size_t>(m.nonZeros());
  a.p = const_cast<SuiteSparse_long*>(m.outerIndexPtr());
  a.i = const_cast<SuiteSparse_long*>(m.innerIndexPtr());
  a.x = const_cast<Scalar*>(m.valuePtr());
  a.stype = -1;  // lower triangle holds the matrix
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
  return factor_ == nullptr ? 0 : static_cast<Index>(factor_->n);
}

template <typename Scalar>
void SparseCholesky<Scalar>::analyze(const SparseMatrix& lower) {
  if (factor_ != nullptr) cholmod_l_free_factor(&factor_, &common_);
  factorized_ = false;
  cholmod_sparse a = view_of(lower);
  factor_ = cholmod_l_analyze(&a, &common_);
  if (factor_ == nullptr)
    throw std::runtime_error("CHOLMOD analyze failed (status " + std::to_string(common_.status) + ")");
}

template <typename Scalar>
void SparseCholesky<Scalar>::analyze(const SparseMatrix& lower, const std::vector<Index>& perm) {
  if (perm.size() != static_cast<std::size_t>(lower.rows()))
    throw std::logic_error("SparseCholesky: permutation size does not match the matrix");
  if (factor_ != nullptr) cholmod_l_free_factor(&factor_, &common_);
  factorized_ = false;
  cholmod_sparse a = view_of(lower);
  common_.method[0].ordering = CHOLMOD_GIVEN;
  factor_ = cholmod_l_analyze_p(&a, const_cast<Index*>(perm.data()), nullptr, 0, &common_);
  common_.method[0].ordering = CHOLMOD_AMD;
  if (factor_ == nullptr)
    throw std::runtime_error("CHOLMOD analyze (given ordering) failed (status " +
                             std::to_string(common_.status) + ")");
}

template <typename Scalar>
bool SparseCholesky<Scalar>::factorize(const SparseMatrix& lower) {
  if (factor_ == nullptr || factor_->n != static_cast<size_t>(lower.rows())) analyze(lower);
  cholmod_sparse a = view_of(lower);
  cholmod_l_factorize(&a, factor_, &common_);
  if (common_.status < CHOLMOD_OK)
    throw std::runtime_error("CHOLMOD factorize failed (status " + std::to_string(common_.status) + ")");
  factorized_ = factor_->minor == factor_->n;
  return factorized_;
}

template <typename Scalar>
typename SparseCholesky<Scalar>::DenseMatrix SparseCholesky<Scalar>::solve(const DenseMatrix& rhs) const {
  if (!factorized_) throw std::logic_error("SparseCholesky::solve without a successful factorization");
  // CHOLMOD does not write B; the view only needs a non-const pointer.
  cholmod_dense bv = view_of(const_cast<DenseMatrix&>(rhs));
  if (cholmod_l_solve2(CHOLMOD_A, factor_, &bv, nullptr, &x_, nullptr, &y_work_, &e_work_, &common_) == 0)
    throw std::runtime_error("CHOLMOD solve failed");
  return Eigen::Map<DenseMatrix>(static_cast<Scalar*>(x_->x), rhs.rows(), rhs.cols());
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
  return common_.lnz;
}

std::vector<SuiteSparse_long> amd_ordering(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>& lower) {
  std::vector<SuiteSparse_long> perm(static_cast<std::size_t>(lower.rows()));
  if (perm.empty()) return perm;
  cholmod_common common;
  cholmod_l_start(&common);
  common.print = 0;
  cholmod_sparse a = view_of(lower);
  const int ok = cholmod_l_amd(&a, nullptr, 0, perm.data(), &common);
  cholmod_l_finish(&common);
  if (ok == 0) throw std::runtime_error("CHOLMOD AMD ordering failed");
  return perm;
}

template class SparseCholesky<double>;
template class SparseCholesky<std::complex<double>>;

}  // namespace cplslam
