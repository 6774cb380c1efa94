// UpLookingCholesky factors as CHOLMOD does (same L, to round-off), real and
// complex; reports the first non-positive pivot as minor(); factors again
// correctly after a failure; and refuses a matrix it was not laid out for.
// Split over two threads (SubtreePartition), the factor and minor() are
// those of one thread, bit for bit.
#include "up_looking_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <cstring>
#include <random>
#include <limits>
#include <stdexcept>
#include <string>

#include "cholesky_symbolic.h"
#include "random_sparse.h"
#include "second_thread.h"
#include "sparse_cholesky.h"

namespace cplslam {
namespace {

using Complex = std::complex<double>;
using testing::grown_upper;

template <typename Scalar>
using Sparse = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long>;
template <typename Scalar>
using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

// The factor as a dense lower triangle, from its arrays.
template <typename Scalar>
Dense<Scalar> dense_factor(const UpLookingCholesky<Scalar>& f) {
  Dense<Scalar> l = Dense<Scalar>::Zero(f.size(), f.size());
  for (long j = 0; j < f.size(); ++j) {
    const long p = f.column_starts()[j];
    EXPECT_EQ(f.row_indices()[p], j) << "diagonal first in column " << j;
    for (long q = p; q < p + f.column_counts()[j]; ++q) {
      if (q > p) {
        EXPECT_GT(f.row_indices()[q], f.row_indices()[q - 1]) << "rows increase in column " << j;
      }
      l(f.row_indices()[q], j) = f.values()[q];
    }
  }
  return l;
}

template <typename Scalar>
void expect_factor_of(const Sparse<Scalar>& upper) {
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  UpLookingCholesky<Scalar> f(s);
  ASSERT_TRUE(f.factorize(upper));
  EXPECT_EQ(f.minor(), f.size());
  const Dense<Scalar> a = Dense<Scalar>(upper).template selfadjointView<Eigen::Upper>();
  const Dense<Scalar> expected = a.llt().matrixL();
  EXPECT_LT((dense_factor(f) - expected).norm(), 1e-13 * expected.norm());
}

TEST(UpLookingCholesky, FactorEqualsTheDenseCholeskyFactor) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    expect_factor_of(grown_upper<Complex>(70, 70, seed));
    expect_factor_of(grown_upper<double>(70, 70, seed));
  }
}

// Through SparseCholesky (analyze_prepermuted with an analysis: this
// factorization) against CHOLMOD's own analysis and factorization; complex
// right-hand sides also for a real factor.
template <typename Scalar>
void expect_solves_as_cholmod(const Sparse<Scalar>& upper) {
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  SparseCholesky<Scalar> ours, reference;
  ours.analyze_prepermuted(upper, s);
  reference.analyze_prepermuted(upper);
  ASSERT_TRUE(ours.factorize(upper));
  ASSERT_TRUE(reference.factorize(upper));
  EXPECT_TRUE(ours.is_simplicial());
  EXPECT_TRUE(ours.takes_diagonal_shift());
  const Dense<Scalar> b = Dense<Scalar>::Random(upper.rows(), 3);
  for (const auto& [x, y] : {std::pair{ours.solve(b), reference.solve(b)},
                             std::pair{ours.solve_lower(b), reference.solve_lower(b)},
                             std::pair{ours.solve_lower_adjoint(b), reference.solve_lower_adjoint(b)}})
    EXPECT_LT((x - y).norm(), 1e-12 * y.norm());
  const Eigen::MatrixXcd c = Eigen::MatrixXcd::Random(upper.rows(), 2);
  EXPECT_LT((ours.solve_complex(c) - reference.solve_complex(c)).norm(), 1e-12 * reference.solve_complex(c).norm());
}

TEST(UpLookingCholesky, SolvesAsCholmodsFactorDoes) {
  expect_solves_as_cholmod(grown_upper<Complex>(60, 60, 8));
  expect_solves_as_cholmod(grown_upper<double>(60, 60, 8));
}

// A kept analysis keeps the factor simplicial (this factorization) below
// SparseCholesky::kSupernodalFlopsPerNonzero and hands it to CHOLMOD's
// supernodal factorization above: a dense n x n factor has ~2n/3 flops per
// nonzero (67 at n = 100, above CHOLMOD's own switch of 40; 134 at n = 200).
TEST(UpLookingCholesky, KeptAnalysesGoSupernodalOnlyAboveTheirOwnSwitch) {
  for (const int n : {100, 200}) {
    Eigen::MatrixXcd a = Eigen::MatrixXcd::Random(n, n);
    a = a * a.adjoint() + Eigen::MatrixXcd::Identity(n, n) * static_cast<double>(n);
    const Sparse<Complex> upper = Eigen::MatrixXcd(a.triangularView<Eigen::Upper>()).sparseView();
    CholeskySymbolic s;
    extend_symbolic(upper, &s);
    const double per_nonzero = s.flops / s.nonzeros;
    SparseCholesky<Complex> chol;
    chol.analyze_prepermuted(upper, s);
    ASSERT_TRUE(chol.factorize(upper));
    EXPECT_EQ(chol.is_simplicial(), per_nonzero < SparseCholesky<Complex>::kSupernodalFlopsPerNonzero)
        << n << " x " << n << ": " << per_nonzero << " flops per nonzero";
    EXPECT_EQ(chol.takes_diagonal_shift(), n == 100);
    const Eigen::VectorXcd b = Eigen::VectorXcd::Random(n);
    const Eigen::MatrixXcd x = chol.solve(b);
    EXPECT_LT((a * x - b).norm(), 1e-10 * b.norm()) << n;
  }
}

TEST(UpLookingCholesky, FactorsWithADiagonalShiftAsWithItWrittenIn) {
  const Sparse<Complex> upper = grown_upper<Complex>(40, 40, 3);
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  Eigen::VectorXd shift = Eigen::VectorXd::Zero(40);
  for (int k = 0; k < 40; k += 3) shift(k) = 7.5;
  Sparse<Complex> written = upper;
  for (int k = 0; k < 40; ++k) written.coeffRef(k, k) += shift(k);
  UpLookingCholesky<Complex> apart(s), in(s);
  ASSERT_TRUE(apart.factorize(upper, &shift));
  ASSERT_TRUE(in.factorize(written));
  EXPECT_LT((dense_factor(apart) - dense_factor(in)).norm(), 1e-14 * dense_factor(in).norm());
  const Eigen::VectorXd short_shift = Eigen::VectorXd::Zero(39);
  EXPECT_THROW(apart.factorize(upper, &short_shift), std::logic_error);
  // CHOLMOD's own factors take no shift apart.
  SparseCholesky<Complex> cholmod;
  cholmod.analyze_prepermuted(upper);
  EXPECT_FALSE(cholmod.takes_diagonal_shift());
  EXPECT_THROW(cholmod.factorize(upper, &shift), std::logic_error);
}

TEST(UpLookingCholesky, ReportsTheFirstNonPositivePivotAndRecovers) {
  Sparse<Complex> upper = grown_upper<Complex>(50, 50, 5);
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  UpLookingCholesky<Complex> f(s);
  const Sparse<Complex> good = upper;
  // Diagonal 31 far below what its column needs: the leading 31 x 31 block
  // is positive definite, the 32 x 32 one is not.
  upper.coeffRef(31, 31) = -1.0;
  EXPECT_FALSE(f.factorize(upper));
  EXPECT_EQ(f.minor(), 31);
  // Non-finite values fail too, without an exception.
  upper.coeffRef(31, 31) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(f.factorize(upper));
  // The workspace a failure left behind does not leak into the next factor.
  ASSERT_TRUE(f.factorize(good));
  const Eigen::MatrixXcd a = Eigen::MatrixXcd(good).selfadjointView<Eigen::Upper>();
  const Eigen::MatrixXcd expected = a.llt().matrixL();
  EXPECT_LT((dense_factor(f) - expected).norm(), 1e-13 * expected.norm());
}

TEST(UpLookingCholesky, RefusesAMatrixItWasNotLaidOutFor) {
  const Sparse<Complex> upper = grown_upper<Complex>(30, 30, 2);
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  UpLookingCholesky<Complex> f(s);
  try {
    f.factorize(grown_upper<Complex>(31, 31, 2));
    FAIL() << "a larger matrix was factored";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("30 x 30"), std::string::npos) << e.what();
  }
  // Its full (not upper) triangle: an entry below the diagonal.
  const Sparse<Complex> full = Eigen::MatrixXcd(Eigen::MatrixXcd(upper).selfadjointView<Eigen::Upper>()).sparseView();
  try {
    f.factorize(full);
    FAIL() << "a full matrix was factored";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("below the diagonal"), std::string::npos) << e.what();
  }
  CholeskySymbolic no_rows;
  no_rows.parent = s.parent;
  no_rows.column_counts = s.column_counts;
  EXPECT_THROW(UpLookingCholesky<Complex>{no_rows}, std::logic_error);
}

}  // namespace
}  // namespace cplslam

namespace cplslam {
namespace {

// Two dense-ish blocks of `block` rows joined by a separator of `top` rows
// that sees both: an elimination tree of two equal subtrees under a chain.
template <typename Scalar>
Sparse<Scalar> two_blocks_upper(int block, int top, unsigned seed) {
  const int n = 2 * block + top;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 99);
  Dense<Scalar> a = Dense<Scalar>::Zero(n, n);
  const auto entry = [&] {
    if constexpr (std::is_same_v<Scalar, double>) return u(rng);
    else return Scalar(u(rng), u(rng));
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) {
      const bool same_block = j < 2 * block && i / block == j / block;
      if ((same_block && pick(rng) < 15) || (j >= 2 * block && pick(rng) < 10)) a(i, j) = entry();
    }
  for (int i = 0; i < n; ++i) a(i, i) = 200.0;
  Sparse<Scalar> upper = Sparse<Scalar>(a.sparseView()).template triangularView<Eigen::Upper>();
  upper.makeCompressed();
  return upper;
}

// The two blocks with rows appended after the split (fewer than 1/16: the
// split is kept, and they are factored and substituted after it).
template <typename Scalar>
Sparse<Scalar> two_blocks_grown_upper(const Sparse<Scalar>& upper, int extra) {
  const Eigen::Index n = upper.rows();
  const Dense<Scalar> a = Dense<Scalar>(upper).template selfadjointView<Eigen::Upper>();
  Dense<Scalar> b = Dense<Scalar>::Zero(n + extra, n + extra);
  b.topLeftCorner(n, n) = a;
  for (Eigen::Index k = n; k < n + extra; ++k) {
    b(k, k) = 200.0;
    b(k - 100, k) = b(k, k - 100) = 0.5;
    b(k - 1, k) = b(k, k - 1) = 0.25;
  }
  Sparse<Scalar> out = Sparse<Scalar>(b.sparseView()).template triangularView<Eigen::Upper>();
  out.makeCompressed();
  return out;
}

// The factor's values and minor() with and without the second thread.
template <typename Scalar>
void expect_threads_agree(const Sparse<Scalar>& upper, const CholeskySymbolic& s, long expected_minor) {
  UpLookingCholesky<Scalar> one(s), two(s);
  set_second_thread(false);
  const bool one_ok = one.factorize(upper);
  set_second_thread(true);
  const bool two_ok = two.factorize(upper);
  EXPECT_EQ(one_ok, expected_minor == one.size());
  EXPECT_EQ(two_ok, one_ok);
  EXPECT_EQ(one.minor(), expected_minor);
  EXPECT_EQ(two.minor(), expected_minor);
  if (!one_ok) return;
  const long nnz = one.column_starts()[one.size()];
  EXPECT_EQ(std::memcmp(one.values(), two.values(), sizeof(Scalar) * static_cast<std::size_t>(nnz)), 0);
  EXPECT_EQ(std::memcmp(one.row_indices(), two.row_indices(), sizeof(long) * static_cast<std::size_t>(nnz)), 0);
}

template <typename Scalar>
void expect_split_factor_is_the_factor() {
  Sparse<Scalar> upper = two_blocks_upper<Scalar>(70, 8, 4);
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  ASSERT_NE(s.partition, nullptr) << s.flops << " flops";
  ASSERT_GT(s.partition->speedup(), 1.5);
  expect_threads_agree(upper, s, 148);
  // A failed pivot in either set, in the rest, and in both sets at once:
  // the first one in row order, as one thread meets it.
  const Sparse<Scalar> good = upper;
  const long in_set0 = s.partition->rows[0][30], in_set1 = s.partition->rows[1][40],
             in_rest = s.partition->rest[3];
  for (const std::vector<long>& failing : {std::vector<long>{in_set0}, std::vector<long>{in_set1},
                                           std::vector<long>{in_rest}, std::vector<long>{in_set0, in_set1}}) {
    upper = good;
    long first = 148;
    for (const long k : failing) {
      upper.coeffRef(k, k) = -1.0;
      first = std::min(first, k);
    }
    expect_threads_agree(upper, s, first);
  }
  expect_threads_agree(good, s, 148);  // after failures: the workspaces are clean
  // Rows appended since the split (fewer than 1/16) are factored after it.
  const Sparse<Scalar> grown = two_blocks_grown_upper(good, 4);
  extend_symbolic(grown, &s);
  ASSERT_EQ(s.partition->covered, 148);
  expect_threads_agree(grown, s, 152);
  UpLookingCholesky<Scalar> f(s);
  ASSERT_TRUE(f.factorize(grown));
  ASSERT_NE(s.solve_partition, nullptr);
  EXPECT_EQ(f.solve_split(), s.solve_partition.get());  // the solves' own split, not the factorization's
  const Dense<Scalar> a = Dense<Scalar>(grown).template selfadjointView<Eigen::Upper>();
  const Dense<Scalar> expected = a.llt().matrixL();
  EXPECT_LT((dense_factor(f) - expected).norm(), 1e-13 * expected.norm());
}

template <typename Scalar>
void expect_split_solves() {
  const Sparse<Scalar> upper = two_blocks_upper<Scalar>(70, 8, 6);
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  const Sparse<Scalar> grown = two_blocks_grown_upper(upper, 4);
  extend_symbolic(grown, &s);
  ASSERT_NE(s.partition, nullptr);
  ASSERT_EQ(s.partition->covered, 148);
  ASSERT_NE(s.solve_partition, nullptr);
  ASSERT_EQ(s.solve_partition->covered, 148);
  CholeskySymbolic unsplit = s;
  unsplit.partition.reset();
  unsplit.solve_partition.reset();
  SparseCholesky<Scalar> split_factor, whole_factor, reference;
  split_factor.analyze_prepermuted(grown, s);
  whole_factor.analyze_prepermuted(grown, unsplit);
  reference.analyze_prepermuted(grown);
  ASSERT_TRUE(split_factor.factorize(grown));
  ASSERT_TRUE(whole_factor.factorize(grown));
  ASSERT_TRUE(reference.factorize(grown));
  const auto same_bits = [](const auto& x, const auto& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(*x.data()) * x.size()) == 0;
  };
  for (const int k : {1, 2, 3}) {
    const Dense<Scalar> b = Dense<Scalar>::Random(grown.rows(), k);
    set_second_thread(true);
    const Dense<Scalar> x = split_factor.solve(b), lower = split_factor.solve_lower(b),
                        adjoint = split_factor.solve_lower_adjoint(b);
    EXPECT_LT((x - reference.solve(b)).norm(), 1e-12 * x.norm()) << k;
    EXPECT_LT((lower - reference.solve_lower(b)).norm(), 1e-12 * lower.norm()) << k;
    EXPECT_LT((adjoint - reference.solve_lower_adjoint(b)).norm(), 1e-12 * adjoint.norm()) << k;
    // The unsplit factor sums an outside row's terms in another order.
    EXPECT_LT((adjoint - whole_factor.solve_lower_adjoint(b)).norm(), 1e-12 * adjoint.norm()) << k;
    // One thread: the same numbers as two.
    set_second_thread(false);
    EXPECT_TRUE(same_bits(x, split_factor.solve(b))) << k;
    EXPECT_TRUE(same_bits(lower, split_factor.solve_lower(b))) << k;
    EXPECT_TRUE(same_bits(adjoint, split_factor.solve_lower_adjoint(b))) << k;
  }
  set_second_thread(true);
  const Eigen::MatrixXcd c = Eigen::MatrixXcd::Random(grown.rows(), 2);
  EXPECT_LT((split_factor.solve_complex(c) - reference.solve_complex(c)).norm(),
            1e-12 * reference.solve_complex(c).norm());
  // Solving twice gives the same (the spill arrays are left zero).
  const Dense<Scalar> b = Dense<Scalar>::Random(grown.rows(), 2);
  EXPECT_TRUE(same_bits(split_factor.solve(b), split_factor.solve(b)));
}

TEST(UpLookingCholesky, SplitSolvesAsCholmodDoesAndTheSameWithOneThreadOrTwo) {
  const bool was = second_thread_enabled();
  expect_split_solves<Complex>();
  expect_split_solves<double>();
  set_second_thread(was);
}

TEST(UpLookingCholesky, SplitOverTwoThreadsTheFactorAndMinorAreOneThreadsBitForBit) {
  const bool was = second_thread_enabled();
  expect_split_factor_is_the_factor<Complex>();
  expect_split_factor_is_the_factor<double>();
  set_second_thread(was);
}

}  // namespace
}  // namespace cplslam
