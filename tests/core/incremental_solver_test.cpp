// IncrementalSolver: streamed graphs end at the batch optimum with every
// intermediate solution certified; pending measurements wait for their pose.
#include "cplslam/incremental_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "cplslam/errors.h"
#include "cplslam/graph_reader.h"
#include "test_graphs.h"

namespace cplslam {
namespace {

// Online order for a file whose pose ids appear in visiting order: step k
// carries every measurement whose newest pose (by first appearance) is k.
struct Step {
  std::vector<PoseMeasurement> poses;
  std::vector<LandmarkMeasurement> landmarks;
};
std::vector<Step> online_steps(const MeasurementGraph& g) {
  std::vector<Step> steps(g.num_poses());
  for (const auto& m : g.pose_measurements())
    steps[std::max(*g.pose_index(m.from), *g.pose_index(m.to))].poses.push_back(m);
  for (const auto& m : g.landmark_measurements()) steps[*g.pose_index(m.pose)].landmarks.push_back(m);
  return steps;
}

// Adds one step's measurements and solves, unless none of them joined the
// graph (all pending): then nullptr.
const Solution* solve_step(IncrementalSolver& inc, const Step& step) {
  for (const auto& m : step.poses) inc.add(m);
  for (const auto& m : step.landmarks) inc.add(m);
  return inc.num_unsolved() == 0 ? nullptr : &inc.solve();
}

// With `options`; expect_updated: some solve was preconditioned by updating
// the previous certified factorization (UpdatedPreconditioner).
void stream_and_check(const MeasurementGraph& g, const std::string& name, const SolverOptions& options = {},
                      bool expect_updated = false) {
  IncrementalSolver inc(options);
  int solves = 0, uncertified = 0, updated = 0;
  std::string first_failure;
  for (const Step& step : online_steps(g)) {
    const Solution* solved = solve_step(inc, step);
    if (solved == nullptr) continue;
    const Solution& s = *solved;
    ++solves;
    updated += s.stats.updated_preconditioner ? 1 : 0;
    if (!s.certificate.certified && uncertified++ == 0)
      first_failure = "solve " + std::to_string(solves) + " (" + std::to_string(s.poses.size()) +
                      " poses): F " + ::testing::PrintToString(s.certificate.objective) + ", bound " +
                      ::testing::PrintToString(s.certificate.lower_bound) + ", gap " +
                      ::testing::PrintToString(s.certificate.relative_gap) + ", lambda_min " +
                      ::testing::PrintToString(s.certificate.lambda_min) + ", rank " + std::to_string(s.certificate.rank);
  }
  EXPECT_EQ(inc.num_pending(), 0u);
  if (expect_updated) {
    EXPECT_GT(updated, 0) << name;
  }
  EXPECT_EQ(uncertified, 0) << name << ": " << uncertified << " of " << solves << " solves uncertified; first: " << first_failure;
  const Solution batch = solve(g);
  ASSERT_TRUE(batch.certificate.certified);
  // Streamed solves stop the trust region early: the last one is within its
  // certified gap of the batch optimum ...
  const double streamed = inc.solution().certificate.objective;
  EXPECT_LE(std::abs(streamed - batch.certificate.objective),
            inc.solution().certificate.relative_gap * streamed + 1e-12)
      << name;
  // ... and refine() brings it to the batch solver's accuracy.
  const Solution& refined = inc.refine();
  EXPECT_TRUE(inc.is_refined());
  EXPECT_TRUE(refined.certificate.certified) << name;
  EXPECT_NEAR(refined.certificate.objective, batch.certificate.objective, 1e-8 * batch.certificate.objective)
      << name;
  EXPECT_EQ(refined.pose_ids, batch.pose_ids);
}

TEST(IncrementalSolver, StreamedSyntheticGraphWithLandmarksEndsAtBatchOptimum) {
  const auto s = testing::square_loops(20, 3, 0.05, 0.02, true);
  stream_and_check(s.graph, "square loops");
}

TEST(IncrementalSolver, LeafPosesAndFirstSightingsExtendTheCertifiedOptimumWithoutSolving) {
  const auto s = testing::square_loops(20, 2, 0.05, 0.02, true);
  IncrementalSolver inc;
  int trivial = 0;
  for (const Step& step : online_steps(s.graph)) {
    const Solution* solved = solve_step(inc, step);
    if (solved == nullptr) continue;
    const Solution& sol = *solved;
    ASSERT_TRUE(sol.certificate.certified);
    if (!sol.stats.trivial_extension) {
      inc.refine();  // so that the extensions start from the batch accuracy
      continue;
    }
    ++trivial;
    EXPECT_TRUE(inc.is_refined());  // composition keeps the accuracy
    // The extension is exactly what a batch solve of the same graph finds.
    const Solution batch = solve(inc.graph());
    ASSERT_EQ(sol.poses.size(), batch.poses.size());
    EXPECT_NEAR(sol.certificate.objective, batch.certificate.objective, 1e-8 * batch.certificate.objective + 1e-12);
    EXPECT_LE(sol.certificate.lower_bound, batch.certificate.objective);
    for (std::size_t k = 0; k < sol.poses.size(); ++k) {
      EXPECT_NEAR(sol.poses[k].x, batch.poses[k].x, 1e-6);
      EXPECT_NEAR(sol.poses[k].y, batch.poses[k].y, 1e-6);
    }
    for (std::size_t l = 0; l < sol.landmarks.size(); ++l) EXPECT_NEAR(sol.landmarks[l].x, batch.landmarks[l].x, 1e-6);
  }
  EXPECT_GT(trivial, 5);  // odometry-only steps between the loop closures
}

// Non-trivial solves of a pose-by-pose stream, and how they were set up.
struct StreamCounts {
  int solves = 0, reordered = 0, shifted = 0, certified = 0;
  int prepared = 0;  // prepare() calls that re-ordered / background re-orderings started
  int adopted = 0;   // solves that started from a re-ordering done in the background
  int stopped = 0;   // prepare() calls that stopped part way (kPrepareOneStepAtATime)
  int dissected = 0;  // solves in an order from nested dissection
  std::size_t dissections_tried = 0, dissection_orders = 0;  // IncrementalSolver's, at the end
  std::size_t dissections_in_prepare = 0;  // ... of which kept within prepare() (kPrepare)
  double refined_objective = 0;
};
// What runs after every solve: nothing, prepare(), prepare_in_background()
// (as cplslamd does when idle), or prepare() told after every step that a
// measurement arrived (cplslamd when the next one comes quickly).
enum class Idle { kNothing, kPrepare, kPrepareInBackground, kPrepareOneStepAtATime };
StreamCounts stream_counts(const MeasurementGraph& g, const SolverOptions& options, bool prepare = false,
                           Idle idle = Idle::kNothing) {
  if (prepare) idle = Idle::kPrepare;
  IncrementalSolver inc(options);
  EXPECT_FALSE(inc.prepare());  // nothing solved, nothing to re-order
  StreamCounts c;
  for (const Step& step : online_steps(g)) {
    const Solution* solved = solve_step(inc, step);
    if (solved == nullptr) continue;
    const Solution& s = *solved;
    if (s.stats.trivial_extension) continue;
    ++c.solves;
    c.reordered += s.stats.reordered ? 1 : 0;
    c.shifted += s.stats.shifted_preconditioner ? 1 : 0;
    c.certified += s.certificate.certified ? 1 : 0;
    c.adopted += s.stats.time_prepare > 0 ? 1 : 0;
    c.dissected += s.stats.dissection_order ? 1 : 0;
    const bool due = inc.prepare_due();
    if (idle == Idle::kPrepareInBackground) {
      const double f = s.certificate.objective;
      const bool running = inc.preparing();
      const bool started = inc.prepare_in_background();
      EXPECT_EQ(started, due && !running);
      if (started) {
        ++c.prepared;
        EXPECT_TRUE(inc.preparing());
        EXPECT_FALSE(inc.prepare_in_background());  // one at a time
      }
      EXPECT_EQ(inc.solution().certificate.objective, f);
    }
    if (idle == Idle::kPrepareOneStepAtATime) {
      int asked = 0;
      const bool worked = inc.prepare([&asked] { return asked++ > 0; });  // one step per call
      EXPECT_EQ(worked, due);
      if (worked) {
        ++c.prepared;
        c.stopped += inc.preparing() ? 1 : 0;
      }
      EXPECT_EQ(inc.prepare_due(), inc.preparing());  // stopped part way, or done
    }
    if (idle == Idle::kPrepare) {
      const double f = s.certificate.objective;
      const std::size_t dissections = inc.dissection_orders();
      const bool worked = inc.prepare();
      c.dissections_in_prepare += inc.dissection_orders() - dissections;
      EXPECT_EQ(worked, due);
      if (worked) {
        ++c.prepared;
        EXPECT_FALSE(inc.prepare_due());
        EXPECT_FALSE(inc.prepare());  // done: until the next solve's fill grows
      }
      EXPECT_EQ(&inc.solution(), &s);
      EXPECT_EQ(inc.solution().certificate.objective, f);
    }
  }
  if (inc.preparing()) {
    EXPECT_TRUE(inc.prepare());  // waits for it
    EXPECT_FALSE(inc.preparing());
  }
  EXPECT_EQ(inc.take_prepare_error(), "");
  c.dissections_tried = inc.dissections_tried();
  c.dissection_orders = inc.dissection_orders();
  c.refined_objective = inc.refine().certificate.objective;
  return c;
}

TEST(IncrementalSolver, ReusesTheEliminationOrderUntilItsFillGrows) {
  const auto s = testing::square_loops(20, 4, 0.05, 0.02, true);
  const double batch = solve(s.graph).certificate.objective;
  const StreamCounts reuse = stream_counts(s.graph, SolverOptions{});
  EXPECT_EQ(reuse.certified, reuse.solves);
  EXPECT_GE(reuse.reordered, 1);  // the first solve
  EXPECT_LT(reuse.reordered, reuse.solves) << "no solve reused the order";
  EXPECT_NEAR(reuse.refined_objective, batch, 1e-8 * batch);
  SolverOptions always;
  always.reorder_fill_growth = 0;
  const StreamCounts fresh = stream_counts(s.graph, always);
  EXPECT_EQ(fresh.reordered, fresh.solves);
  EXPECT_NEAR(fresh.refined_objective, batch, 1e-8 * batch);
}

TEST(IncrementalSolver, PrepareReordersWhileIdleSoThatNoLaterSolveHasTo) {
  const auto s = testing::square_loops(20, 4, 0.05, 0.02, true);
  const double batch = solve(s.graph).certificate.objective;
  const StreamCounts inline_amd = stream_counts(s.graph, SolverOptions{});
  ASSERT_GE(inline_amd.reordered, 2) << "the stream never re-orders after its first solve";
  const StreamCounts idle_amd = stream_counts(s.graph, SolverOptions{}, true);
  EXPECT_GE(idle_amd.prepared, 1);
  EXPECT_EQ(idle_amd.reordered, 1);  // the first solve orders; prepare() all the later ones
  EXPECT_EQ(idle_amd.certified, idle_amd.solves);
  EXPECT_NEAR(idle_amd.refined_objective, batch, 1e-8 * batch);
}

TEST(IncrementalSolver, TriesNestedDissectionBesideAmdAndKeepsItOnlyWhereItNeedsFewerFlops) {
  // Tried at every re-ordering (a threshold of 1 flop per node): on three
  // laps of landmark sightings dissection needs fewer flops than AMD (0.94x
  // for the whole graph) and is kept; on a lattice walked row by row more for
  // the whole graph (1.11x at 20 x 20), but not for every prefix. Whichever
  // order is kept (BackgroundReordering.Replaces... tests the choice), every
  // map is certified and the stream ends at the batch optimum.
  SolverOptions always;
  always.dissection_flops_per_node = 1;
  const auto laps = testing::square_loops(40, 6, 0.05, 0.02, true);
  const double laps_batch = solve(laps.graph).certificate.objective;
  const StreamCounts kept = stream_counts(laps.graph, always, true);
  EXPECT_GE(kept.dissection_orders, 1u);
  EXPECT_LE(kept.dissection_orders, kept.dissections_tried);
  EXPECT_GE(kept.dissected, 1);
  EXPECT_EQ(kept.certified, kept.solves);
  EXPECT_NEAR(kept.refined_objective, laps_batch, 1e-8 * laps_batch);
  // prepare() without `interrupted` waits for it: none is left to a solve.
  EXPECT_EQ(kept.dissections_in_prepare, kept.dissection_orders);
  // As cplslamd runs it (a re-ordering stopped by every arrival, or on
  // another thread): a solve takes the dissection once it is ready, whenever
  // that is, and nothing else changes.
  for (const Idle idle : {Idle::kPrepareOneStepAtATime, Idle::kPrepareInBackground}) {
    const StreamCounts c = stream_counts(laps.graph, always, false, idle);
    EXPECT_GE(c.dissections_tried, 1u);
    EXPECT_LE(c.dissection_orders, c.dissections_tried);
    EXPECT_EQ(c.certified, c.solves);
    EXPECT_NEAR(c.refined_objective, laps_batch, 1e-8 * laps_batch);
  }

  const auto lattice = testing::lattice_walk(20, 20, 0.05, 0.02);
  const double lattice_batch = solve(lattice.graph).certificate.objective;
  const StreamCounts tried = stream_counts(lattice.graph, always, true);
  EXPECT_GE(tried.dissections_tried, 2u);
  EXPECT_EQ(tried.certified, tried.solves);
  EXPECT_NEAR(tried.refined_objective, lattice_batch, 1e-8 * lattice_batch);

  // Not at all below the default threshold (both graphs' AMD orders need
  // fewer flops per node), nor with 0.
  EXPECT_EQ(stream_counts(laps.graph, SolverOptions{}, true).dissections_tried, 0u);
  SolverOptions never;
  never.dissection_flops_per_node = 0;
  EXPECT_EQ(stream_counts(laps.graph, never, true).dissections_tried, 0u);
}

TEST(IncrementalSolver, APrepareThatStopsBetweenStepsGoesOnAtTheNextCall) {
  // One step per idle moment: the re-ordering spans several solves, which
  // keep the current order meanwhile (none runs AMD itself), and a later one
  // starts from it.
  const auto s = testing::square_loops(20, 4, 0.05, 0.02, true);
  const double batch = solve(s.graph).certificate.objective;
  const StreamCounts steps = stream_counts(s.graph, SolverOptions{}, false, Idle::kPrepareOneStepAtATime);
  EXPECT_GE(steps.stopped, 3);  // four steps: at least three calls stop part way
  EXPECT_GE(steps.adopted, 1);
  EXPECT_EQ(steps.reordered, 1);
  EXPECT_EQ(steps.certified, steps.solves);
  EXPECT_NEAR(steps.refined_objective, batch, 1e-8 * batch);
}

TEST(IncrementalSolver, AfterAnInterruptedReorderingTheNextWaitsForTheBusyFillGrowth) {
  // Measurements that keep stopping prepare() between its steps mean idle
  // time is scarce: the next re-ordering waits for busy_reorder_fill_growth.
  // Uninterrupted ones keep reorder_fill_growth.
  const auto s = testing::square_loops(40, 6, 0.05, 0.02, true);
  const double batch = solve(s.graph).certificate.objective;
  SolverOptions eager;
  eager.busy_reorder_fill_growth = eager.reorder_fill_growth;
  const StreamCounts eager_steps = stream_counts(s.graph, eager, false, Idle::kPrepareOneStepAtATime);
  const StreamCounts busy_steps = stream_counts(s.graph, SolverOptions{}, false, Idle::kPrepareOneStepAtATime);
  ASSERT_GE(eager_steps.adopted, 3) << "too few re-orderings to tell";
  EXPECT_LT(busy_steps.adopted, eager_steps.adopted);
  EXPECT_EQ(busy_steps.certified, busy_steps.solves);
  EXPECT_NEAR(busy_steps.refined_objective, batch, 1e-8 * batch);
  // Never interrupted: the busy growth does not apply.
  EXPECT_EQ(stream_counts(s.graph, SolverOptions{}, true).adopted, stream_counts(s.graph, eager, true).adopted);
}

TEST(IncrementalSolver, PrepareInBackgroundReordersWhileSolvesGoOnWithTheCurrentOrder) {
  // Solves right after the start do not wait for the re-ordering (their own
  // order then is the old one, extended); whichever solve finds it ready
  // starts from it. Either way no solve after the first runs AMD itself, and
  // every one is certified and the stream ends at the batch optimum.
  const auto s = testing::square_loops(20, 4, 0.05, 0.02, true);
  const double batch = solve(s.graph).certificate.objective;
  // (Without max_extended_fill_growth: on a loaded machine the job at idle
  // priority can lag so far behind that a solve orders afresh itself, which
  // ABurstOfMeasurements... tests.)
  SolverOptions options;
  options.max_extended_fill_growth = 1e9;
  const StreamCounts bg = stream_counts(s.graph, options, false, Idle::kPrepareInBackground);
  EXPECT_GE(bg.prepared, 1);
  EXPECT_LE(bg.adopted, bg.prepared);
  EXPECT_EQ(bg.reordered, 1);
  EXPECT_EQ(bg.certified, bg.solves);
  EXPECT_NEAR(bg.refined_objective, batch, 1e-8 * batch);
}

// Adds the measurements of steps [from, to) without solving (a burst).
void add_steps(IncrementalSolver& inc, const std::vector<Step>& steps, std::size_t from, std::size_t to) {
  for (std::size_t k = from; k < to; ++k) {
    for (const auto& m : steps[k].poses) inc.add(m);
    for (const auto& m : steps[k].landmarks) inc.add(m);
  }
}

// Streams `steps` up to the first solve after which a re-ordering is due,
// and leaves it stopped after one step (prepare() told that a measurement
// arrived). Returns the number of steps taken, 0 if none came due.
std::size_t stream_until_a_reordering_is_under_way(IncrementalSolver& inc, const std::vector<Step>& steps) {
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (solve_step(inc, steps[k]) == nullptr) continue;
    int asked = 0;
    if (inc.prepare([&asked] { return asked++ > 0; }) && inc.preparing()) return k + 1;
  }
  return 0;
}

TEST(IncrementalSolver, ABurstOfMeasurementsIsOrderedAfreshEvenWhileAReorderingIsUnderWay) {
  // While a re-ordering is under way solves extend the kept order; hundreds
  // of poses appended to it at once would fill the factor far beyond
  // max_extended_fill_growth (cplslamd fed a stream faster than it solves).
  const auto s = testing::square_loops(40, 10, 0.05, 0.02, true);
  const std::vector<Step> steps = online_steps(s.graph);
  const double batch = solve(s.graph).certificate.objective;
  for (const bool limited : {true, false}) {
    SCOPED_TRACE(limited ? "limited" : "unlimited");
    SolverOptions options;
    options.reorder_fill_growth = 1e-9;  // due at the first growth
    if (!limited) options.max_extended_fill_growth = 1e9;  // never
    IncrementalSolver inc(options);
    const std::size_t taken = stream_until_a_reordering_is_under_way(inc, steps);
    ASSERT_GT(taken, 0u);
    ASSERT_LT(taken, steps.size() / 4);
    add_steps(inc, steps, taken, steps.size());
    const Solution& burst = inc.solve();
    EXPECT_TRUE(burst.certificate.certified);
    EXPECT_EQ(burst.stats.reordered, limited);
    EXPECT_EQ(inc.preparing(), !limited);  // the older graph's re-ordering is dropped
    if (limited) {
      EXPECT_FALSE(inc.prepare());  // and nothing is due: the order is fresh
    }
    EXPECT_NEAR(inc.refine().certificate.objective, batch, 1e-8 * batch);
  }
}

TEST(IncrementalSolver, ABackgroundReorderingOfAnOlderGraphThanTheOrderIsDropped) {
  // A background re-ordering of the graph's first half starts right before
  // a burst solve of the rest, which orders afresh itself (here beyond 2x
  // the fill). If the job is still running then, the solve does not wait
  // and the job's result comes later, older than the solve's order:
  // prepare() takes it and drops it. If it had finished (the solve starts
  // microseconds after it, but a loaded machine may deschedule this thread),
  // the burst solve adopted it before extending, the same checks hold, and
  // the attempt is repeated: the drop itself must be seen at least once.
  const auto s = testing::square_loops(40, 10, 0.05, 0.02, true);
  const std::vector<Step> steps = online_steps(s.graph);
  SolverOptions options;
  options.reorder_fill_growth = 1e-9;
  options.max_extended_fill_growth = 1;
  bool dropped = false;
  for (int attempt = 0; attempt < 5 && !dropped; ++attempt) {
    SCOPED_TRACE(attempt);
    IncrementalSolver inc(options);
    std::size_t half = 0;  // the first solve of the second half after which a re-ordering is due
    while (half < steps.size() * 3 / 4 &&
           !(solve_step(inc, steps[half++]) != nullptr && half >= steps.size() / 2 && inc.prepare_due())) {
    }
    ASSERT_LT(half, steps.size() * 3 / 4) << "no re-ordering came due";
    add_steps(inc, steps, half, steps.size() - 1);
    ASSERT_TRUE(inc.prepare_in_background());  // of the first half's matrices
    const Solution& burst = inc.solve();
    EXPECT_TRUE(burst.stats.reordered);
    dropped = inc.preparing();  // the job was not taken before the solve
    inc.prepare();              // waits for it, if still running
    EXPECT_FALSE(inc.preparing());
    solve_step(inc, steps.back());
    const Solution& refined = inc.refine();  // (a solve, also if the last step was a leaf)
    EXPECT_EQ(refined.stats.time_prepare, 0) << "started from the older graph's re-ordering";
    EXPECT_FALSE(refined.stats.reordered);
    EXPECT_TRUE(refined.certificate.certified);
  }
  EXPECT_TRUE(dropped) << "the background job finished before the burst solve in each of 5 attempts";
}

TEST(IncrementalSolver, PreconditionsWithThePreviousCertifiedShiftAndEndsAtTheSameOptimum) {
  const auto s = testing::square_loops(20, 4, 0.05, 0.02, true);
  const double batch = solve(s.graph).certificate.objective;
  const StreamCounts shifted = stream_counts(s.graph, SolverOptions{});
  EXPECT_EQ(shifted.certified, shifted.solves);
  EXPECT_EQ(shifted.shifted, shifted.solves - 1);  // all but the first: every solve before was certified
  EXPECT_NEAR(shifted.refined_objective, batch, 1e-8 * batch);
  SolverOptions plain;
  plain.shifted_preconditioner = false;
  const StreamCounts unshifted = stream_counts(s.graph, plain);
  EXPECT_EQ(unshifted.shifted, 0);
  EXPECT_EQ(unshifted.certified, unshifted.solves);
  EXPECT_NEAR(unshifted.refined_objective, batch, 1e-8 * batch);
}

class SmallDatasetStream : public ::testing::TestWithParam<const char*> {};

TEST_P(SmallDatasetStream, EveryUpdateCertifiedAndFinalEqualsBatch) {
  const std::string path = std::string(CPLSLAM_DATASET_DIR) + "/" + GetParam() + ".g2o";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  stream_and_check(read_graph_file(path), GetParam());
  // Again with every solve after a certified one preconditioned by updating
  // the previous factorization (the default only does where it is cheaper).
  SolverOptions always_update;
  always_update.preconditioner_update_ratio = 1e9;
  stream_and_check(read_graph_file(path), std::string(GetParam()) + " (updated preconditioner)", always_update,
                   /*expect_updated=*/true);
}

INSTANTIATE_TEST_SUITE_P(Shared2D, SmallDatasetStream, ::testing::Values("MITb", "FR079", "CSAIL"));

TEST(IncrementalSolver, MeasurementsWaitForTheirPoseInArrivalOrder) {
  IncrementalSolver inc;
  const auto edge = [](PoseId a, PoseId b) { return make_pose_measurement(a, b, 1, 0, 0.1, {10, 0, 0, 10, 0, 10}); };
  inc.add(edge(0, 1));
  inc.add(edge(5, 6));  // not connected yet
  inc.add(make_landmark_measurement(6, 42, 1, 1, {5, 0, 5}));  // pose 6 unknown yet
  EXPECT_EQ(inc.num_pending(), 2u);
  EXPECT_EQ(inc.graph().num_poses(), 2u);
  const Solution& first = inc.solve();
  EXPECT_EQ(first.poses.size(), 2u);
  inc.add(edge(1, 5));  // connects 5, then 6, then the landmark
  EXPECT_EQ(inc.num_pending(), 0u);
  EXPECT_EQ(inc.graph().num_poses(), 4u);
  EXPECT_EQ(inc.graph().num_landmarks(), 1u);
  EXPECT_EQ(inc.graph().pose_ids(), (std::vector<PoseId>{0, 1, 5, 6}));
  const Solution& s = inc.solve();
  EXPECT_TRUE(s.certificate.certified);
  EXPECT_NEAR(s.certificate.objective, 0, 1e-9);  // a tree: every residual vanishes
  EXPECT_EQ(s.landmark_ids, (std::vector<LandmarkId>{42}));
}

TEST(IncrementalSolver, RefineNeedsASolveAndSkipsUnsolvedMeasurements) {
  IncrementalSolver inc;
  EXPECT_THROW(inc.refine(), EmptyGraphError);
  const auto s = testing::square_loops(6, 2, 0.05, 0.02, false);
  const auto& all = s.graph.pose_measurements();
  for (std::size_t e = 0; e + 1 < all.size(); ++e) inc.add(all[e]);
  inc.solve();
  EXPECT_TRUE(inc.is_refined());  // nothing certified before: the batch tolerance
  inc.add(all.back());            // closes the last loop
  const Solution& streamed = inc.solve();
  ASSERT_FALSE(streamed.stats.trivial_extension);
  ASSERT_TRUE(streamed.certificate.certified);
  EXPECT_FALSE(inc.is_refined());  // warm from a certified map: the streaming tolerance
  const double f = inc.refine().certificate.objective;
  EXPECT_TRUE(inc.is_refined());
  const Solution* refined = &inc.solution();
  EXPECT_EQ(&inc.refine(), refined);  // refined already: no new solve
  EXPECT_NEAR(f, solve(inc.graph()).certificate.objective, 1e-8 * f);
  // A measurement solve() has not seen: refine() leaves the solution alone.
  const PoseMeasurement& first = s.graph.pose_measurements().front();
  inc.add(make_pose_measurement(first.to, 1000, 1, 0, 0, {1, 0, 0, 1, 0, 1}));
  EXPECT_EQ(inc.num_unsolved(), 1u);
  EXPECT_EQ(&inc.refine(), refined);
  EXPECT_EQ(inc.solution().poses.size(), s.graph.num_poses());
}

// eta relative to the multipliers' mean, tr(Lambda) / n.
double relative_eta(const Solution& s) {
  return s.certificate.eta * static_cast<double>(s.poses.size()) / s.certificate.relaxed_objective;
}

TEST(IncrementalSolver, StreamedMapsProveTheStreamingBoundAndRefineProvesTheBatchOne) {
  const auto s = testing::square_loops(6, 2, 0.05, 0.02, false);
  const auto& all = s.graph.pose_measurements();
  SolverOptions options;
  ASSERT_GT(options.streaming_eta_rel, options.eta_rel);
  ASSERT_LE(2 * options.streaming_eta_rel, options.max_relative_gap);
  IncrementalSolver inc(options);
  for (std::size_t e = 0; e + 1 < all.size(); ++e) inc.add(all[e]);
  EXPECT_NEAR(relative_eta(inc.solve()), options.eta_rel, 1e-9);  // nothing certified before
  inc.add(all.back());                                             // closes the last loop
  const Solution& streamed = inc.solve();
  ASSERT_FALSE(streamed.stats.trivial_extension);
  ASSERT_TRUE(streamed.certificate.certified);
  EXPECT_NEAR(relative_eta(streamed), options.streaming_eta_rel, 1e-9);
  // The bound it proves gives up n eta = streaming_eta_rel tr(Lambda), within the gap.
  EXPECT_GE(streamed.certificate.relative_gap, 0.99 * options.streaming_eta_rel);
  EXPECT_LE(streamed.certificate.relative_gap, options.max_relative_gap);
  EXPECT_FALSE(inc.is_refined());
  const Solution& refined = inc.refine();
  ASSERT_TRUE(refined.certificate.certified);
  EXPECT_NEAR(relative_eta(refined), options.eta_rel, 1e-9);
  EXPECT_LT(refined.certificate.relative_gap, 2 * options.eta_rel);
  // A streaming eta below eta_rel is raised to it.
  options.streaming_eta_rel = 0;
  IncrementalSolver same(options);
  for (std::size_t e = 0; e + 1 < all.size(); ++e) same.add(all[e]);
  same.solve();
  same.add(all.back());
  EXPECT_NEAR(relative_eta(same.solve()), options.eta_rel, 1e-9);
}

// Options under which no map is certified: a relative gap of 1e-300 is
// below what any bound proves (eta is at least 1e-15 of Gamma~'s scale).
SolverOptions unprovable_options() {
  SolverOptions o;
  o.eta_rel = o.streaming_eta_rel = 0;
  o.max_relative_gap = 1e-300;
  return o;
}

TEST(IncrementalSolver, AnUncertifiedMapExtendsByLeavesStaysUncertifiedAndIsRefinedLater) {
  // A gap no certificate meets stands in for a relaxation that is not tight.
  const SolverOptions unprovable = unprovable_options();
  IncrementalSolver inc(unprovable);
  const auto s = testing::square_loops(8, 2, 0.05, 0.02, false);
  const auto& all = s.graph.pose_measurements();
  // Odometry up to pose 1011 and the loop closures among those poses.
  std::vector<PoseMeasurement> first, leaves;
  for (const PoseMeasurement& m : all) (std::max(m.from, m.to) <= 1011 ? first : leaves).push_back(m);
  for (const PoseMeasurement& m : first) inc.add(m);
  const Solution& solved = inc.solve();
  ASSERT_FALSE(solved.stats.trivial_extension);
  ASSERT_FALSE(solved.certificate.certified);
  const double f = solved.certificate.objective;
  inc.add(leaves.front());  // 1011 -> 1012: a leaf
  ASSERT_EQ(leaves.front().to, 1012);
  const Solution& extended = inc.solve();
  EXPECT_TRUE(extended.stats.trivial_extension);
  EXPECT_FALSE(extended.certificate.certified);
  EXPECT_DOUBLE_EQ(extended.certificate.objective, f);  // zero residual on the leaf
  EXPECT_EQ(extended.poses.size(), inc.graph().num_poses());
  EXPECT_FALSE(inc.is_refined());
  const Solution& refined = inc.refine();
  EXPECT_FALSE(refined.stats.trivial_extension);  // solved again
  EXPECT_FALSE(refined.certificate.certified);
  EXPECT_TRUE(inc.is_refined());
  EXPECT_NEAR(refined.certificate.objective, solve(inc.graph()).certificate.objective, 1e-8 * f);
}

TEST(IncrementalSolver, StreamedMapsArePolishedLooselyAndRefineRePolishesThem) {
  // With no gap provable, every solve polishes the rounded map on (QP):
  // streamed maps to streaming_polish_grad_tol_rel (from the previous map's
  // rotations), so they are not refined until refine() polishes again.
  const SolverOptions unprovable = unprovable_options();
  const auto s = testing::square_loops(8, 2, 0.05, 0.02, false);
  const Solution batch = solve(s.graph, unprovable);
  ASSERT_TRUE(batch.stats.polished);
  IncrementalSolver inc(unprovable);
  int polished = 0, solves = 0;
  for (const Step& step : online_steps(s.graph)) {
    const Solution* solved = solve_step(inc, step);
    if (solved == nullptr) continue;
    const Solution& sol = *solved;
    if (sol.stats.trivial_extension) continue;
    ++solves;
    polished += sol.stats.polished ? 1 : 0;
    EXPECT_FALSE(inc.is_refined()) << "after solve " << solves;
  }
  ASSERT_GT(solves, 0);
  EXPECT_EQ(polished, solves);
  const double streamed = inc.solution().certificate.objective;
  const Solution& refined = inc.refine();
  EXPECT_TRUE(refined.stats.polished);
  EXPECT_TRUE(inc.is_refined());
  EXPECT_NEAR(refined.certificate.objective, batch.certificate.objective, 1e-8 * batch.certificate.objective);
  EXPECT_NEAR(streamed, batch.certificate.objective, 1e-6 * batch.certificate.objective);
}

TEST(IncrementalSolver, AfterARelaxationThatIsNotTightTheProvedBoundStreamsToo) {
  // Rotation noise far above what the weights say (0.8 rad against
  // kappa 100): neither this graph nor its prefix without the last loop
  // closure has a tight relaxation, but the staircase proves its rank-2
  // optimum, so each map carries a proved bound below its F.
  const auto s = testing::square_loops(12, 3, 0.3, 0.8, false, 2);
  const auto& all = s.graph.pose_measurements();
  const SolverOptions options;
  const Solution batch = solve(s.graph, options);
  ASSERT_FALSE(batch.certificate.certified);
  ASSERT_TRUE(batch.stats.polished);
  IncrementalSolver inc(options);
  for (std::size_t e = 0; e + 1 < all.size(); ++e) inc.add(all[e]);
  const Solution& prefix = inc.solve();
  ASSERT_FALSE(prefix.certificate.certified);
  ASSERT_GT(prefix.certificate.lower_bound, 0);
  EXPECT_NEAR(relative_eta(prefix), options.eta_rel, 1e-9);  // nothing proved before
  inc.add(all.back());
  const Solution& streamed = inc.solve();
  ASSERT_FALSE(streamed.stats.trivial_extension);
  EXPECT_FALSE(streamed.certificate.certified);
  // Warm from a proved relaxation: the streaming bound, still a bound.
  EXPECT_NEAR(relative_eta(streamed), options.streaming_eta_rel, 1e-9);
  EXPECT_LE(streamed.certificate.lower_bound, batch.certificate.lower_bound);
  EXPECT_GT(streamed.certificate.lower_bound, (1 - 2 * options.streaming_eta_rel) * batch.certificate.lower_bound);
  // Polished to streaming_polish_grad_tol_rel: here 1.8e-6 above batch (a
  // chi-square of 0.002 in all), refine() polishes to the batch tolerance.
  EXPECT_NEAR(streamed.certificate.objective, batch.certificate.objective, 1e-5 * batch.certificate.objective);
  EXPECT_FALSE(inc.is_refined());
  const Solution& refined = inc.refine();
  EXPECT_NEAR(relative_eta(refined), options.eta_rel, 1e-9);
  EXPECT_NEAR(refined.certificate.lower_bound, batch.certificate.lower_bound, 1e-8 * batch.certificate.objective);
  EXPECT_NEAR(refined.certificate.objective, batch.certificate.objective, 1e-8 * batch.certificate.objective);

  // Where the staircase proved nothing (rank one: S + eta I > 0 there would
  // make the relaxation tight), the next solve keeps the batch tolerances.
  SolverOptions capped;
  capped.r0 = capped.max_rank = 1;
  IncrementalSolver unproved(capped);
  for (std::size_t e = 0; e + 1 < all.size(); ++e) unproved.add(all[e]);
  const Solution& first = unproved.solve();
  ASSERT_FALSE(first.certificate.certified);
  ASSERT_LT(first.certificate.lambda_min, -first.certificate.eta);  // S + eta I not proved
  unproved.add(all.back());
  const Solution& next = unproved.solve();
  ASSERT_FALSE(next.stats.trivial_extension);
  EXPECT_NEAR(relative_eta(next), capped.eta_rel, 1e-9);
}

TEST(IncrementalSolver, LeavesUncertifiedOnlyGraphsTheBatchSolverCannotCertifyEither) {
  // M3500c in small: rotation noise at which some prefixes' relaxations are
  // not tight. Every map of the stream, trivial extensions included, against
  // a batch solve of the same graph: a map the batch solver certifies is
  // certified in the stream too, and each side's proved bound lies below the
  // other side's F (a bound below every feasible F, so also below batch's).
  struct Case {
    unsigned seed;
    double sigma_r;
  };
  for (const Case c : {Case{6, 0.6}, Case{12, 0.6}}) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    const auto s = testing::square_loops(12, 4, 0.3, c.sigma_r, false, c.seed);
    IncrementalSolver inc;
    int certified = 0, uncertified = 0, recertified = 0;
    bool last_certified = true;
    for (const Step& step : online_steps(s.graph)) {
      const Solution* solved = solve_step(inc, step);
      if (solved == nullptr) continue;
      const Solution& streamed = *solved;
      const Solution batch = solve(inc.graph());
      SCOPED_TRACE(std::to_string(streamed.poses.size()) + " poses");
      if (batch.certificate.certified) {
        EXPECT_TRUE(streamed.certificate.certified);
      }
      const double slack = 1e-12 * batch.certificate.objective;
      EXPECT_LE(streamed.certificate.lower_bound, batch.certificate.objective + slack);
      EXPECT_LE(batch.certificate.lower_bound, streamed.certificate.objective + slack);
      (streamed.certificate.certified ? certified : uncertified)++;
      if (streamed.certificate.certified && !last_certified) ++recertified;
      last_certified = streamed.certificate.certified;
    }
    // Not vacuous: the stream goes into prefixes that are not tight and back.
    EXPECT_GT(uncertified, 0);
    EXPECT_GT(recertified, 0);
    EXPECT_GT(certified, 0);
  }
}

TEST(IncrementalSolver, RefinesAnUncertifiedMapToNoWorseAnFThanTheBatchSolvers) {
  // Noisy streams whose relaxation is not tight in places: there the refine
  // polished from the previous map's rotations alone and stayed in their
  // basin, up to 9.5% (seed 30) and 12.8% (seed 40) above the F the batch
  // solver reaches by polishing the rounded solution (M3500c: 8.6e-4 at
  // 603 poses). It polishes from both now and keeps the lower F.
  for (const unsigned seed : {30u, 40u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto s = testing::square_loops(12, 4, 0.3, 0.6, false, seed);
    IncrementalSolver inc;
    int uncertified = 0;
    for (const Step& step : online_steps(s.graph)) {
      if (solve_step(inc, step) == nullptr || inc.solution().certificate.certified) continue;
      ++uncertified;
      const double refined = inc.refine().certificate.objective;
      const double batch = solve(inc.graph()).certificate.objective;
      EXPECT_LE(refined, batch * (1 + 1e-9)) << inc.graph().num_poses() << " poses";
    }
    EXPECT_GT(uncertified, 0);
  }
}

TEST(IncrementalSolver, ChecksExactnessFromItsOwnRefinedSolveAsTheBatchCheckDoes) {
  // LeavesUncertifiedOnlyGraphsTheBatchSolverCannotCertifyEither's first
  // stream. After every step, the verdict from the streamed solver's own
  // refined Y (no batch solve) is the batch check's for the same graph, with
  // the same evidence; maps extended trivially (their Y and matrices are of
  // the graph before) included, certified or not. From r0 = 1 too: then the
  // rank-two optima are found at rank 2 and the warm start kept at rank 1,
  // and it is the untruncated Y that is examined.
  const auto s = testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  for (const int r0 : {2, 1}) {
  SCOPED_TRACE("r0 " + std::to_string(r0));
  SolverOptions options;
  options.r0 = r0;
  IncrementalSolver inc(options);
  int not_exact = 0, trivial_certified = 0, trivial_uncertified = 0;
  for (const Step& step : online_steps(s.graph)) {
    const Solution* solved = solve_step(inc, step);
    if (solved == nullptr) continue;
    if (solved->stats.trivial_extension) (solved->certificate.certified ? trivial_certified : trivial_uncertified)++;
    const ExactnessReport streamed = inc.check_exactness();
    const ExactnessReport batch = check_relaxation_exactness(inc.graph(), options);
    SCOPED_TRACE(std::to_string(inc.graph().num_poses()) + " poses: " + streamed.reason + " / " + batch.reason);
    EXPECT_TRUE(inc.is_refined());
    EXPECT_EQ(streamed.solution.certificate.objective, inc.solution().certificate.objective);
    EXPECT_EQ(streamed.solution.poses.size(), inc.graph().num_poses());
    ASSERT_NE(streamed.verdict, Exactness::kUndecided);
    EXPECT_EQ(streamed.verdict, batch.verdict);
    EXPECT_EQ(streamed.null_dimension, batch.null_dimension);
    EXPECT_EQ(streamed.optimum_rank, batch.optimum_rank);
    ASSERT_EQ(streamed.optimum_eigenvalues.size(), batch.optimum_eigenvalues.size());
    for (std::size_t i = 0; i < batch.optimum_eigenvalues.size(); ++i)
      EXPECT_NEAR(streamed.optimum_eigenvalues[i], batch.optimum_eigenvalues[i],
                  1e-2 * batch.optimum_eigenvalues[0]);
    // S's eigenvalues too, beyond its null space (below: round-off), though
    // the streamed check starts its iteration from the previous one's.
    ASSERT_EQ(streamed.s_eigenvalues.size(), batch.s_eigenvalues.size());
    for (std::size_t i = static_cast<std::size_t>(batch.null_dimension); i < batch.s_eigenvalues.size(); ++i)
      EXPECT_NEAR(streamed.s_eigenvalues[i], batch.s_eigenvalues[i], 1e-4 * batch.s_eigenvalues[i]) << i;
    if (streamed.verdict == Exactness::kNotExact) ++not_exact;
  }
  EXPECT_GT(not_exact, 0);  // not vacuous: both kinds of extension and graphs that are not exact
  EXPECT_GT(trivial_certified, 0);
  EXPECT_GT(trivial_uncertified, 0);
  }
}

TEST(IncrementalSolver, AnExactnessCheckStartsFromTheLastConvergedOnesEigenvectors) {
  // A 300-pose stream checked at 250 poses and again 10 poses later: the
  // second check's iteration for S's smallest eigenpairs starts from the
  // first's Ritz vectors (rows composed for the new poses), to the batch
  // check's eigenvalues. Checked again on the same graph, after a check
  // interrupted there, it starts from converged vectors and runs only the
  // two iterations a start gets (from random vectors, the batch check, more).
  // (On M3500c's 1296 uncertified maps, each checked: the same verdicts and
  // eigenvalues to 1e-6, check_exactness median 11.3 ms instead of 23.8.)
  const auto s = testing::square_loops(100, 3, 0.1, 0.05, false, 3);
  const std::vector<Step> steps = online_steps(s.graph);
  ASSERT_EQ(steps.size(), 300u);
  IncrementalSolver inc;
  for (std::size_t k = 0; k < 250; ++k) solve_step(inc, steps[k]);
  ASSERT_FALSE(inc.check_exactness().interrupted);
  for (std::size_t k = 250; k < 260; ++k) solve_step(inc, steps[k]);
  const ExactnessReport warm = inc.check_exactness();
  const ExactnessReport cold = check_relaxation_exactness(inc.graph());
  EXPECT_EQ(warm.verdict, cold.verdict);
  EXPECT_EQ(warm.null_dimension, cold.null_dimension);
  ASSERT_EQ(warm.s_eigenvalues.size(), cold.s_eigenvalues.size());
  for (std::size_t i = static_cast<std::size_t>(cold.null_dimension); i < cold.s_eigenvalues.size(); ++i)
    EXPECT_NEAR(warm.s_eigenvalues[i], cold.s_eigenvalues[i], 1e-4 * cold.s_eigenvalues[i]) << i;
  int asked = 0;
  ASSERT_TRUE(inc.check_exactness([&] { return ++asked > 1; }).interrupted);  // after one iteration
  const ExactnessReport again = inc.check_exactness();
  EXPECT_EQ(again.s_iterations, 2);
  EXPECT_GT(cold.s_iterations, 2);
  for (std::size_t i = static_cast<std::size_t>(cold.null_dimension); i < cold.s_eigenvalues.size(); ++i)
    EXPECT_NEAR(again.s_eigenvalues[i], cold.s_eigenvalues[i], 1e-4 * cold.s_eigenvalues[i]) << i;
}

TEST(IncrementalSolver, AnExactnessCheckStopsWhenInterrupted) {
  // The noisy stream's first uncertified map (cplslamd stops the check once a
  // measurement is queued).
  const auto s = testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  IncrementalSolver inc;
  for (const Step& step : online_steps(s.graph)) {
    solve_step(inc, step);
    if (inc.has_solution() && !inc.solution().certificate.certified) break;
  }
  ASSERT_FALSE(inc.solution().certificate.certified);
  // Stopped in the refining solve, which is dropped.
  int asked = 0;
  const ExactnessReport in_refine = inc.check_exactness([&] { return ++asked > 0; });
  EXPECT_EQ(asked, 1);
  EXPECT_TRUE(in_refine.interrupted);
  EXPECT_EQ(in_refine.verdict, Exactness::kUndecided);
  EXPECT_EQ(in_refine.reason, "interrupted during the refining solve");
  EXPECT_FALSE(inc.is_refined());
  EXPECT_EQ(in_refine.solution.certificate.objective, inc.solution().certificate.objective);
  // Stopped in S's eigen-iteration, after the refine.
  inc.refine();
  asked = 0;
  const ExactnessReport stopped = inc.check_exactness([&] { return ++asked > 0; });
  EXPECT_EQ(asked, 1);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.verdict, Exactness::kUndecided);
  EXPECT_EQ(stopped.reason, "interrupted after 0 iterations of the smallest eigenvalues of S");
  EXPECT_TRUE(stopped.s_eigenvalues.empty());
  asked = 0;
  const ExactnessReport done = inc.check_exactness([&] { return ++asked < 0; });
  EXPECT_GE(asked, 1);
  EXPECT_FALSE(done.interrupted);
  EXPECT_EQ(done.verdict, Exactness::kNotExact) << done.reason;
}

TEST(IncrementalSolver, ARefineStopsWhenInterruptedAndLeavesTheSolverAsItWas) {
  // cplslamd stops a refine once a measurement is queued. Stopped at any of
  // its questions, the solver is as if it had never started: the same
  // solution, not refined, and what follows (a refine, more of the stream)
  // is what an uninterrupted twin computes. The map refined here is the
  // noisy stream's first uncertified one extended by the leaf poses after
  // it (trivially, so its matrices are of an older graph and the refine
  // grows them in place; it polishes twice, SolveHints::polish_rounded_too).
  const auto s = testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  const std::vector<Step> steps = online_steps(s.graph);
  std::size_t upto = 0;  // steps streamed before the refine: [0, upto)
  std::size_t first_uncertified = 0;
  {
    IncrementalSolver probe;
    while (upto < steps.size() && (solve_step(probe, steps[upto]) == nullptr || probe.solution().certificate.certified))
      ++upto;
    ASSERT_LT(upto, steps.size());
    first_uncertified = upto;
    while (++upto < steps.size() && solve_step(probe, steps[upto]) != nullptr && probe.solution().stats.trivial_extension) {
    }
  }
  ASSERT_GE(upto, first_uncertified + 2);  // at least one trivial extension
  const auto stream_to_refine = [&](IncrementalSolver& inc) {
    for (std::size_t k = 0; k < upto; ++k) solve_step(inc, steps[k]);
  };
  IncrementalSolver twin;
  stream_to_refine(twin);
  int questions = 0;
  const Solution& refined = twin.refine([&] { return ++questions < 0; });
  ASSERT_TRUE(twin.is_refined());
  ASSERT_GT(questions, 10);  // asked throughout, not once
  const Solution expected = refined;
  for (const int stop_at : {1, 2, questions / 2, questions}) {
    SCOPED_TRACE("stopped at question " + std::to_string(stop_at) + " of " + std::to_string(questions));
    IncrementalSolver inc;
    stream_to_refine(inc);
    const Solution* before = &inc.solution();
    const double f_before = before->certificate.objective;
    int asked = 0;
    const Solution& returned = inc.refine([&] { return ++asked >= stop_at; });
    EXPECT_EQ(asked, stop_at);
    EXPECT_FALSE(inc.is_refined());
    EXPECT_EQ(&returned, before);
    EXPECT_EQ(returned.certificate.objective, f_before);
    const Solution& again = inc.refine();
    EXPECT_TRUE(inc.is_refined());
    EXPECT_NEAR(again.certificate.objective, expected.certificate.objective, 1e-12 * expected.certificate.objective);
    EXPECT_EQ(again.stats.reordered, expected.stats.reordered);  // the kept matrices and order, kept
    EXPECT_EQ(again.stats.data_matrix_products, expected.stats.data_matrix_products);
    EXPECT_FALSE(again.certificate.certified);
    EXPECT_TRUE(again.stats.polished);
  }
  // The rest of the stream after an interrupted refine: the maps of a twin
  // that never refined.
  IncrementalSolver inc, plain;
  stream_to_refine(inc);
  stream_to_refine(plain);
  inc.refine([] { return true; });
  ASSERT_FALSE(inc.is_refined());
  for (std::size_t k = upto; k < steps.size(); ++k) {
    const Solution* a = solve_step(inc, steps[k]);
    const Solution* b = solve_step(plain, steps[k]);
    ASSERT_EQ(a == nullptr, b == nullptr);
    if (a == nullptr) continue;
    EXPECT_EQ(a->certificate.certified, b->certificate.certified) << "step " << k;
    EXPECT_NEAR(a->certificate.objective, b->certificate.objective, 1e-12 * b->certificate.objective) << "step " << k;
    EXPECT_EQ(a->stats.data_matrix_products, b->stats.data_matrix_products) << "step " << k;
  }
}

TEST(IncrementalSolver, ChecksExactnessOfMeasurementsNotSolvedYetBySolvingThemFirst) {
  IncrementalSolver inc;
  EXPECT_THROW(inc.check_exactness(), EmptyGraphError);
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  for (const auto& m : s.graph.pose_measurements()) inc.add(m);
  for (const auto& m : s.graph.landmark_measurements()) inc.add(m);
  const ExactnessReport r = inc.check_exactness();
  EXPECT_EQ(inc.num_unsolved(), 0u);
  EXPECT_EQ(r.solution.poses.size(), s.graph.num_poses());
  EXPECT_TRUE(r.solution.certificate.certified);
  EXPECT_EQ(r.verdict, Exactness::kExact) << r.reason;
  EXPECT_EQ(r.optimum_rank, 1);
}

TEST(IncrementalSolver, StreamingToleranceTightensAfterARefinementAndLoosensBack) {
  // A streaming tolerance this loose leaves the multipliers too inexact for
  // the first certificate on some loop closures: the next solve then stops
  // 5x tighter, and each solve passing at once loosens it 10% again.
  const auto s = testing::square_loops(12, 3, 0.1, 0.02, false, 3);
  SolverOptions options;
  options.streaming_grad_tol_rel = 0.5;
  IncrementalSolver inc(options);
  EXPECT_DOUBLE_EQ(inc.streaming_grad_tol_rel(), 0.5);
  int refined_first = 0, passed_after = 0;
  bool proved = false;
  for (const Step& step : online_steps(s.graph)) {
    const double before = inc.streaming_grad_tol_rel();
    const Solution* solved = solve_step(inc, step);
    if (solved == nullptr) continue;
    const Solution& sol = *solved;
    ASSERT_TRUE(sol.certificate.certified);
    const double after = inc.streaming_grad_tol_rel();
    if (sol.stats.trivial_extension || !proved) {
      EXPECT_DOUBLE_EQ(after, before);  // no streamed pass ran
    } else if (sol.stats.certificate_attempts > 1) {
      ASSERT_EQ(sol.stats.rank_escalations, 0);
      EXPECT_DOUBLE_EQ(after, 0.1);
      ++refined_first;
    } else {
      EXPECT_DOUBLE_EQ(after, std::min(0.5, 1.1 * before));
      if (before < 0.5) ++passed_after;
    }
    proved = proved || !sol.stats.trivial_extension;
  }
  EXPECT_GT(refined_first, 0);
  EXPECT_GT(passed_after, 0);
  const double tol = inc.streaming_grad_tol_rel();
  inc.refine();  // at grad_tol_rel: leaves the streaming tolerance alone
  EXPECT_DOUBLE_EQ(inc.streaming_grad_tol_rel(), tol);
  // Never tighter than grad_tol_rel.
  options.grad_tol_rel = 0.2;
  IncrementalSolver floored(options);
  int refined_floored = 0;
  for (const Step& step : online_steps(s.graph)) {
    const Solution* solved = solve_step(floored, step);
    if (solved == nullptr) continue;
    const Solution& sol = *solved;
    const double after = floored.streaming_grad_tol_rel();
    EXPECT_GE(after, 0.2);
    if (!sol.stats.trivial_extension && sol.stats.rank_escalations == 0 && sol.stats.certificate_attempts > 1) {
      EXPECT_DOUBLE_EQ(after, 0.2);  // 0.1 asked for, grad_tol_rel given
      ++refined_floored;
    }
  }
  EXPECT_GT(refined_floored, 0);
}

TEST(IncrementalSolver, InvalidMeasurementIsRejectedAndChangesNothing) {
  IncrementalSolver inc;
  inc.add(make_pose_measurement(0, 1, 1, 0, 0, {1, 0, 0, 1, 0, 1}));
  PoseMeasurement bad;
  bad.from = bad.to = 1;
  bad.kappa = bad.tau = 1;
  EXPECT_THROW(inc.add(bad), InvalidMeasurementError);
  EXPECT_EQ(inc.num_pending(), 0u);
  EXPECT_EQ(inc.graph().pose_measurements().size(), 1u);
  EXPECT_THROW(IncrementalSolver().solve(), EmptyGraphError);
}

TEST(IncrementalSolver, ASolveThatThrowsLeavesTheLastMapAndTheSolverUsable) {
  // Weights at both ends of the accepted range (1e21 apart, as in
  // Solver.WeightsTooFarApartAreATypedErrorNotADisconnectedGraph): once the
  // heavy loop closure is in, Lambda is singular in double precision and a
  // solve throws after the kept matrices were handed to it (and grown): they
  // are dropped. The last map stays, and the next solve rebuilds them from
  // the graph and says the same, instead of reading dropped ones or crashing.
  const auto s = testing::square_loops(20, 3, 0.05, 0.02, false, 5);
  IncrementalSolver inc;
  std::size_t e = 0, poses = 0;
  bool threw = false;
  for (PoseMeasurement m : s.graph.pose_measurements()) {
    m.kappa = m.tau = e++ == 45 ? kMaxWeight : kMinWeight;
    inc.add(m);
    try {
      poses = inc.solve().poses.size();
    } catch (const IllConditionedGraphError&) {
      threw = true;
      break;
    }
  }
  ASSERT_TRUE(threw) << "no solve of the stream found Lambda singular";
  EXPECT_GT(e, 45u);
  EXPECT_EQ(inc.solution().poses.size(), poses);  // the last map, as it was
  try {
    inc.solve();
    FAIL() << "the second solve of the same graph succeeded";
  } catch (const IllConditionedGraphError& err) {
    EXPECT_NE(std::string(err.what()).find("numerically singular"), std::string::npos) << err.what();
  }
}

TEST(IncrementalSolver, RankOneOdometryStartEscalatesAndStillCertifies) {
  // M3500c from odometry at r0 = 1 is a saddle the staircase must escape
  // (measured: one escalation to rank 2). Streamed in two batches: all but
  // the last 100 poses, then the rest (warm-started at the returned rank).
  const std::string path = std::string(CPLSLAM_DATASET_DIR) + "/M3500c.g2o";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const MeasurementGraph g = read_graph_file(path);
  SolverOptions o;
  o.r0 = 1;
  o.init = Initialization::kOdometry;
  IncrementalSolver inc(o);
  const auto steps = online_steps(g);
  int escalations = 0;
  const std::size_t split = steps.size() - 100;
  for (auto [begin, end] : {std::pair{std::size_t{0}, split}, std::pair{split, steps.size()}}) {
    for (std::size_t k = begin; k < end; ++k)
      for (const auto& m : steps[k].poses) inc.add(m);
    const Solution& sol = inc.solve();
    escalations += sol.stats.rank_escalations;
    EXPECT_TRUE(sol.certificate.certified) << "gap " << sol.certificate.relative_gap;
    // Each escalation follows a failed attempt at the certificate.
    EXPECT_GE(sol.stats.certificate_attempts, sol.stats.rank_escalations + 1);
  }
  EXPECT_GE(escalations, 1);
  EXPECT_NEAR(inc.solution().certificate.objective, 4574.412272, 1e-6 * 4574.412272);
}

}  // namespace
}  // namespace cplslam
