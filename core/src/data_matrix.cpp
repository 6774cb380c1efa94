#include "data_matrix.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "complex_kernels.h"
#include "cplslam/errors.h"

namespace cplslam {
namespace {

using Complex = std::complex<double>;

// out += A Y for a compressed column-major A (a scatter per column of A).
void add_product(const ComplexSparse& a, const Eigen::MatrixXcd& y, Eigen::MatrixXcd& out) {
  const SpIndex* outer = a.outerIndexPtr();
  const SpIndex* inner = a.innerIndexPtr();
  const Complex* value = a.valuePtr();
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    Complex* o = out.col(j).data();
    const Complex* yj = y.col(j).data();
    for (SpIndex c = 0; c < a.outerSize(); ++c) kernels::scatter_add(o, inner, value, outer[c], outer[c + 1], yj[c]);
  }
}

// out += A Y for a Hermitian A given by its upper triangle (compressed,
// column-major): each entry off the diagonal serves both triangles.
CPLSLAM_KERNEL void add_hermitian_product_kernel(const ComplexSparse& upper, const Eigen::MatrixXcd& y,
                                                 Eigen::MatrixXcd& out) {
  const SpIndex* outer = upper.outerIndexPtr();
  const SpIndex* inner = upper.innerIndexPtr();
  const Complex* value = upper.valuePtr();
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    Complex* o = out.col(j).data();
    const Complex* yj = y.col(j).data();
    for (SpIndex c = 0; c < upper.outerSize(); ++c)
      o[c] += kernels::hermitian_column(o, inner, value, outer[c], outer[c + 1], c, yj);
  }
}

// The same into K = y.cols() columns stored row by row (out[i * K + j]): one
// pass over A for all columns.
template <int K>
CPLSLAM_KERNEL void add_product_rows_kernel(const ComplexSparse& a, const Eigen::MatrixXcd& y, Complex* out) {
  const SpIndex* outer = a.outerIndexPtr();
  const SpIndex* inner = a.innerIndexPtr();
  const Complex* value = a.valuePtr();
  const Eigen::Index k = K > 0 ? K : y.cols();
  if constexpr (K == 1) {
    for (SpIndex c = 0; c < a.outerSize(); ++c) kernels::scatter_add(out, inner, value, outer[c], outer[c + 1], y(c, 0));
    return;
  }
  for (SpIndex c = 0; c < a.outerSize(); ++c)
    for (SpIndex p = outer[c]; p < outer[c + 1]; ++p) {
      Complex* o = out + inner[p] * k;
      for (Eigen::Index j = 0; j < k; ++j) o[j] += value[p] * y(c, j);
    }
}

// out -= A^H X for X stored row by row (as add_product_rows writes it).
template <int K>
CPLSLAM_KERNEL void subtract_adjoint_product_rows_kernel(const ComplexSparse& a, const Complex* x,
                                                         Eigen::MatrixXcd& out) {
  const SpIndex* outer = a.outerIndexPtr();
  const SpIndex* inner = a.innerIndexPtr();
  const Complex* value = a.valuePtr();
  const Eigen::Index k = K > 0 ? K : out.cols();
  Complex sum[K > 0 ? K : 1];
  if constexpr (K == 1) {
    for (SpIndex c = 0; c < a.outerSize(); ++c) out(c, 0) -= kernels::conj_dot(inner, value, outer[c], outer[c + 1], x);
    return;
  }
  for (SpIndex c = 0; c < a.outerSize(); ++c) {
    if (K > 0) {
      for (Eigen::Index j = 0; j < k; ++j) sum[j] = 0;
      for (SpIndex p = outer[c]; p < outer[c + 1]; ++p) {
        const Complex v = std::conj(value[p]);
        const Complex* xi = x + inner[p] * k;
        for (Eigen::Index j = 0; j < k; ++j) sum[j] += v * xi[j];
      }
      for (Eigen::Index j = 0; j < k; ++j) out(c, j) -= sum[j];
    } else {
      for (SpIndex p = outer[c]; p < outer[c + 1]; ++p) {
        const Complex v = std::conj(value[p]);
        const Complex* xi = x + inner[p] * k;
        for (Eigen::Index j = 0; j < k; ++j) out(c, j) -= v * xi[j];
      }
    }
  }
}

// The kernels above, each compiled for the baseline and for AVX and chosen
// for this CPU (complex_kernels.h).
void add_hermitian_product(const ComplexSparse& upper, const Eigen::MatrixXcd& y, Eigen::MatrixXcd& out) {
  kernels::dispatch([&]() CPLSLAM_KERNEL_LAMBDA { add_hermitian_product_kernel(upper, y, out); });
}
template <int K>
void add_product_rows(const ComplexSparse& a, const Eigen::MatrixXcd& y, Complex* out) {
  kernels::dispatch([&]() CPLSLAM_KERNEL_LAMBDA { add_product_rows_kernel<K>(a, y, out); });
}
template <int K>
void subtract_adjoint_product_rows(const ComplexSparse& a, const Complex* x, Eigen::MatrixXcd& out) {
  kernels::dispatch([&]() CPLSLAM_KERNEL_LAMBDA { subtract_adjoint_product_rows_kernel<K>(a, x, out); });
}

// *work = Lambda^-1 Theta Y, row by row (one pass over Theta and over L for
// all K columns).
template <int K>
void lambda_inverse_theta(const ComplexSparse& theta, const SparseCholesky<double>& lambda, const Eigen::MatrixXcd& y,
                          std::vector<Complex>* work) {
  work->assign(static_cast<std::size_t>(theta.rows() * y.cols()), Complex(0));
  add_product_rows<K>(theta, y, work->data());
  lambda.solve_rows(work->data(), y.cols());
}

// M's second term, out -= Theta^H Lambda^-1 Theta Y.
template <int K>
void subtract_schur_term(const ComplexSparse& theta, const SparseCholesky<double>& lambda, const Eigen::MatrixXcd& y,
                         std::vector<Complex>* work, Eigen::MatrixXcd& out) {
  lambda_inverse_theta<K>(theta, lambda, y, work);
  subtract_adjoint_product_rows<K>(theta, work->data(), out);
}

// out -= A^H X for a compressed column-major A (a dot product per column of A).
void subtract_adjoint_product(const ComplexSparse& a, const Eigen::MatrixXcd& x, Eigen::MatrixXcd& out) {
  const SpIndex* outer = a.outerIndexPtr();
  const SpIndex* inner = a.innerIndexPtr();
  const Complex* value = a.valuePtr();
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    Complex* o = out.col(j).data();
    const Complex* xj = x.col(j).data();
    for (SpIndex c = 0; c < a.outerSize(); ++c) o[c] -= kernels::conj_dot(inner, value, outer[c], outer[c + 1], xj);
  }
}

}  // namespace

DataMatrix::DataMatrix(const ProblemMatrices& problem) : problem_(problem) {
  if (problem.num_beta == 0) return;
  lambda_factor_.analyze_prepermuted(problem.lambda_upper, problem.lambda_symbolic);
  if (!lambda_factor_.factorize(problem.lambda_upper)) {
    // A connected graph's Lambda is positive definite (solve_from checks
    // connectivity first): this one is only numerically singular.
    char range[96];
    std::snprintf(range, sizeof range, "largest diagonal entry %.3g, median %.3g", problem.scale,
                  typical_diagonal(problem));
    throw IllConditionedGraphError(std::string("translation block Lambda is numerically singular (") + range +
                                   "): measurement weights too far apart for double precision");
  }
}

Eigen::MatrixXcd DataMatrix::apply(const Eigen::MatrixXcd& y) const {
  ++products_;
  Eigen::MatrixXcd out = Eigen::MatrixXcd::Zero(y.rows(), y.cols());
  add_hermitian_product(problem_.q, y, out);
  if (problem_.num_beta == 0) return out;
  if (lambda_factor_.is_simplicial()) {
    if (y.cols() == 1) subtract_schur_term<1>(problem_.theta, lambda_factor_, y, &work_, out);
    else if (y.cols() == 2) subtract_schur_term<2>(problem_.theta, lambda_factor_, y, &work_, out);
    else subtract_schur_term<0>(problem_.theta, lambda_factor_, y, &work_, out);
    return out;
  }
  Eigen::MatrixXcd ty = Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(problem_.num_beta), y.cols());
  add_product(problem_.theta, y, ty);
  subtract_adjoint_product(problem_.theta, lambda_factor_.solve_complex(ty), out);
  return out;
}

Eigen::MatrixXcd DataMatrix::dense() const {
  const auto n = static_cast<Eigen::Index>(dimension());
  return apply(Eigen::MatrixXcd::Identity(n, n));
}

Eigen::VectorXcd DataMatrix::recover_beta(const Eigen::VectorXcd& z) const {
  if (problem_.num_beta == 0) return Eigen::VectorXcd();
  if (lambda_factor_.is_simplicial()) {
    lambda_inverse_theta<1>(problem_.theta, lambda_factor_, z, &work_);
    Eigen::VectorXcd beta(static_cast<Eigen::Index>(problem_.num_beta));
    for (Eigen::Index i = 0; i < beta.size(); ++i) beta(i) = -work_[static_cast<std::size_t>(problem_.beta_pinv[static_cast<std::size_t>(i)])];
    return beta;
  }
  Eigen::MatrixXcd tz = Eigen::MatrixXcd::Zero(static_cast<Eigen::Index>(problem_.num_beta), 1);
  add_product(problem_.theta, z, tz);
  const Eigen::MatrixXcd x = lambda_factor_.solve_complex(tz);
  Eigen::VectorXcd beta(x.rows());
  for (Eigen::Index i = 0; i < beta.size(); ++i) beta(i) = -x(static_cast<Eigen::Index>(problem_.beta_pinv[static_cast<std::size_t>(i)]), 0);
  return beta;
}

}  // namespace cplslam
