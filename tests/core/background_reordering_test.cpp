// BackgroundReordering: the job on another thread gives what it gives on the
// calling thread, one job at a time, and a result is taken once; a job
// abandoned by its owner's destruction stops and frees what it holds.
#include "background_reordering.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "test_graphs.h"

namespace cplslam {
namespace {

// Kept matrices of a small graph with landmarks in an order that is not
// AMD's: every node in reverse (*order).
std::shared_ptr<const ProblemMatrices> reversed_snapshot(NodeOrder* order) {
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  for (std::size_t k = s.graph.num_poses(); k-- > 0;) order->push_back(static_cast<long>(k));
  for (std::size_t l = s.graph.num_landmarks(); l-- > 0;) order->push_back(landmark_node(l));
  return std::make_shared<const ProblemMatrices>(build_problem_matrices(s.graph, order));
}

TEST(BackgroundReordering, TheThreadsResultIsTheJobOnTheCallingThread) {
  NodeOrder reversed;
  const auto snapshot = reversed_snapshot(&reversed);
  const BackgroundReordering::Result here = BackgroundReordering::reorder(snapshot);
  EXPECT_EQ(here.problem->node_order, amd_node_order(*snapshot));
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

TEST(StepwiseReordering, StepByStepIsTheWholeJob) {
  NodeOrder reversed;
  const auto snapshot = reversed_snapshot(&reversed);
  StepwiseReordering steps(snapshot);
  EXPECT_THROW(steps.take(), std::logic_error);  // not done
  int n = 0;
  for (; !steps.done(); ++n) steps.step();
  EXPECT_EQ(n, 4);
  EXPECT_THROW(steps.step(), std::logic_error);
  const ReorderingResult r = steps.take();
  EXPECT_THROW(steps.take(), std::logic_error);  // once
  const ProblemMatrices whole = reordered_problem_matrices(*snapshot, amd_node_order(*snapshot));
  EXPECT_EQ(r.problem->node_order, whole.node_order);
  EXPECT_EQ(r.problem->augmented_symbolic.column_counts, whole.augmented_symbolic.column_counts);
  EXPECT_EQ(r.problem->augmented_symbolic.row_columns, whole.augmented_symbolic.row_columns);
  EXPECT_EQ(r.problem->lambda_symbolic.row_offsets, whole.lambda_symbolic.row_offsets);
  EXPECT_GE(r.seconds, 0);
  EXPECT_THROW(StepwiseReordering{nullptr}, std::logic_error);

  // The analyses in pieces of a few entries of L: more steps, the same result.
  StepwiseReordering pieces(snapshot, 16);
  int m = 0;
  for (; !pieces.done(); ++m) pieces.step();
  EXPECT_GT(m, 6);
  const ReorderingResult p = pieces.take();
  EXPECT_EQ(p.problem->node_order, whole.node_order);
  EXPECT_EQ(p.problem->augmented_symbolic.row_columns, whole.augmented_symbolic.row_columns);
  EXPECT_EQ(p.problem->augmented_symbolic.row_offsets, whole.augmented_symbolic.row_offsets);
  EXPECT_EQ(p.problem->augmented_symbolic.parent, whole.augmented_symbolic.parent);
  EXPECT_EQ(p.problem->lambda_symbolic.row_columns, whole.lambda_symbolic.row_columns);
  EXPECT_EQ(p.problem->lambda_symbolic.column_counts, whole.lambda_symbolic.column_counts);
  EXPECT_EQ(p.problem->augmented_symbolic.flops, whole.augmented_symbolic.flops);
}

TEST(BackgroundReordering, NestedDissectionIsTheSameJobInItsOwnOrder) {
  const auto s = testing::square_loops(40, 6, 0.05, 0.02, true);
  const auto snapshot = std::make_shared<const ProblemMatrices>(build_problem_matrices(s.graph));
  BackgroundReordering job;
  job.start(snapshot, NodeOrdering::kNestedDissection);
  const std::optional<BackgroundReordering::Result> r = job.take(true);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->method, NodeOrdering::kNestedDissection);
  const NodeOrder order = node_order(NodeOrdering::kNestedDissection, *snapshot);
  EXPECT_EQ(r->problem->node_order, order);
  EXPECT_EQ(r->problem->augmented_symbolic.flops,
            reordered_problem_matrices(*snapshot, order).augmented_symbolic.flops);
  EXPECT_EQ(BackgroundReordering::reorder(snapshot).method, NodeOrdering::kAmd);
}

TEST(BackgroundReordering, ReplacesTheCurrentOrderIfOfANewerGraphOrOfTheSameWithFewerFlops) {
  // Each method's order of the same snapshot: nested dissection needs fewer
  // flops than AMD on three laps with landmarks (0.94x), more on a lattice
  // walked row by row (1.22x).
  for (const bool laps : {true, false}) {
    const auto s = laps ? testing::square_loops(40, 6, 0.05, 0.02, true) : testing::lattice_walk(30, 30, 0.05, 0.02);
    const auto snapshot = std::make_shared<const ProblemMatrices>(build_problem_matrices(s.graph));
    const ReorderingResult amd = BackgroundReordering::reorder(snapshot, NodeOrdering::kAmd);
    const ReorderingResult nd = BackgroundReordering::reorder(snapshot, NodeOrdering::kNestedDissection);
    const std::size_t entries = snapshot->entries();
    const double amd_fill = fill_per_entry(*amd.problem), nd_fill = fill_per_entry(*nd.problem);
    EXPECT_EQ(nd_fill < amd_fill, laps) << "AMD " << amd_fill << " nested dissection " << nd_fill;
    EXPECT_EQ(replaces(nd, entries, amd_fill), laps);  // AMD's came first
    EXPECT_EQ(replaces(amd, entries, nd_fill), !laps);  // or dissection's
    EXPECT_FALSE(replaces(amd, entries, amd_fill));    // (no gain)
    // Of a newer graph than the current order's: always; of an older: never.
    EXPECT_TRUE(replaces(nd, entries - 1, 0));
    EXPECT_FALSE(replaces(amd, entries + 1, 1e300));
  }
}

TEST(BackgroundReordering, AnAbandonedJobStopsBeforeItsNextStepWithoutAResult) {
  NodeOrder reversed;
  const auto snapshot = reversed_snapshot(&reversed);
  std::atomic<bool> abandoned{true};
  EXPECT_EQ(BackgroundReordering::reorder(snapshot, NodeOrdering::kAmd, &abandoned).problem, nullptr);
  abandoned = false;
  const BackgroundReordering::Result r = BackgroundReordering::reorder(snapshot, NodeOrdering::kAmd, &abandoned);
  ASSERT_NE(r.problem, nullptr);
  EXPECT_EQ(r.problem->node_order, amd_node_order(*snapshot));
}

// The destructor does not wait for the job (its thread, at idle priority, may
// get no CPU for seconds on a busy machine): the job ends on its own and frees
// its snapshot then, whichever of the two came first. (That it did not wait is
// a timing matter, measured in the destructor's comment, not asserted here.)
TEST(BackgroundReordering, ItsDestructionLeavesARunningJobToEndOnItsOwnAndFreeItsSnapshot) {
  for (const NodeOrdering method : {NodeOrdering::kAmd, NodeOrdering::kNestedDissection}) {
    const auto s = testing::lattice_walk(30, 30, 0.05, 0.02);
    auto snapshot = std::make_shared<const ProblemMatrices>(build_problem_matrices(s.graph));
    const std::weak_ptr<const ProblemMatrices> watch = snapshot;
    {
      BackgroundReordering job;
      job.start(std::move(snapshot), method);
      EXPECT_TRUE(job.running());
    }
    // The job alone held the snapshot: it is freed once the job has ended.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!watch.expired() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_TRUE(watch.expired()) << "the abandoned job still holds its snapshot after 120 s";
  }
}

TEST(BackgroundReordering, NeedsMatricesToStart) {
  BackgroundReordering job;
  EXPECT_THROW(job.start(nullptr), std::logic_error);
  EXPECT_FALSE(job.running());
}

}  // namespace
}  // namespace cplslam
