// SparseCholesky's prepermuted path: permute_symmetric() gives the upper triangle of
// P A P^T (Hermitian entries conjugated across the diagonal), and a factor of
// it solves A's systems once the right-hand side is permuted the same way.
#include "sparse_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>
#include <random>
#include <vector>

namespace cplslam {
namespace {

using Complex = std::complex<double>;
using ComplexSparse = Eigen::SparseMatrix<Complex, Eigen::ColMajor, SuiteSparse_long>;

// A random sparse Hermitian positive definite matrix (diagonally dominant).
Eigen::MatrixXcd random_hermitian(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXcd a = Eigen::MatrixXcd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) {
      if ((i * 7 + j * 3) % 4 != 0) continue;  // sparse pattern
      a(i, j) = Complex(u(rng), u(rng));
      a(j, i) = std::conj(a(i, j));
    }
  }
  for (int i = 0; i < n; ++i) a(i, i) = a.row(i).cwiseAbs().sum() + 1.0;
  return a;
}

// The upper triangle of P A P^T, row k of it being row perm[k] of A.
ComplexSparse permuted_upper(const ComplexSparse& lower, const std::vector<SuiteSparse_long>& perm) {
  ComplexSparse out;
  permute_symmetric(lower, inverse_permutation(perm), lower.cols(), &out);
  return out;
}

ComplexSparse lower_of(const Eigen::MatrixXcd& a) {
  ComplexSparse s = a.sparseView();
  ComplexSparse lower = s.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  return lower;
}

TEST(SparseCholesky, PermutedUpperIsTheUpperTriangleOfPAPt) {
  std::mt19937 rng(3);
  const int n = 17;
  const Eigen::MatrixXcd a = random_hermitian(n, rng);
  std::vector<SuiteSparse_long> perm(n);
  for (int k = 0; k < n; ++k) perm[k] = (k * 5 + 3) % n;  // 5 is prime to 17: a permutation
  const std::vector<SuiteSparse_long> pinv = inverse_permutation(perm);
  for (int k = 0; k < n; ++k) EXPECT_EQ(pinv[perm[k]], k);

  const ComplexSparse up = permuted_upper(lower_of(a), perm);
  Eigen::MatrixXcd expected(n, n);  // (P A P^T)(k, l) = A(perm k, perm l)
  for (int k = 0; k < n; ++k)
    for (int l = 0; l < n; ++l) expected(k, l) = a(perm[k], perm[l]);
  const Eigen::MatrixXcd got = Eigen::MatrixXcd(up);
  EXPECT_LT((got - Eigen::MatrixXcd(expected.triangularView<Eigen::Upper>())).norm(), 1e-14);
  // Sorted rows within each column, nothing below the diagonal.
  for (SuiteSparse_long c = 0; c < n; ++c)
    for (SuiteSparse_long p = up.outerIndexPtr()[c]; p < up.outerIndexPtr()[c + 1]; ++p) {
      EXPECT_LE(up.innerIndexPtr()[p], c);
      if (p > up.outerIndexPtr()[c]) {
        EXPECT_LT(up.innerIndexPtr()[p - 1], up.innerIndexPtr()[p]);
      }
    }
}

TEST(SparseCholesky, PrepermutedFactorSolvesAndDetectsIndefinite) {
  std::mt19937 rng(5);
  const int n = 23;
  Eigen::MatrixXcd a = random_hermitian(n, rng);
  std::vector<SuiteSparse_long> perm(n);
  for (int k = 0; k < n; ++k) perm[k] = n - 1 - k;
  ComplexSparse up = permuted_upper(lower_of(a), perm);
  SparseCholesky<Complex> chol;
  chol.analyze_prepermuted(up);
  ASSERT_TRUE(chol.factorize(up));
  Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(n, 2);
  Eigen::MatrixXcd pb(n, 2);
  for (int k = 0; k < n; ++k) pb.row(k) = b.row(perm[k]);
  const Eigen::MatrixXcd px = chol.solve(pb);
  Eigen::MatrixXcd x(n, 2);
  for (int k = 0; k < n; ++k) x.row(perm[k]) = px.row(k);
  EXPECT_LT((a * x - b).norm(), 1e-12 * b.norm());

  // Same pattern, a diagonal pushed negative: not positive definite.
  a(4, 4) = -50;
  up = permuted_upper(lower_of(a), perm);
  EXPECT_FALSE(chol.factorize(up));
  // A new pattern needs a new analysis: a clear error, not a wrong factor.
  const Eigen::MatrixXcd bigger = random_hermitian(n + 1, rng);
  std::vector<SuiteSparse_long> id(n + 1);
  for (int k = 0; k <= n; ++k) id[k] = k;
  EXPECT_THROW(chol.factorize(permuted_upper(lower_of(bigger), id)), std::logic_error);
}

TEST(SparseCholesky, RowByRowHalvesOfTheSolveMatchCholmods) {
  // solve_lower_rows / solve_lower_adjoint_rows on k right-hand sides stored
  // row by row give what CHOLMOD's solves give column by column, also where
  // a right-hand side is zero on many rows (the forward pass skips columns).
  std::mt19937 rng(7);
  const int n = 19;
  const Eigen::MatrixXcd a = random_hermitian(n, rng);
  std::vector<SuiteSparse_long> id(n);
  for (int k = 0; k < n; ++k) id[k] = k;
  const ComplexSparse up = permuted_upper(lower_of(a), id);
  SparseCholesky<Complex> chol;
  chol.analyze_prepermuted(up);
  ASSERT_TRUE(chol.factorize(up));
  ASSERT_TRUE(chol.is_simplicial());
  for (const int k : {1, 2, 3}) {
    Eigen::MatrixXcd b = Eigen::MatrixXcd::Random(n, k);
    for (int r = 0; r < n; r += 3) b.row(r).setZero();
    std::vector<Complex> rows(static_cast<std::size_t>(n * k));
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < k; ++c) rows[static_cast<std::size_t>(r * k + c)] = b(r, c);
    chol.solve_lower_rows(rows.data(), k);
    const Eigen::MatrixXcd lower = chol.solve_lower(b);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < k; ++c) EXPECT_LT(std::abs(rows[static_cast<std::size_t>(r * k + c)] - lower(r, c)), 1e-12) << k;
    chol.solve_lower_adjoint_rows(rows.data(), k);
    const Eigen::MatrixXcd x = chol.solve(b);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < k; ++c) EXPECT_LT(std::abs(rows[static_cast<std::size_t>(r * k + c)] - x(r, c)), 1e-12) << k;
  }
  SparseCholesky<Complex> unfactored;
  std::vector<Complex> one(1);
  EXPECT_THROW(unfactored.solve_lower_rows(one.data(), 1), std::logic_error);
}

}  // namespace
}  // namespace cplslam
