// BackgroundReordering: the job on another thread gives what it gives on the
// calling thread, one job at a time, and a result is taken once.
#include "background_reordering.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "test_graphs.h"

namespace cplslam {
namespace {

TEST(BackgroundReordering, TheThreadsResultIsTheJobOnTheCallingThread) {
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  // Kept matrices in an order that is not AMD's: every node in reverse.
  NodeOrder reversed;
  for (std::size_t k = s.graph.num_poses(); k-- > 0;) reversed.push_back(static_cast<long>(k));
  for (std::size_t l = s.graph.num_landmarks(); l-- > 0;) reversed.push_back(landmark_node(l));
  auto snapshot = std::make_shared<const ProblemMatrices>(build_problem_matrices(s.graph, &reversed));
  const BackgroundReordering::Result here = BackgroundReordering::reorder(*snapshot);
  EXPECT_EQ(here.problem->node_order, amd_node_order(s.graph));
  EXPECT_GE(here.seconds, 0);

  BackgroundReordering job;
  EXPECT_FALSE(job.running());
  EXPECT_FALSE(job.take(false).has_value());  // none started
  job.start(snapshot);
  EXPECT_TRUE(job.running());
  EXPECT_THROW(job.start(snapshot), std::logic_error);  // one at a time
  const std::optional<BackgroundReordering::Result> there = job.take(true);
  ASSERT_TRUE(there.has_value());
  EXPECT_FALSE(job.running());
  EXPECT_FALSE(job.take(true).has_value());  // taken once
  EXPECT_EQ(there->problem->node_order, here.problem->node_order);
  EXPECT_EQ(there->problem->augmented_pinv, here.problem->augmented_pinv);
  EXPECT_EQ(there->problem->augmented_symbolic.column_counts, here.problem->augmented_symbolic.column_counts);
  EXPECT_EQ(there->problem->augmented_upper.nonZeros(), here.problem->augmented_upper.nonZeros());
  EXPECT_EQ(snapshot->node_order, reversed);  // the snapshot is left as it was
}

TEST(BackgroundReordering, NeedsMatricesToStart) {
  BackgroundReordering job;
  EXPECT_THROW(job.start(nullptr), std::logic_error);
  EXPECT_FALSE(job.running());
}

}  // namespace
}  // namespace cplslam
