// The complex multiply-add loops of the sparse factorization, the
// triangular solves (UpLookingCholesky, SparseCholesky's row-by-row solves,
// also a real factor's on complex right-hand sides) and M's sparse products
// (data_matrix.cpp), written with SSE2 (x86-64's baseline) where GCC emits
// scalar code: one complex product is two packed multiplies and an add,
//
//   l * y = [lr, li] * [yr, yr] + [li, lr] * [-yi, yi],
//
// instead of four scalar multiplies, two adds and the loads and stores of
// each half (measured: the factorization's inner loop 24 -> 13 instructions
// per multiply-add). The same products in the same order as the plain loops
// (each kernel's fallback, for other types and without SSE2), so results
// are bitwise the same.
#pragma once

#include <complex>
#include <cstdlib>
#include <cstring>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// Every kernel is inlined into its caller, so that a caller compiled for
// AVX (CPLSLAM_TARGET_AVX below) gets them in AVX's three-operand encoding
// too: the same operations, no fused multiply-adds, the same results.
#if defined(__GNUC__)
#define CPLSLAM_KERNEL inline __attribute__((always_inline))
#else
#define CPLSLAM_KERNEL inline
#endif

// The hot loops (the factorization, the triangular solves, M's products)
// are compiled twice on x86-64: for the baseline (SSE2) and for AVX, chosen
// at run time (use_avx_copies; dispatch below makes both copies of a loop). AVX's non-destructive three-operand forms save
// the register copies SSE2 needs around each multiply (measured: intel's
// streamed factorizations -14 % instructions).
#if defined(__x86_64__) && defined(__GNUC__)
#define CPLSLAM_HAS_AVX_PATH 1
#define CPLSLAM_TARGET_AVX __attribute__((target("avx")))
#else
#define CPLSLAM_HAS_AVX_PATH 0
#endif

namespace cplslam {
namespace kernels {

#if CPLSLAM_HAS_AVX_PATH
// Whether to take the AVX copies: this CPU (and its OS) runs AVX, and the
// environment does not say CPLSLAM_KERNELS=baseline (how the tests run the
// baseline copies on such a CPU). Asked once per process.
inline bool use_avx_copies() {
  static const bool has = [] {
    const char* forced = std::getenv("CPLSLAM_KERNELS");
    return __builtin_cpu_supports("avx") && !(forced != nullptr && std::strcmp(forced, "baseline") == 0);
  }();
  return has;
}
#else
inline bool use_avx_copies() { return false; }
#endif

// Runs `kernel()` compiled for AVX when use_avx_copies(), else for the
// baseline: one definition of a hot loop, two copies. `kernel` is a lambda
// marked CPLSLAM_KERNEL_LAMBDA (inlined into both callers below, with every
// CPLSLAM_KERNEL it calls), e.g.
//   return kernels::dispatch([&]() CPLSLAM_KERNEL_LAMBDA { return loop(a, b); });
#if defined(__GNUC__)
#define CPLSLAM_KERNEL_LAMBDA __attribute__((always_inline))
#else
#define CPLSLAM_KERNEL_LAMBDA
#endif
#if CPLSLAM_HAS_AVX_PATH
template <typename Kernel>
CPLSLAM_TARGET_AVX auto run_avx_copy(const Kernel& kernel) {
  return kernel();
}
#endif
template <typename Kernel>
CPLSLAM_KERNEL auto dispatch(const Kernel& kernel) {
#if CPLSLAM_HAS_AVX_PATH
  if (use_avx_copies()) return run_avx_copy(kernel);
#endif
  return kernel();
}

using Complex = std::complex<double>;

CPLSLAM_KERNEL double conj_of(double v) { return v; }
CPLSLAM_KERNEL Complex conj_of(Complex v) { return std::conj(v); }

#if defined(__SSE2__)
namespace sse2 {

// [re, im] of a complex held in one register.
CPLSLAM_KERNEL __m128d load(const Complex* v) { return _mm_loadu_pd(reinterpret_cast<const double*>(v)); }
CPLSLAM_KERNEL void store(Complex* v, __m128d r) { _mm_storeu_pd(reinterpret_cast<double*>(v), r); }
// (pshufd: a new register, where shufpd would first copy r)
CPLSLAM_KERNEL __m128d swap(__m128d r) { return _mm_castsi128_pd(_mm_shuffle_epi32(_mm_castpd_si128(r), 0x4E)); }
// a * b with b given as [br, br] and [-bi, bi].
CPLSLAM_KERNEL __m128d multiply(__m128d a, __m128d b_re, __m128d b_im) {
  return _mm_add_pd(_mm_mul_pd(a, b_re), _mm_mul_pd(swap(a), b_im));
}
CPLSLAM_KERNEL __m128d real_pair(Complex b) { return _mm_set1_pd(b.real()); }
CPLSLAM_KERNEL __m128d imag_pair(Complex b) { return _mm_set_pd(b.imag(), -b.imag()); }
// a * b for two registers: b's halves spread first.
CPLSLAM_KERNEL __m128d multiply(__m128d a, __m128d b) {
  const __m128d sign = _mm_set_pd(0.0, -0.0);  // flips the low half
  return multiply(a, _mm_unpacklo_pd(b, b), _mm_xor_pd(_mm_unpackhi_pd(b, b), sign));
}
// conj(a) * b = b * conj(a).
CPLSLAM_KERNEL __m128d conj_multiply(__m128d a, __m128d b) {
  const __m128d sign = _mm_set_pd(-0.0, 0.0);  // flips the high half
  return multiply(b, _mm_unpacklo_pd(a, a), _mm_xor_pd(_mm_unpackhi_pd(a, a), sign));
}

// The loops of the kernels below, same names, for complex values and long
// indices (a real factor's values in the *_rows ones where l is double).
CPLSLAM_KERNEL void scatter_subtract(Complex* x, const long* rows, const Complex* l, long begin, long end, Complex y) {
  const __m128d yr = real_pair(y), yi = imag_pair(y);
  const long* row = rows + begin;
  const long* const last = rows + end;
  for (const Complex* lq = l + begin; row < last; ++row, ++lq) {
    Complex* t = x + *row;
    store(t, _mm_sub_pd(load(t), multiply(load(lq), yr, yi)));
  }
}

CPLSLAM_KERNEL void scatter_add(Complex* x, const long* rows, const Complex* l, long begin, long end, Complex y) {
  const __m128d yr = real_pair(y), yi = imag_pair(y);
  for (long q = begin; q < end; ++q) {
    Complex* t = x + rows[q];
    store(t, _mm_add_pd(load(t), multiply(load(l + q), yr, yi)));
  }
}

CPLSLAM_KERNEL Complex conj_dot(const long* rows, const Complex* l, long begin, long end, const Complex* x) {
  __m128d sum = _mm_setzero_pd();
  for (long q = begin; q < end; ++q) sum = _mm_add_pd(sum, conj_multiply(load(l + q), load(x + rows[q])));
  Complex out;
  store(&out, sum);
  return out;
}

CPLSLAM_KERNEL Complex hermitian_column(Complex* out, const long* rows, const Complex* l, long begin, long end, long c,
                                        const Complex* y) {
  const __m128d yr = real_pair(y[c]), yi = imag_pair(y[c]);
  __m128d sum = _mm_setzero_pd();
  for (long q = begin; q < end; ++q) {
    const long r = rows[q];
    const __m128d v = load(l + q);
    store(out + r, _mm_add_pd(load(out + r), multiply(v, yr, yi)));
    if (r != c) sum = _mm_add_pd(sum, conj_multiply(v, load(y + r)));
  }
  Complex result;
  store(&result, sum);
  return result;
}

template <int K>
CPLSLAM_KERNEL void scatter_subtract_rows(Complex* x, const long* i, const Complex* l, long begin, long end,
                                          const Complex* y) {
  __m128d yr[K], yi[K];
  for (int c = 0; c < K; ++c) {
    yr[c] = real_pair(y[c]);
    yi[c] = imag_pair(y[c]);
  }
  for (long q = begin; q < end; ++q) {
    // v * y[c] = y[c] * v: the product commutes exactly (same two terms).
    const __m128d v = load(l + q), vs = swap(v);
    Complex* xi = x + i[q] * K;
    for (int c = 0; c < K; ++c)
      store(xi + c, _mm_sub_pd(load(xi + c), _mm_add_pd(_mm_mul_pd(v, yr[c]), _mm_mul_pd(vs, yi[c]))));
  }
}

template <int K>
CPLSLAM_KERNEL void scatter_subtract_rows(Complex* x, const long* i, const double* l, long begin, long end,
                                          const Complex* y) {
  __m128d yc[K];
  for (int c = 0; c < K; ++c) yc[c] = load(y + c);
  for (long q = begin; q < end; ++q) {
    const __m128d v = _mm_set1_pd(l[q]);  // real: one packed multiply
    Complex* xi = x + i[q] * K;
    for (int c = 0; c < K; ++c) store(xi + c, _mm_sub_pd(load(xi + c), _mm_mul_pd(v, yc[c])));
  }
}

template <int K>
CPLSLAM_KERNEL void gather_subtract_rows(Complex* y, const long* i, const Complex* l, long begin, long end,
                                         const Complex* x) {
  const __m128d sign = _mm_set_pd(-0.0, 0.0);  // flips the high half
  __m128d sum[K];
  for (int c = 0; c < K; ++c) sum[c] = load(y + c);
  for (long q = begin; q < end; ++q) {
    // conj(v) * x = x * conj(v): conj(v) = [vr, -vi] as [vr, vr], [vi, -vi].
    const __m128d v = load(l + q);
    const __m128d vr = _mm_unpacklo_pd(v, v);
    const __m128d vi = _mm_xor_pd(_mm_unpackhi_pd(v, v), sign);
    const Complex* xi = x + i[q] * K;
    for (int c = 0; c < K; ++c) sum[c] = _mm_sub_pd(sum[c], multiply(load(xi + c), vr, vi));
  }
  for (int c = 0; c < K; ++c) store(y + c, sum[c]);
}

template <int K>
CPLSLAM_KERNEL void gather_subtract_rows(Complex* y, const long* i, const double* l, long begin, long end,
                                         const Complex* x) {
  __m128d sum[K];
  for (int c = 0; c < K; ++c) sum[c] = load(y + c);
  for (long q = begin; q < end; ++q) {
    const __m128d v = _mm_set1_pd(l[q]);
    const Complex* xi = x + i[q] * K;
    for (int c = 0; c < K; ++c) sum[c] = _mm_sub_pd(sum[c], _mm_mul_pd(v, load(xi + c)));
  }
  for (int c = 0; c < K; ++c) store(y + c, sum[c]);
}

}  // namespace sse2
#define CPLSLAM_SSE2_KERNELS 1
#else
#define CPLSLAM_SSE2_KERNELS 0
#endif

// Two complex numbers per operation, for the loops whose operands come in
// pairs: the two right-hand sides of a row-by-row substitution at rank 2
// (adjacent in memory), and two entries of a factorization's column (two
// rows of x, loaded and stored half by half). Written with GCC's generic
// vectors, so one definition serves both copies: the AVX copy gets one
// 256-bit operation per pair, the baseline two SSE2 ones. Each lane does
// what the sse2 loops above do for its complex number (the same multiplies,
// adds and subtracts in the same order), so the results are bitwise the same
// (measured on city10000's augmented factor, 2026-12-16, 6 alternating
// runs: its rank-2 solve by L and L^H one-threaded, median 6.42 -> 5.18 ms,
// two-threaded 4.27 -> 3.21; its factorization, where the scatter is a
// smaller share, fastest run 35.3 -> 33.9 ms one-threaded).
#if CPLSLAM_SSE2_KERNELS && defined(__GNUC__)
namespace pairs {

// (No function here takes or returns a Pair by value: without AVX that
// changes the ABI, and GCC warns even where every call is inlined.)
typedef double Pair __attribute__((vector_size(32)));  // [re, im, re, im]
typedef double Half __attribute__((vector_size(16)));  // [re, im]

// Unaligned loads and stores of two complex numbers, or one.
CPLSLAM_KERNEL void load(Pair* r, const Complex* v) { std::memcpy(r, static_cast<const void*>(v), sizeof *r); }
CPLSLAM_KERNEL void store(Complex* v, const Pair& r) { std::memcpy(static_cast<void*>(v), &r, sizeof r); }
CPLSLAM_KERNEL Half load_half(const Complex* v) {
  Half r;
  std::memcpy(&r, static_cast<const void*>(v), sizeof r);
  return r;
}
CPLSLAM_KERNEL void store_half(Complex* v, Half r) { std::memcpy(static_cast<void*>(v), &r, sizeof r); }
#define CPLSLAM_PAIR_SWAP(r) __builtin_shufflevector(r, r, 1, 0, 3, 2)

// sse2::scatter_subtract, two entries (two rows of x) at a time; the last
// one of an odd count by sse2::scatter_subtract itself.
CPLSLAM_KERNEL void scatter_subtract(Complex* x, const long* rows, const Complex* l, long begin, long end, Complex y) {
  const Pair yr = {y.real(), y.real(), y.real(), y.real()};
  const Pair yi = {-y.imag(), y.imag(), -y.imag(), y.imag()};
  long q = begin;
  for (; q + 1 < end; q += 2) {
    Complex* t0 = x + rows[q];
    Complex* t1 = x + rows[q + 1];
    Pair v;
    load(&v, l + q);
    const Pair t = __builtin_shufflevector(load_half(t0), load_half(t1), 0, 1, 2, 3);
    const Pair r = t - (v * yr + CPLSLAM_PAIR_SWAP(v) * yi);
    store_half(t0, __builtin_shufflevector(r, r, 0, 1));
    store_half(t1, __builtin_shufflevector(r, r, 2, 3));
  }
  sse2::scatter_subtract(x, rows, l, q, end, y);  // the odd last entry, if any
}

// sse2::scatter_subtract_rows<2>, both right-hand sides at once.
CPLSLAM_KERNEL void scatter_subtract_rows(Complex* x, const long* i, const Complex* l, long begin, long end,
                                          const Complex* y) {
  const Pair yr = {y[0].real(), y[0].real(), y[1].real(), y[1].real()};
  const Pair yi = {-y[0].imag(), y[0].imag(), -y[1].imag(), y[1].imag()};
  for (long q = begin; q < end; ++q) {
    const Half v = load_half(l + q);
    Complex* xi = x + i[q] * 2;
    Pair t;
    load(&t, xi);
    store(xi, t - (__builtin_shufflevector(v, v, 0, 1, 0, 1) * yr + __builtin_shufflevector(v, v, 1, 0, 1, 0) * yi));
  }
}

CPLSLAM_KERNEL void scatter_subtract_rows(Complex* x, const long* i, const double* l, long begin, long end,
                                          const Complex* y) {
  Pair yc;
  load(&yc, y);
  for (long q = begin; q < end; ++q) {
    Complex* xi = x + i[q] * 2;
    Pair t;
    load(&t, xi);
    store(xi, t - Pair{l[q], l[q], l[q], l[q]} * yc);
  }
}

// sse2::gather_subtract_rows<2>: conj(v) * x as x * [vr, vr] + swap(x) *
// [vi, -vi], for both right-hand sides.
CPLSLAM_KERNEL void gather_subtract_rows(Complex* y, const long* i, const Complex* l, long begin, long end,
                                         const Complex* x) {
  Pair sum;
  load(&sum, y);
  for (long q = begin; q < end; ++q) {
    const Complex v = l[q];
    Pair xi;
    load(&xi, x + i[q] * 2);
    sum = sum - (xi * Pair{v.real(), v.real(), v.real(), v.real()} +
                 CPLSLAM_PAIR_SWAP(xi) * Pair{v.imag(), -v.imag(), v.imag(), -v.imag()});
  }
  store(y, sum);
}

CPLSLAM_KERNEL void gather_subtract_rows(Complex* y, const long* i, const double* l, long begin, long end,
                                         const Complex* x) {
  Pair sum;
  load(&sum, y);
  for (long q = begin; q < end; ++q) {
    Pair xi;
    load(&xi, x + i[q] * 2);
    sum = sum - Pair{l[q], l[q], l[q], l[q]} * xi;
  }
  store(y, sum);
}

#undef CPLSLAM_PAIR_SWAP
}  // namespace pairs
#define CPLSLAM_PAIR_KERNELS 1
#else
#define CPLSLAM_PAIR_KERNELS 0
#endif

// Whether the SSE2 loops serve these types.
template <typename Scalar, typename X, typename Index>
constexpr bool has_sse2_loop = CPLSLAM_SSE2_KERNELS && std::is_same_v<X, Complex> && std::is_same_v<Index, long> &&
                               (std::is_same_v<Scalar, Complex> || std::is_same_v<Scalar, double>);

// x[rows[q]] -= l[q] * y for q in [begin, end): a column of L scattered into
// a dense row (the up-looking factorization's inner loop).
template <typename Scalar, typename Index>
CPLSLAM_KERNEL void scatter_subtract(Scalar* x, const Index* rows, const Scalar* l, Index begin, Index end, Scalar y) {
#if CPLSLAM_PAIR_KERNELS
  if constexpr (std::is_same_v<Scalar, Complex> && std::is_same_v<Index, long>) {
    return pairs::scatter_subtract(x, rows, l, begin, end, y);
  }
#endif
  for (Index q = begin; q < end; ++q) x[rows[q]] -= l[q] * y;
}

// x[rows[q]] += l[q] * y for q in [begin, end): a sparse column times a
// scalar added into a dense vector (M's products, data_matrix.cpp).
template <typename Index>
CPLSLAM_KERNEL void scatter_add(Complex* x, const Index* rows, const Complex* l, Index begin, Index end, Complex y) {
#if CPLSLAM_SSE2_KERNELS
  if constexpr (std::is_same_v<Index, long>) return sse2::scatter_add(x, rows, l, begin, end, y);
#endif
  for (Index q = begin; q < end; ++q) x[rows[q]] += l[q] * y;
}

// The sum of conj(l[q]) * x[rows[q]] over q in [begin, end), from 0 in
// that order: a sparse column's adjoint times a dense vector.
template <typename Index>
CPLSLAM_KERNEL Complex conj_dot(const Index* rows, const Complex* l, Index begin, Index end, const Complex* x) {
#if CPLSLAM_SSE2_KERNELS
  if constexpr (std::is_same_v<Index, long>) return sse2::conj_dot(rows, l, begin, end, x);
#endif
  Complex sum = 0;
  for (Index q = begin; q < end; ++q) sum += std::conj(l[q]) * x[rows[q]];
  return sum;
}

// Column c of a Hermitian matrix's upper triangle (rows[q], l[q]) times y,
// both ways: out[rows[q]] += l[q] * y[c], and the sum of conj(l[q]) *
// y[rows[q]] over the entries off the diagonal, which is returned (the
// lower triangle's row c).
template <typename Index>
CPLSLAM_KERNEL Complex hermitian_column(Complex* out, const Index* rows, const Complex* l, Index begin, Index end,
                                        Index c, const Complex* y) {
#if CPLSLAM_SSE2_KERNELS
  if constexpr (std::is_same_v<Index, long>) return sse2::hermitian_column(out, rows, l, begin, end, c, y);
#endif
  const Complex yc = y[c];
  Complex sum = 0;
  for (Index q = begin; q < end; ++q) {
    const Index r = rows[q];
    out[r] += l[q] * yc;
    if (r != c) sum += std::conj(l[q]) * y[r];
  }
  return sum;
}

// x[i[q] * K + c] -= l[q] * y[c] for q in [begin, end), c < K: a column of
// L times K right-hand sides stored row by row (forward substitution).
template <int K, typename Scalar, typename X, typename Index>
CPLSLAM_KERNEL void scatter_subtract_rows(X* x, const Index* i, const Scalar* l, Index begin, Index end, const X* y) {
#if CPLSLAM_PAIR_KERNELS
  if constexpr (K == 2 && has_sse2_loop<Scalar, X, Index>) return pairs::scatter_subtract_rows(x, i, l, begin, end, y);
#endif
#if CPLSLAM_SSE2_KERNELS
  if constexpr ((K == 1 || K == 2) && has_sse2_loop<Scalar, X, Index>) {
    return sse2::scatter_subtract_rows<K>(x, i, l, begin, end, y);
  }
#endif
  for (Index q = begin; q < end; ++q) {
    const Scalar v = l[q];
    X* xi = x + i[q] * K;
    for (int c = 0; c < K; ++c) xi[c] -= v * y[c];
  }
}

// y[c] -= conj(l[q]) * x[i[q] * K + c] for q in [begin, end), c < K: the
// adjoint substitution's gather, the K sums kept in registers.
template <int K, typename Scalar, typename X, typename Index>
CPLSLAM_KERNEL void gather_subtract_rows(X* y, const Index* i, const Scalar* l, Index begin, Index end, const X* x) {
#if CPLSLAM_PAIR_KERNELS
  if constexpr (K == 2 && has_sse2_loop<Scalar, X, Index>) return pairs::gather_subtract_rows(y, i, l, begin, end, x);
#endif
#if CPLSLAM_SSE2_KERNELS
  if constexpr ((K == 1 || K == 2) && has_sse2_loop<Scalar, X, Index>) {
    return sse2::gather_subtract_rows<K>(y, i, l, begin, end, x);
  }
#endif
  for (Index q = begin; q < end; ++q) {
    const Scalar v = conj_of(l[q]);
    const X* xi = x + i[q] * K;
    for (int c = 0; c < K; ++c) y[c] -= v * xi[c];
  }
}

}  // namespace kernels
}  // namespace cplslam
