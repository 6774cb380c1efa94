// check_relaxation_exactness: a certified graph is exact with a rank-one
// optimum; the prefixes of M3500c in small that the batch solver cannot
// certify are shown not exact, numerically (a unique optimum of (SDP) of rank two or
// more, Lemma 2); the eigenpairs behind it are the dense ones, and large
// graphs are checked too.
#include "cplslam/relaxation_exactness.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "augmented_system.h"
#include "certificate.h"
#include "data_matrix.h"
#include "oblique_manifold.h"
#include "solve_pipeline.h"
#include "test_graphs.h"

namespace cplslam {
namespace {

TEST(RelaxationExactness, ACertifiedGraphIsExactWithARankOneOptimum) {
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  const ExactnessReport r = check_relaxation_exactness(s.graph);
  ASSERT_TRUE(r.solution.certificate.certified);
  EXPECT_EQ(r.verdict, Exactness::kExact);
  EXPECT_EQ(r.reason.rfind("certified: ", 0), 0u) << r.reason;
  EXPECT_EQ(r.null_dimension, 1);
  EXPECT_EQ(r.optimum_rank, 1);
  ASSERT_EQ(r.optimum_eigenvalues.size(), 1u);
  EXPECT_NEAR(r.optimum_eigenvalues[0], static_cast<double>(s.graph.num_poses()), 1e-6);  // tr W = n
  EXPECT_GT(r.null_gap, 100);
  EXPECT_LT(r.distance_to_optimum, 1e-3);
}

TEST(RelaxationExactness, ATreeIsExactWithARankOneOptimumToo) {
  // F ~ 1e-28: tr(Lambda) is round-off (here negative), so S's eigenvalues
  // are in units of eta; they were divided by that round-off (null(S) came
  // out empty, the eigenvalues -1e15 and inf).
  const auto s = testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  for (const std::size_t n : {2, 5}) {
    SCOPED_TRACE(std::to_string(n) + " poses");
    const ExactnessReport r = check_relaxation_exactness(first_poses(s.graph, n));
    ASSERT_TRUE(r.solution.certificate.certified);
    EXPECT_EQ(r.verdict, Exactness::kExact);
    EXPECT_EQ(r.null_dimension, 1);
    EXPECT_EQ(r.optimum_rank, 1);
    ASSERT_EQ(r.s_eigenvalues.size(), n);
    EXPECT_LE(std::abs(r.s_eigenvalues[0]), 100);  // eta's
    EXPECT_GT(r.s_eigenvalues[1], 1e6);
    EXPECT_GT(r.null_gap, 100);
  }
}

TEST(RelaxationExactness, ACertifiedGraphWhoseOptimumHasRankTwoSaysSo) {
  // As M3500c's first 1912 poses: rounding lands within the certified gap of
  // the bound, yet the SDP's optimum is unique and of rank two (W's
  // eigenvalues ~22 and ~0.025 here).
  const auto s = testing::square_loops(12, 4, 0.3, 0.8, false, 37);
  const ExactnessReport r = check_relaxation_exactness(first_poses(s.graph, 22));
  ASSERT_TRUE(r.solution.certificate.certified);
  EXPECT_EQ(r.verdict, Exactness::kExact);
  EXPECT_EQ(r.null_dimension, 2);
  EXPECT_EQ(r.optimum_rank, 2);
  ASSERT_EQ(r.optimum_eigenvalues.size(), 2u);
  EXPECT_GT(r.optimum_eigenvalues[1], 1e-3);
  EXPECT_NE(r.reason.find("; the optimum of (SDP) has rank 2, so exact only to within that gap"), std::string::npos)
      << r.reason;
}

TEST(RelaxationExactness, ANearlyNoiselessGraphIsExactToo) {
  // F is tiny next to the weights (1e6): S's eigenvectors are accurate only
  // to the round-off of S v, and must still be found.
  const auto s = testing::square_loops(100, 5, 1e-3, 5e-4, true);
  const ExactnessReport r = check_relaxation_exactness(s.graph);
  ASSERT_TRUE(r.solution.certificate.certified);
  EXPECT_EQ(r.verdict, Exactness::kExact);
  EXPECT_EQ(r.null_dimension, 1) << r.reason;
  EXPECT_EQ(r.optimum_rank, 1);
}

TEST(RelaxationExactness, AGraphFarMorePreciseThanItsWeightsSayIsExactButTooCloseToRoundOffToCertify) {
  // Noise 1e-5 under information 100: F ~ 1e-6, while eta cannot go below
  // 1e-15 of the heaviest weight, and n eta alone is over the gap allowed.
  const auto s = testing::square_loops(100, 5, 1e-5, 5e-6, false);
  const ExactnessReport r = check_relaxation_exactness(s.graph);
  const Certificate& c = r.solution.certificate;
  ASSERT_FALSE(c.certified);
  EXPECT_GT(static_cast<double>(s.graph.num_poses()) * c.eta, 1e-5 * c.objective);
  EXPECT_EQ(r.verdict, Exactness::kExact) << r.reason;
  EXPECT_EQ(r.optimum_rank, 1);
  EXPECT_NE(r.reason.find("eta is at its floor"), std::string::npos) << r.reason;
}

TEST(RelaxationExactness, UncertifiedPrefixesOfANoisyStreamAreShownNotExact) {
  // LeavesUncertifiedOnlyGraphsTheBatchSolverCannotCertifyEither's stream.
  const auto s = testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  int not_exact = 0, exact = 0;
  for (std::size_t n = 13; n <= s.graph.num_poses(); ++n) {
    SCOPED_TRACE(std::to_string(n) + " poses");
    const ExactnessReport r = check_relaxation_exactness(first_poses(s.graph, n));
    ASSERT_NE(r.verdict, Exactness::kUndecided) << r.reason;
    EXPECT_EQ(r.verdict == Exactness::kExact, r.solution.certificate.certified) << r.reason;
    if (r.verdict == Exactness::kNotExact) {
      ++not_exact;
      // The evidence behind the verdict: S >= 0 with a separated null space
      // of two or more dimensions, W determined, and of rank two or more.
      EXPECT_GE(r.s_eigenvalues.front(), -1e-6);
      EXPECT_GE(r.null_dimension, 2);
      EXPECT_GT(r.null_gap, 100);
      EXPECT_GT(r.uniqueness_conditioning, 1e-6);
      EXPECT_GE(r.optimum_rank, 2);
      ASSERT_GE(r.optimum_eigenvalues.size(), 2u);
      EXPECT_GT(r.optimum_eigenvalues[1], 1e-6 * static_cast<double>(n));
      EXPECT_GT(r.y_singular_values.at(1), 1e-3 * r.y_singular_values.at(0));  // Y itself is of rank two
      EXPECT_LT(r.distance_to_optimum, 1e-2);
      EXPECT_EQ(r.reason.rfind("the optimum of (SDP) is unique and has rank ", 0), 0u) << r.reason;
      EXPECT_GT(r.solution.certificate.relative_gap, 1e-5);
    } else {
      ++exact;
    }
  }
  EXPECT_GT(not_exact, 0);  // not vacuous: the stream goes into such prefixes and back
  EXPECT_GT(exact, 0);
}

// The whole noisy stream (48 poses, so that 16 vectors do not span C^n),
// solved in batch: S at its Y, dense, and through the certificate's
// factorization. Its optimum has rank two: null(S) is two-dimensional.
class SmallestEigenpairsOfS : public ::testing::Test {
 protected:
  static SolveInternals solved(const MeasurementGraph& g) {
    SolveInternals internals;
    solve_from(g, SolverOptions{}, SolveHints{}, &internals);
    return internals;
  }
  static Eigen::MatrixXcd dense_s(const DataMatrix& m, const Eigen::VectorXd& lambda) {
    Eigen::MatrixXcd s = m.dense();
    s.diagonal() -= lambda.cast<std::complex<double>>();
    return s;
  }
  // Each of the 8 smallest eigenvalues `values` is the dense one.
  void expect_dense_values(const Eigen::VectorXd& values) const {
    ASSERT_EQ(values.size(), 8);
    for (int j = 0; j < 8; ++j)
      EXPECT_NEAR(values(j), dense.eigenvalues()(j), 1e-3 * std::max(std::abs(dense.eigenvalues()(j)), eta)) << j;
  }

  const MeasurementGraph g = testing::square_loops(12, 4, 0.3, 0.6, false, 6).graph;
  const Eigen::Index n = static_cast<Eigen::Index>(g.num_poses());
  const SolveInternals internals = solved(g);
  const ProblemMatrices& problem = *internals.problem;
  const DataMatrix m{problem};
  const Eigen::VectorXd lambda = oblique::multipliers(internals.y, m.apply(internals.y));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> dense{dense_s(m, lambda)};
  AugmentedSystem system{problem};
  CertificateChecker checker{problem, system};
  const double eta = 1e-6 * lambda.sum() / static_cast<double>(n);
};

TEST_F(SmallestEigenpairsOfS, AreTheDenseOnesAlsoForATwoDimensionalNullSpace) {
  // Both dimensions of null(S) must be found.
  ASSERT_GT(n, 32);
  ASSERT_TRUE(checker.is_positive_definite(lambda, eta));
  const SmallestEigenpairs sparse = checker.smallest_eigenpairs(m, lambda, eta, 8);
  ASSERT_TRUE(sparse.converged);
  expect_dense_values(sparse.values);
  for (int j = 0; j < 8; ++j) EXPECT_LE(sparse.residuals(j), 1e-3 * std::max(std::abs(sparse.values(j)), eta));
  EXPECT_LT(dense.eigenvalues()(1), 100 * eta);  // the null space, two-dimensional ...
  EXPECT_GT(dense.eigenvalues()(2), 1e4 * eta);
  const Eigen::MatrixXcd u_sparse = sparse.vectors().leftCols(2), u_dense = dense.eigenvectors().leftCols(2);
  // ... is the same subspace: equal projectors.
  EXPECT_LT((u_sparse * u_sparse.adjoint() - u_dense * u_dense.adjoint()).norm(), 1e-6);
  EXPECT_GT(sparse.iterations, 1);
  EXPECT_NEAR((sparse.vectors().adjoint() * sparse.vectors() - Eigen::MatrixXcd::Identity(8, 8)).norm(), 0, 1e-12);
}

TEST_F(SmallestEigenpairsOfS, FromAStartAreTheDenseOnesEvenWhereTheStartLacksThem) {
  // Started from S's eigenvectors 8-15, orthogonal to the 8 wanted (exact
  // eigenpairs, which pass the residual test), it still finds the smallest
  // eight; started near them (as from a previous check's, on a graph that
  // grew), in fewer iterations than from random vectors.
  // (From eigenvectors 8-23 in all 16 columns, no random ones, it finds them
  // too, here and on graphs of 300 and 400 poses, in 3-4x the iterations:
  // the first solve lifts round-off along null(S) by ~1/eta, and the set of
  // wanted Ritz pairs changes until all converge. The random columns are a
  // margin beyond that, which this test does not isolate.)
  ASSERT_TRUE(checker.is_positive_definite(lambda, eta));
  const SmallestEigenpairs cold = checker.smallest_eigenpairs(m, lambda, eta, 8);
  ASSERT_TRUE(cold.converged);

  const Eigen::MatrixXcd wrong = dense.eigenvectors().middleCols(8, 8);
  const SmallestEigenpairs from_wrong = checker.smallest_eigenpairs(m, lambda, eta, 8, {}, &wrong);
  ASSERT_TRUE(from_wrong.converged);
  expect_dense_values(from_wrong.values);

  const Eigen::MatrixXcd near = dense.eigenvectors().leftCols(8) + 1e-3 * Eigen::MatrixXcd::Random(n, 8);
  const SmallestEigenpairs from_near = checker.smallest_eigenpairs(m, lambda, eta, 8, {}, &near);
  ASSERT_TRUE(from_near.converged);
  expect_dense_values(from_near.values);
  EXPECT_GE(from_near.iterations, 2);  // at least two from a start
  EXPECT_LT(from_near.iterations, cold.iterations);
  ASSERT_EQ(from_near.basis.cols(), 16);  // the next start: all its Ritz vectors
}

TEST(RelaxationExactness, AGraphOfManyPosesIsCheckedToo) {
  // Past the 4000 poses that the dense version refused: five laps of 1000.
  const auto s = testing::square_loops(1000, 5, 0.02, 0.01, false);
  ASSERT_GT(s.graph.num_poses(), 4000u);
  const ExactnessReport r = check_relaxation_exactness(s.graph);
  EXPECT_EQ(r.verdict, Exactness::kExact) << r.reason;
  EXPECT_EQ(r.null_dimension, 1);
  EXPECT_EQ(r.optimum_rank, 1);
  EXPECT_STREQ(to_string(Exactness::kNotExact), "not exact");
}

}  // namespace
}  // namespace cplslam
