// check_relaxation_exactness: a certified graph is exact with a rank-one
// optimum; the prefixes of M3500c in small that the batch solver cannot
// certify are shown not exact, numerically (a unique optimum of (SDP) of rank two or
// more, Lemma 2); graphs too large for the dense check are refused by name.
#include "cplslam/relaxation_exactness.h"

#include <gtest/gtest.h>

#include <string>

#include "cplslam/errors.h"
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

TEST(RelaxationExactness, AGraphTooLargeForTheDenseCheckIsRefusedByName) {
  MeasurementGraph chain;
  for (PoseId k = 0; k < static_cast<PoseId>(kMaxExactnessPoses); ++k)
    chain.add_pose_measurement({k, k + 1, 1.0, 0.0, 0.0, 100.0, 100.0});
  try {
    check_relaxation_exactness(chain);
    FAIL() << "a graph of " << chain.num_poses() << " poses was checked";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "check_relaxation_exactness: 4001 poses; the dense check takes at most 4000");
  }
  EXPECT_STREQ(to_string(Exactness::kNotExact), "not exact");
}

}  // namespace
}  // namespace cplslam
