// Random sparse positive definite test matrices, given by their upper
// triangle as the pre-permuted factorizations take them.
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <complex>
#include <random>
#include <type_traits>

namespace cplslam::testing {

// The upper triangle of a random sparse symmetric / Hermitian positive
// definite matrix of size n (n <= 100) whose leading n0 x n0 block is that of
// the same seed's smaller one (a matrix that grew by trailing rows and
// columns, as the incremental solver's do).
template <typename Scalar = std::complex<double>>
Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long> grown_upper(int n0, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 99);
  using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Dense a = Dense::Zero(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) {
      // Columns of the leading block draw as the smaller matrix did.
      if (pick(rng) >= (j < n0 ? 12 : 6)) continue;
      const double re = u(rng), im = u(rng);
      if constexpr (std::is_same_v<Scalar, double>) {
        a(i, j) = re;
        (void)im;
      } else {
        a(i, j) = Scalar(re, im);
      }
      a(j, i) = Eigen::numext::conj(a(i, j));
    }
  for (int i = 0; i < n; ++i) a(i, i) = 200.0;  // > any row's other entries for n <= 100
  const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long> full = a.sparseView();
  Eigen::SparseMatrix<Scalar, Eigen::ColMajor, long> upper = full.template triangularView<Eigen::Upper>();
  upper.makeCompressed();
  return upper;
}

}  // namespace cplslam::testing
