// extend_symbolic() computes what CHOLMOD's analysis of a pre-permuted matrix
// computes (column counts, flops, nonzeros of L), in one go or extended as the
// matrix grows; and a factor made from it solves like one CHOLMOD analyzed.
#include "cholesky_symbolic.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <random>
#include <vector>

#include "sparse_cholesky.h"

namespace cplslam {
namespace {

using Complex = std::complex<double>;
using ComplexSparse = Eigen::SparseMatrix<Complex, Eigen::ColMajor, long>;

// The upper triangle of a random sparse Hermitian positive definite matrix
// of size n whose leading n0 x n0 block is that of the same seed's smaller one
// (a matrix that grew by trailing rows and columns).
ComplexSparse grown_upper(int n0, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 99);
  Eigen::MatrixXcd a = Eigen::MatrixXcd::Zero(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) {
      // Columns of the leading block draw as the smaller matrix did.
      if (pick(rng) >= (j < n0 ? 12 : 6)) continue;
      a(i, j) = Complex(u(rng), u(rng));
      a(j, i) = std::conj(a(i, j));
    }
  for (int i = 0; i < n; ++i) a(i, i) = 200.0;  // > any row's other entries for n <= 100
  const ComplexSparse full = a.sparseView();
  ComplexSparse upper = full.triangularView<Eigen::Upper>();
  upper.makeCompressed();
  return upper;
}

void expect_as_cholmod(const ComplexSparse& upper, const CholeskySymbolic& s) {
  SparseCholesky<Complex> reference;
  reference.analyze_prepermuted(upper);
  EXPECT_EQ(s.column_counts, reference.column_counts());
  EXPECT_DOUBLE_EQ(s.flops, reference.factor_flops());
  EXPECT_DOUBLE_EQ(s.nonzeros, reference.factor_nonzeros());
}

TEST(CholeskySymbolic, MatchesCholmodsAnalysis) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    const ComplexSparse upper = grown_upper(60, 60, seed);
    CholeskySymbolic s;
    extend_symbolic(upper, &s);
    expect_as_cholmod(upper, s);
  }
}

TEST(CholeskySymbolic, ExtendingToTrailingRowsEqualsAnalyzingTheGrownMatrix) {
  const ComplexSparse small = grown_upper(40, 40, 9);
  const ComplexSparse big = grown_upper(40, 55, 9);
  ASSERT_EQ(Eigen::MatrixXcd(big).topLeftCorner(40, 40), Eigen::MatrixXcd(small));
  CholeskySymbolic s;
  extend_symbolic(small, &s);
  extend_symbolic(big, &s);
  expect_as_cholmod(big, s);
  CholeskySymbolic whole;
  extend_symbolic(big, &whole);
  EXPECT_EQ(s.parent, whole.parent);
  EXPECT_THROW(extend_symbolic(small, &s), std::invalid_argument);
}

TEST(CholeskySymbolic, AFactorFromItSolvesAsCholmodsDoes) {
  const ComplexSparse upper = grown_upper(50, 50, 4);
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  SparseCholesky<Complex> ours, reference;
  ours.analyze_prepermuted(upper, s);
  reference.analyze_prepermuted(upper);
  ASSERT_TRUE(ours.factorize(upper));
  ASSERT_TRUE(reference.factorize(upper));
  EXPECT_TRUE(ours.is_simplicial());
  const Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(50, 2);
  EXPECT_LT((ours.solve(b) - reference.solve(b)).norm(), 1e-12 * reference.solve(b).norm());
  const Eigen::MatrixXcd a = Eigen::MatrixXcd(upper).selfadjointView<Eigen::Upper>();
  EXPECT_LT((a * ours.solve(b) - b).norm(), 1e-10 * b.norm());
}

}  // namespace
}  // namespace cplslam
