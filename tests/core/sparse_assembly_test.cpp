// assemble_columns() gives what Eigen's setFromTriplets gives: duplicates
// summed, rows sorted in every column, empty columns kept; add_compressed()
// the sum of two such matrices.
#include "sparse_assembly.h"

#include <gtest/gtest.h>

#include <complex>
#include <random>
#include <vector>

namespace cplslam {
namespace {

template <typename Scalar>
void expect_same_as_eigen(long rows, long cols, const std::vector<Eigen::Triplet<Scalar, long>>& t) {
  Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long> ours, eigen(rows, cols);
  assemble_columns(rows, cols, t, &ours);
  eigen.setFromTriplets(t.begin(), t.end());
  eigen.makeCompressed();
  ASSERT_TRUE(ours.isCompressed());
  ASSERT_EQ(ours.rows(), rows);
  ASSERT_EQ(ours.cols(), cols);
  ASSERT_EQ(ours.nonZeros(), eigen.nonZeros());
  for (long c = 0; c <= cols; ++c) EXPECT_EQ(ours.outerIndexPtr()[c], eigen.outerIndexPtr()[c]) << c;
  for (long k = 0; k < ours.nonZeros(); ++k) {
    EXPECT_EQ(ours.innerIndexPtr()[k], eigen.innerIndexPtr()[k]) << k;
    EXPECT_NEAR(std::abs(ours.valuePtr()[k] - eigen.valuePtr()[k]), 0.0, 1e-12) << k;
  }
}

// The same compressed arrays (values to round-off).
void expect_same_compressed(const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>& a,
                            const Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>& expected) {
  ASSERT_TRUE(a.isCompressed());
  ASSERT_EQ(a.rows(), expected.rows());
  ASSERT_EQ(a.cols(), expected.cols());
  ASSERT_EQ(a.nonZeros(), expected.nonZeros());
  for (long c = 0; c <= a.cols(); ++c) EXPECT_EQ(a.outerIndexPtr()[c], expected.outerIndexPtr()[c]) << c;
  for (long k = 0; k < a.nonZeros(); ++k) {
    EXPECT_EQ(a.innerIndexPtr()[k], expected.innerIndexPtr()[k]) << k;
    EXPECT_NEAR(std::abs(a.valuePtr()[k] - expected.valuePtr()[k]), 0.0, 1e-12) << k;
  }
}

TEST(SparseAssembly, SumsDuplicatesAndSortsRowsAsEigenDoes) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<long> row(0, 39), col(0, 29);
  std::uniform_real_distribution<double> v(-1, 1);
  std::vector<Eigen::Triplet<std::complex<double>, long>> t;
  for (int k = 0; k < 400; ++k) t.emplace_back(row(rng), col(rng), std::complex<double>(v(rng), v(rng)));
  t.emplace_back(5, 5, 1.0);
  t.emplace_back(5, 5, 2.0);  // an explicit duplicate
  expect_same_as_eigen(40, 30, t);
}

TEST(SparseAssembly, EmptyColumnsAndNoTerms) {
  expect_same_as_eigen<double>(4, 6, {{0, 5, 1.0}, {3, 0, 2.0}, {3, 0, -2.0}});
  expect_same_as_eigen<double>(3, 3, {});
}

TEST(SparseAssembly, AddCompressedEqualsTheSumWithTheSmallerMatrixLeading) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> v(-1, 1);
  using Matrix = Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>;
  std::vector<Eigen::Triplet<std::complex<double>, long>> ta, tb;
  std::uniform_int_distribution<long> ra(0, 19), ca(0, 14), rb(0, 29), cb(0, 24);
  for (int k = 0; k < 120; ++k) ta.emplace_back(ra(rng), ca(rng), std::complex<double>(v(rng), v(rng)));
  for (int k = 0; k < 60; ++k) tb.emplace_back(rb(rng), cb(rng), std::complex<double>(v(rng), v(rng)));
  for (const auto& t : ta) tb.emplace_back(t.row(), t.col(), 0.5);  // overlapping entries too
  Matrix a, b, sum;
  assemble_columns(20L, 15L, ta, &a);
  assemble_columns(30L, 25L, tb, &b);
  add_compressed(a, b, &sum);
  std::vector<Eigen::Triplet<std::complex<double>, long>> both = ta;
  both.insert(both.end(), tb.begin(), tb.end());
  Matrix expected;
  assemble_columns(30L, 25L, both, &expected);
  expect_same_compressed(sum, expected);
  EXPECT_THROW(add_compressed(b, a, &sum), std::logic_error);
}

TEST(SparseAssembly, AddInPlaceAddsToOldEntriesAndAppendsNewColumns) {
  // Terms on a's entries in a's columns, anything in the columns beyond (and
  // rows beyond), duplicates among them: a += terms in place equals
  // add_compressed's sum.
  using Matrix = Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, long>;
  using Terms = std::vector<Eigen::Triplet<std::complex<double>, long>>;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> v(-1, 1);
  Terms ta, tb;
  std::uniform_int_distribution<long> ra(0, 19), ca(0, 14), rb(0, 29), cb(15, 24);
  for (int k = 0; k < 80; ++k) ta.emplace_back(ra(rng), ca(rng), std::complex<double>(v(rng), v(rng)));
  for (std::size_t k = 0; k < ta.size(); k += 3) tb.emplace_back(ta[k].row(), ta[k].col(), 0.5);
  for (int k = 0; k < 40; ++k) tb.emplace_back(rb(rng), cb(rng), std::complex<double>(v(rng), v(rng)));
  tb.push_back(tb.back());  // a duplicate
  Matrix a, b, expected;
  assemble_columns(20L, 15L, ta, &a);
  assemble_columns(30L, 25L, tb, &b);
  add_compressed(a, b, &expected);
  const Terms summed = summed_terms(tb);
  EXPECT_LT(summed.size(), tb.size());
  ASSERT_TRUE(fits_in_place(a, 30L, 25L, summed));
  add_in_place(&a, 30L, 25L, summed);
  expect_same_compressed(a, expected);
  // A new entry in an old column, or a smaller result, does not fit:
  // refused, a unchanged.
  const Matrix before = a;
  const Terms old_column{{29, 3, 1.0}};
  EXPECT_FALSE(fits_in_place(a, 30L, 26L, old_column));
  EXPECT_THROW(add_in_place(&a, 30L, 26L, old_column), std::logic_error);
  EXPECT_FALSE(fits_in_place(a, 30L, 24L, Terms{}));
  EXPECT_EQ(Eigen::MatrixXcd(a), Eigen::MatrixXcd(before));
}

}  // namespace
}  // namespace cplslam
