// The SSE2 and paired kernels of complex_kernels.h give bitwise what the
// plain loops give (the same products and sums in the same order), also on
// ranges of odd length and odd start (the paired loops' last single entry), and
// CPLSLAM_KERNELS=baseline keeps the AVX copies off (ctest's
// core_kernels_baseline runs the factorization and solver tests that way).
#include "complex_kernels.h"

#include <gtest/gtest.h>

#include <complex>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace cplslam {
namespace {

using Complex = std::complex<double>;

struct Column {
  std::vector<long> rows;
  std::vector<Complex> l;
  std::vector<double> real_l;
  std::vector<Complex> x;
};

// 40 entries on distinct rows of a 64-row vector, values of mixed size.
Column random_column(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Column c;
  for (long r = 0; r < 64; ++r)
    if (c.rows.size() < 40 && rng() % 3 != 0) c.rows.push_back(r);
  for (std::size_t q = 0; q < c.rows.size(); ++q) {
    c.l.emplace_back(u(rng) * 1e3, u(rng) * 1e-3);
    c.real_l.push_back(u(rng) * 7);
  }
  for (int r = 0; r < 64 * 2; ++r) c.x.emplace_back(u(rng), u(rng) * 1e5);
  return c;
}

TEST(ComplexKernels, EqualThePlainLoopsBitwise) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    const Column c = random_column(seed);
    const long all = static_cast<long>(c.rows.size());
    const Complex y(0.75, -1.25e2), y2(-3.5, 0.125);
    for (const auto& [begin, n] : {std::pair<long, long>{0, all}, {1, all}, {0, all - 1}, {3, 4}, {5, 5}}) {
      SCOPED_TRACE("entries " + std::to_string(begin) + " to " + std::to_string(n));

      std::vector<Complex> got = c.x, want = c.x;
      kernels::scatter_subtract(got.data(), c.rows.data(), c.l.data(), begin, n, y);
      for (long q = begin; q < n; ++q) want[c.rows[q]] -= c.l[q] * y;
      EXPECT_EQ(got, want) << "scatter_subtract";

      got = c.x, want = c.x;
      kernels::scatter_add(got.data(), c.rows.data(), c.l.data(), begin, n, y);
      for (long q = begin; q < n; ++q) want[c.rows[q]] += c.l[q] * y;
      EXPECT_EQ(got, want) << "scatter_add";

      Complex sum = 0;
      for (long q = begin; q < n; ++q) sum += std::conj(c.l[q]) * c.x[c.rows[q]];
      EXPECT_EQ(kernels::conj_dot(c.rows.data(), c.l.data(), begin, n, c.x.data()), sum) << "conj_dot";

      // Column 40 of a Hermitian upper triangle: its rows are <= 40 there.
      got = c.x, want = c.x;
      long end = begin;
      while (end < n && c.rows[end] <= 40) ++end;
      const Complex row = kernels::hermitian_column(got.data(), c.rows.data(), c.l.data(), begin, end, 40L, c.x.data());
      Complex want_row = 0;
      for (long q = begin; q < end; ++q) {
        want[c.rows[q]] += c.l[q] * c.x[40];
        if (c.rows[q] != 40) want_row += std::conj(c.l[q]) * c.x[c.rows[q]];
      }
      EXPECT_EQ(got, want) << "hermitian_column";
      EXPECT_EQ(row, want_row) << "hermitian_column's row";

      // Two right-hand sides stored row by row, complex and real factors.
      const Complex ys[2] = {y, y2};
      got = c.x, want = c.x;
      kernels::scatter_subtract_rows<2>(got.data(), c.rows.data(), c.l.data(), begin, n, ys);
      for (long q = begin; q < n; ++q)
        for (int k = 0; k < 2; ++k) want[c.rows[q] * 2 + k] -= c.l[q] * ys[k];
      EXPECT_EQ(got, want) << "scatter_subtract_rows, complex";

      got = c.x, want = c.x;
      kernels::scatter_subtract_rows<2>(got.data(), c.rows.data(), c.real_l.data(), begin, n, ys);
      for (long q = begin; q < n; ++q)
        for (int k = 0; k < 2; ++k) want[c.rows[q] * 2 + k] -= c.real_l[q] * ys[k];
      EXPECT_EQ(got, want) << "scatter_subtract_rows, real";

      for (const bool real : {false, true}) {
        Complex acc[2] = {y, y2}, want_acc[2] = {y, y2};
        if (real) {
          kernels::gather_subtract_rows<2>(acc, c.rows.data(), c.real_l.data(), begin, n, c.x.data());
        } else {
          kernels::gather_subtract_rows<2>(acc, c.rows.data(), c.l.data(), begin, n, c.x.data());
        }
        for (long q = begin; q < n; ++q)
          for (int k = 0; k < 2; ++k)
            want_acc[k] -= (real ? Complex(c.real_l[q]) : std::conj(c.l[q])) * c.x[c.rows[q] * 2 + k];
        EXPECT_EQ(acc[0], want_acc[0]) << "gather_subtract_rows, real " << real;
        EXPECT_EQ(acc[1], want_acc[1]) << "gather_subtract_rows, real " << real;
      }
    }
  }
}

TEST(ComplexKernels, BaselineWhenTheEnvironmentAsksForIt) {
  const char* forced = std::getenv("CPLSLAM_KERNELS");
  if (forced != nullptr && std::strcmp(forced, "baseline") == 0) {
    EXPECT_FALSE(kernels::use_avx_copies());
  } else if (!CPLSLAM_HAS_AVX_PATH) {
    EXPECT_FALSE(kernels::use_avx_copies());
  } else {
    GTEST_SKIP() << "AVX copies " << (kernels::use_avx_copies() ? "in use" : "not supported here");
  }
}

}  // namespace
}  // namespace cplslam
