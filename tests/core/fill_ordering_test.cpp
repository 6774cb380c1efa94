// Elimination orders: AMD's on the node graph, orders given by the caller
// (the incremental solver's, new nodes last), and their rejection when they
// are not a permutation of the graph's nodes.
#include "fill_ordering.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "solve_pipeline.h"
#include "test_graphs.h"

namespace cplslam {
namespace {

bool is_permutation_of_iota(std::vector<long> v, std::size_t n) {
  if (v.size() != n) return false;
  std::sort(v.begin(), v.end());
  for (std::size_t i = 0; i < n; ++i)
    if (v[i] != static_cast<long>(i)) return false;
  return true;
}

TEST(FillOrdering, AmdNodeOrderListsEveryPoseAndLandmarkOnce) {
  const auto s = testing::square_loops(12, 2, 0.05, 0.02, true);
  const MeasurementGraph& g = s.graph;
  ASSERT_GT(g.num_landmarks(), 0u);
  const NodeOrder order = amd_node_order(g);
  ASSERT_EQ(order.size(), g.num_poses() + g.num_landmarks());
  std::vector<long> slots;
  for (const long node : order)
    slots.push_back(node >= 0 ? node : static_cast<long>(g.num_poses()) - 1 - node);
  EXPECT_TRUE(is_permutation_of_iota(slots, order.size()));
}

TEST(FillOrdering, NestedDissectionListsEveryNodeOnceAndDiffersFromAmdOnALargeGraph) {
  const auto s = testing::square_loops(40, 6, 0.05, 0.02, true);
  const ProblemMatrices p = build_problem_matrices(s.graph);
  const NodeOrder order = node_order(NodeOrdering::kNestedDissection, p);
  ASSERT_EQ(order.size(), p.node_order.size());
  std::vector<long> slots;
  for (const long node : order)
    slots.push_back(node >= 0 ? node : static_cast<long>(s.graph.num_poses()) - 1 - node);
  EXPECT_TRUE(is_permutation_of_iota(slots, order.size()));
  EXPECT_EQ(node_order(NodeOrdering::kAmd, p), amd_node_order(s.graph));
  EXPECT_NE(order, amd_node_order(s.graph));  // (below 200 nodes CHOLMOD's dissection is CAMD's order)
}

TEST(FillOrdering, OrderingsFromANodeOrderPermuteBothMatricesAndKeepEachPoseTogether) {
  const auto s = testing::square_loops(12, 2, 0.05, 0.02, true);
  const MeasurementGraph& g = s.graph;
  const std::size_t n = g.num_poses(), nl = g.num_landmarks(), nb = nl + n - 1;
  // Poses in reverse, then landmarks: any permutation is valid.
  NodeOrder order;
  for (std::size_t k = n; k-- > 0;) order.push_back(static_cast<long>(k));
  for (std::size_t l = 0; l < nl; ++l) order.push_back(landmark_node(l));
  const FillOrderings o = fill_orderings(g, order);
  EXPECT_TRUE(is_permutation_of_iota(o.beta, nb));
  EXPECT_TRUE(is_permutation_of_iota(o.augmented, nb + n));
  // Pose n-1 comes first: its translation, then its rotation.
  EXPECT_EQ(o.augmented[0], static_cast<long>(nl + n - 2));
  EXPECT_EQ(o.augmented[1], static_cast<long>(nb + n - 1));
  EXPECT_EQ(o.beta[0], static_cast<long>(nl + n - 2));
}

// The message of the std::invalid_argument fill_orderings throws ("" if none).
std::string rejection(const MeasurementGraph& g, const NodeOrder& order) {
  try {
    fill_orderings(g, order);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(FillOrdering, NodeOrderThatIsNotAPermutationIsRejectedWithTheReason) {
  const auto s = testing::square_loops(12, 1, 0.05, 0.02, true);
  const MeasurementGraph& g = s.graph;
  const NodeOrder order = amd_node_order(g);
  EXPECT_EQ(rejection(g, order), "");
  const std::string too_short = rejection(g, NodeOrder(order.begin(), order.end() - 1));
  EXPECT_NE(too_short.find("entries for"), std::string::npos) << too_short;
  NodeOrder duplicate = order;
  duplicate[1] = duplicate[0];
  const std::string repeated = rejection(g, duplicate);
  EXPECT_NE(repeated.find("not a permutation"), std::string::npos) << repeated;
  NodeOrder out_of_range = order;
  out_of_range[0] = static_cast<long>(g.num_poses());
  EXPECT_NE(rejection(g, out_of_range).find("not a permutation"), std::string::npos);
}

TEST(FillOrdering, SolveInAGivenOrderFindsTheSameCertifiedOptimum) {
  const auto s = testing::square_loops(15, 3, 0.05, 0.02, true);
  const MeasurementGraph& g = s.graph;
  const Solution amd = solve(g);
  ASSERT_TRUE(amd.certificate.certified);
  EXPECT_TRUE(amd.stats.reordered);
  // Natural order: landmarks first, then poses by index (more fill, same answer).
  NodeOrder natural;
  for (std::size_t l = 0; l < g.num_landmarks(); ++l) natural.push_back(landmark_node(l));
  for (std::size_t k = 0; k < g.num_poses(); ++k) natural.push_back(static_cast<long>(k));
  SolveHints hints;
  hints.node_order = &natural;
  SolveInternals internals;
  const Solution given = solve_from(g, SolverOptions{}, hints, &internals);
  EXPECT_TRUE(given.certificate.certified);
  EXPECT_FALSE(given.stats.reordered);
  ASSERT_NE(internals.problem, nullptr);
  EXPECT_EQ(internals.problem->node_order, natural);
  EXPECT_NEAR(given.certificate.objective, amd.certificate.objective, 1e-9 * amd.certificate.objective);
}

TEST(FillOrdering, AGivenOrderWhoseFactorNeedsTooManyFlopsGivesWayToAmds) {
  // SolveHints::max_extended_flops_per_entry, both when the solve assembles
  // the matrices in the given order and when it is handed them up to date.
  const auto s = testing::square_loops(15, 3, 0.05, 0.02, true);
  const MeasurementGraph& g = s.graph;
  NodeOrder natural;
  for (std::size_t l = 0; l < g.num_landmarks(); ++l) natural.push_back(landmark_node(l));
  for (std::size_t k = 0; k < g.num_poses(); ++k) natural.push_back(static_cast<long>(k));
  const auto in_natural = std::make_shared<const ProblemMatrices>(build_problem_matrices(g, &natural));
  const ProblemMatrices amd = build_problem_matrices(g);
  const double entries = static_cast<double>(GraphPrefix::of(g).entries());
  const double natural_per_entry = in_natural->augmented_symbolic.flops / entries;
  ASSERT_GT(in_natural->augmented_symbolic.flops, amd.augmented_symbolic.flops);
  for (const bool handed : {false, true}) {
    SCOPED_TRACE(handed ? "handed the matrices" : "assembles them");
    for (const double limit : {1.001 * natural_per_entry, 0.999 * natural_per_entry}) {
      SCOPED_TRACE(limit);
      SolveHints hints;
      hints.node_order = &natural;
      hints.max_extended_flops_per_entry = limit;
      if (handed) hints.problem = in_natural;
      SolveInternals internals;
      const Solution sol = solve_from(g, SolverOptions{}, hints, &internals);
      const bool over = limit < natural_per_entry;
      EXPECT_EQ(sol.stats.reordered, over);
      EXPECT_EQ(internals.problem->node_order, over ? amd.node_order : natural);
      EXPECT_TRUE(sol.certificate.certified);
    }
  }
}

}  // namespace
}  // namespace cplslam
