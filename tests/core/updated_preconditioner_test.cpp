// UpdatedPreconditioner applies exactly what a factorization of the grown
// augmented matrix would (same leading shift), from the factorization of a
// prefix of the graph: new poses, new landmarks, loop closures to old poses,
// and a measurement between two old poses.
#include "updated_preconditioner.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <memory>

#include "test_graphs.h"

namespace cplslam {
namespace {

// The first `steps` poses of g in online order (each step: the pose
// measurements whose newest pose it is, then its landmark sightings), so that
// a shorter prefix has the same compact indices and measurement order.
MeasurementGraph online_prefix(const MeasurementGraph& g, std::size_t steps) {
  MeasurementGraph out;
  for (std::size_t k = 0; k < steps; ++k) {
    for (const auto& m : g.pose_measurements())
      if (std::max(*g.pose_index(m.from), *g.pose_index(m.to)) == k) out.add_pose_measurement(m);
    for (const auto& m : g.landmark_measurements())
      if (*g.pose_index(m.pose) == k) out.add_landmark_measurement(m);
  }
  return out;
}

struct Base {
  ProblemMatrices problem;
  std::shared_ptr<AugmentedSystem> system;
  CertifiedFactor factor;
  Eigen::VectorXd shift;
};

// K0 of `prefix` factored with a positive rotation shift (so definite).
Base factor_prefix(const MeasurementGraph& prefix) {
  Base b;
  b.shift = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(prefix.num_poses()), 0.3);
  b.problem = build_problem_matrices(prefix);
  b.system = std::make_shared<AugmentedSystem>(b.problem);
  EXPECT_TRUE(b.system->factorize(b.shift, &b));
  b.factor = CertifiedFactor{GraphPrefix::of(prefix), b.shift, b.system};
  return b;
}

void expect_matches_factorization(const MeasurementGraph& grown, const Base& base) {
  const ProblemMatrices problem = build_problem_matrices(grown);
  const double delta = preconditioner_regularization(problem);
  UpdateLimits unlimited;
  unlimited.max_residuals = 1000;
  unlimited.max_new_variables = 1000;
  unlimited.max_residual_nonzeros_per_flop = 1e9;
  const auto updated = UpdatedPreconditioner::create(base.factor, grown, delta, unlimited);
  ASSERT_NE(updated, nullptr);
  AugmentedSystem system(problem);
  AugmentedPreconditioner direct(problem, system, &base.shift);
  const Eigen::MatrixXcd g = Eigen::MatrixXcd::Random(static_cast<Eigen::Index>(grown.num_poses()), 2);
  const Eigen::MatrixXcd expected = direct.apply(g);
  EXPECT_LT((updated->apply(g) - expected).norm(), 1e-8 * expected.norm());
}

TEST(UpdatedPreconditioner, NewPosesLandmarksAndLoopClosuresGiveTheGrownFactorization) {
  const auto s = testing::square_loops(10, 3, 0.05, 0.02, true);
  const MeasurementGraph prefix = online_prefix(s.graph, 4);  // 4 of the 5 landmarks
  const MeasurementGraph grown = online_prefix(s.graph, 17);  // the second lap closes on the first
  ASSERT_GT(grown.num_landmarks(), prefix.num_landmarks());
  expect_matches_factorization(grown, factor_prefix(prefix));
}

TEST(UpdatedPreconditioner, NothingNewIsTheBaseFactorization) {
  const auto s = testing::square_loops(10, 2, 0.05, 0.02, true);
  const MeasurementGraph prefix = online_prefix(s.graph, 12);
  expect_matches_factorization(prefix, factor_prefix(prefix));
}

TEST(UpdatedPreconditioner, MeasurementBetweenOldPosesOnly) {
  const auto s = testing::square_loops(10, 2, 0.05, 0.02, false);
  const MeasurementGraph prefix = online_prefix(s.graph, 15);
  MeasurementGraph grown = prefix;
  PoseMeasurement closure = prefix.pose_measurements().front();
  closure.from = prefix.pose_ids()[2];
  closure.to = prefix.pose_ids()[12];
  grown.add_pose_measurement(closure);
  expect_matches_factorization(grown, factor_prefix(prefix));
}

TEST(UpdatedPreconditioner, DeclinesUpdatesBeyondItsLimitsAndGraphsItWasNotBuiltFrom) {
  const auto s = testing::square_loops(10, 3, 0.05, 0.02, true);
  const MeasurementGraph prefix = online_prefix(s.graph, 14);
  const MeasurementGraph grown = online_prefix(s.graph, 30);
  const Base base = factor_prefix(prefix);
  UpdateLimits few;
  few.max_residuals = 2;
  few.max_residual_nonzeros_per_flop = 1e9;
  EXPECT_EQ(UpdatedPreconditioner::create(base.factor, grown, 1e-9, few), nullptr);
  // A graph shorter than the base is not grown from it.
  EXPECT_EQ(UpdatedPreconditioner::create(base.factor, online_prefix(s.graph, 5), 1e-9), nullptr);
}

}  // namespace
}  // namespace cplslam
