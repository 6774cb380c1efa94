#include "daemon/solver_worker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "../../core/test_graphs.h"
#include "daemon/message_validator.h"
#include "test_graph.h"
#include "test_messages.h"

namespace cplslam::daemon {
namespace {

using testing::landmark_msg;
using testing::pose_msg;

// Update log lines whose prepare_ms is > 0 (solves that started from a
// re-ordering done while idle).
int updates_with_prepare_time(const std::string& log) {
  int n = 0;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("\"prepare_ms\":");
    if (at != std::string::npos && std::stod(line.substr(at + 13)) > 0) ++n;
  }
  return n;
}

class SolverWorkerTest : public ::testing::Test {
 protected:
  template <typename Msg>
  MeasurementRecord record(const Msg& m) {
    auto r = validator_.validate(m, Clock::now());
    EXPECT_TRUE(std::holds_alternative<MeasurementRecord>(r));
    return std::get<MeasurementRecord>(r);
  }

  // A pose-by-pose lock-step stream through run() where every fill growth
  // makes a re-ordering due, done while idle in `mode`.
  void stream_with_idle_prepares(SolverWorker::PrepareMode mode);

  // Updates worker_ with `steps` one at a time up to the first map that is
  // not certified; returns the index of the next step (one is left).
  template <typename Steps>
  std::size_t update_to_first_uncertified_map(const Steps& steps) {
    std::size_t step = 0;
    while (step < steps.size() && (maps_.empty() || maps_.back().certified)) {
      std::vector<MeasurementRecord> records;
      for (const auto& m : steps[step++]) records.push_back(record(m));
      worker_.update(records);
    }
    EXPECT_FALSE(maps_.empty() || maps_.back().certified) << "the stream has no uncertified map";
    EXPECT_LT(step, steps.size());
    return step;
  }

  MessageValidator validator_;
  MeasurementQueue queue_;
  DaemonStats stats_;
  std::ostringstream log_text_;
  UpdateLog log_{&log_text_};
  std::vector<certified_map_t> maps_;
  SolverWorker worker_{SolverOptions{}, queue_, stats_, log_,
                       [this](const certified_map_t& m) { maps_.push_back(m); }};
};

TEST_F(SolverWorkerTest, OneMapPerCoalescedUpdateWithNewestIncluded) {
  const auto stream = testing::circle_stream(4, 12, 1);
  std::vector<MeasurementRecord> all;
  for (const auto& p : stream.poses) all.push_back(record(p));
  for (const auto& l : stream.landmarks) all.push_back(record(l));

  std::vector<MeasurementRecord> first(all.begin(), all.begin() + 5);
  std::vector<MeasurementRecord> rest(all.begin() + 5, all.end());
  EXPECT_TRUE(worker_.update(first));
  ASSERT_EQ(maps_.size(), 1u);
  EXPECT_EQ(maps_[0].map_sequence, 0);
  EXPECT_EQ(maps_[0].newest_sequence, first.back().sequence);
  EXPECT_EQ(maps_[0].newest_utime, first.back().utime);
  EXPECT_EQ(maps_[0].num_measurements, 5);

  EXPECT_TRUE(worker_.update(rest));
  ASSERT_EQ(maps_.size(), 2u);
  EXPECT_EQ(maps_[1].map_sequence, 1);
  EXPECT_EQ(maps_[1].num_poses, 12);
  EXPECT_EQ(maps_[1].num_landmarks, 1);
  EXPECT_EQ(maps_[1].num_measurements, static_cast<std::int32_t>(all.size()));
  EXPECT_EQ(maps_[1].newest_sequence, all.back().sequence);
  EXPECT_TRUE(maps_[1].certified);
  EXPECT_GE(maps_[1].solve_us, maps_[1].certify_us);

  // Nothing new: no map, an update line with map_seq -1.
  EXPECT_FALSE(worker_.update({}));
  EXPECT_EQ(maps_.size(), 2u);
  EXPECT_NE(log_text_.str().find("\"map_seq\":-1"), std::string::npos);
  const auto s = stats_.snapshot();
  EXPECT_EQ(s.maps_certified + s.maps_uncertified, 2);
  EXPECT_EQ(s.last_map_sequence, 1);
  EXPECT_EQ(s.num_poses, 12);
}

TEST_F(SolverWorkerTest, PendingOnlyUpdatePublishesNothingUntilConnected) {
  // A landmark sighting before any pose: waits, no map.
  EXPECT_FALSE(worker_.update({record(landmark_msg(1, 0, 1, 9))}));
  EXPECT_TRUE(maps_.empty());
  EXPECT_EQ(stats_.snapshot().pending, 1);
  // The pose appears: both are in the map, the sighting's arrival counts as oldest.
  EXPECT_TRUE(worker_.update({record(pose_msg(1, 1, 0, 1))}));
  ASSERT_EQ(maps_.size(), 1u);
  EXPECT_EQ(maps_[0].num_poses, 2);
  EXPECT_EQ(maps_[0].num_landmarks, 1);
  EXPECT_EQ(maps_[0].newest_sequence, 1);
  EXPECT_EQ(stats_.snapshot().pending, 0);
  EXPECT_NE(log_text_.str().find("\"included\":2"), std::string::npos) << log_text_.str();
}

TEST_F(SolverWorkerTest, RunDrainsTheQueueAndRepublishesTheLastMapOnClose) {
  queue_.push(record(pose_msg(1, 0, 0, 1)));
  queue_.push(record(pose_msg(1, 1, 1, 2)));
  queue_.close();
  worker_.run();
  // The final drain published it (the first solve is at the batch tolerance:
  // refined already): no duplicate.
  ASSERT_EQ(maps_.size(), 1u);
  EXPECT_EQ(maps_[0].num_poses, 3);
  EXPECT_TRUE(maps_[0].refined);

  // A streamed (not refined) last map is refined at shutdown: published once
  // more, next sequence, same measurements.
  const auto stream = testing::circle_stream(3, 16, 0);
  MeasurementQueue queue;
  std::vector<certified_map_t> maps;
  SolverWorker streamed(SolverOptions{}, queue, stats_, log_, [&](const certified_map_t& m) { maps.push_back(m); });
  std::vector<MeasurementRecord> first, rest;
  for (std::size_t k = 0; k < stream.poses.size(); ++k) (k < 6 ? first : rest).push_back(record(stream.poses[k]));
  ASSERT_TRUE(streamed.update(first));
  for (auto& r : rest) queue.push(std::move(r));
  queue.close();
  streamed.run();
  ASSERT_EQ(maps.size(), 3u);
  EXPECT_FALSE(maps[1].refined);  // warm from a certified map: the streaming tolerance
  EXPECT_TRUE(maps[2].refined);
  EXPECT_EQ(maps[2].map_sequence, 2);
  EXPECT_EQ(maps[2].num_measurements, maps[1].num_measurements);
  EXPECT_EQ(maps[2].newest_sequence, maps[1].newest_sequence);
  EXPECT_NE(log_text_.str().find("\"refined\":true"), std::string::npos);

  MeasurementQueue idle;
  idle.close();
  std::vector<certified_map_t> out;
  SolverWorker w(SolverOptions{}, idle, stats_, log_, [&](const certified_map_t& m) { out.push_back(m); });
  w.run();
  EXPECT_TRUE(out.empty());  // no map ever: nothing to republish
}

TEST_F(SolverWorkerTest, RefinePublishesTheBatchAccurateMapOnceAndOnlyWhenSolved) {
  EXPECT_FALSE(worker_.refine());  // nothing solved yet
  const auto stream = testing::circle_stream(3, 16, 2);  // loop closures: real solves
  std::vector<MeasurementRecord> all;
  for (const auto& p : stream.poses) all.push_back(record(p));
  for (const auto& l : stream.landmarks) all.push_back(record(l));
  const std::vector<MeasurementRecord> first(all.begin(), all.begin() + 6);
  const std::vector<MeasurementRecord> rest(all.begin() + 6, all.end());
  ASSERT_TRUE(worker_.update(first));
  EXPECT_TRUE(maps_[0].refined);   // the first solve: batch tolerance
  EXPECT_FALSE(worker_.refine());  // nothing to do
  ASSERT_TRUE(worker_.update(rest));
  ASSERT_EQ(maps_.size(), 2u);
  EXPECT_FALSE(maps_[1].refined);  // streamed
  ASSERT_TRUE(worker_.refine());
  ASSERT_EQ(maps_.size(), 3u);
  const certified_map_t& r = maps_[2];
  EXPECT_TRUE(r.refined);
  EXPECT_TRUE(r.certified);
  EXPECT_EQ(r.map_sequence, 2);
  EXPECT_EQ(r.num_measurements, maps_[1].num_measurements);
  EXPECT_EQ(r.newest_sequence, maps_[1].newest_sequence);
  EXPECT_EQ(r.newest_utime, maps_[1].newest_utime);
  const Solution batch = solve(worker_.solver().graph());
  EXPECT_NEAR(r.objective, batch.certificate.objective, 1e-8 * batch.certificate.objective);
  EXPECT_LE(std::abs(maps_[1].objective - batch.certificate.objective),
            maps_[1].relative_gap * maps_[1].objective + 1e-12);
  EXPECT_FALSE(worker_.refine());  // refined already
  EXPECT_EQ(maps_.size(), 3u);
  EXPECT_EQ(stats_.snapshot().last_map_sequence, 2);
}

// The measurements of `g` (poses in visiting order) as pose_measurement_t
// messages, grouped by step: step k carries those whose newest pose is k.
std::vector<std::vector<pose_measurement_t>> online_messages(const MeasurementGraph& g) {
  std::vector<std::vector<pose_measurement_t>> steps(g.num_poses());
  std::int64_t sequence = 0;
  for (const PoseMeasurement& m : g.pose_measurements()) {
    pose_measurement_t msg = pose_msg(1, sequence++, m.from, m.to, m.dx, m.dy, m.dtheta);
    // information diag(tau, tau, kappa / 2) gives back (kappa, tau)
    const double info[6] = {m.tau, 0, 0, m.tau, 0, m.kappa / 2};
    std::copy(info, info + 6, msg.information);
    steps[std::max(*g.pose_index(m.from), *g.pose_index(m.to))].push_back(msg);
  }
  return steps;
}

TEST_F(SolverWorkerTest, ARefinedMapThatIsNotCertifiedSaysWhetherTheRelaxationIsExact) {
  // The core tests' noisy stream (UncertifiedPrefixesOfANoisyStreamAreShownNotExact):
  // its first uncertified map, refined, is published as NOT_EXACT, with
  // the verdict's reason in the log; without the check, NOT_CHECKED.
  const auto s = cplslam::testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  const auto steps = online_messages(s.graph);
  for (const bool check : {true, false}) {
    SCOPED_TRACE(check ? "checked" : "not checked");
    std::ostringstream text;
    UpdateLog log(&text);
    std::vector<certified_map_t> maps;
    MessageValidator validator;
    SolverWorker w(SolverOptions{}, queue_, stats_, log, [&](const certified_map_t& m) { maps.push_back(m); });
    w.set_check_exactness(check);
    std::size_t step = 0;
    while (step < steps.size() && (maps.empty() || maps.back().certified)) {
      std::vector<MeasurementRecord> records;
      for (const auto& m : steps[step++])
        records.push_back(std::get<MeasurementRecord>(validator.validate(m, Clock::now())));
      w.update(records);
    }
    ASSERT_FALSE(maps.empty());
    ASSERT_FALSE(maps.back().certified) << "the stream has no uncertified map";
    for (std::size_t i = 0; i + 1 < maps.size(); ++i)
      EXPECT_EQ(maps[i].relaxation_exactness, +certified_map_t::EXACTNESS_EXACT);  // certified
    EXPECT_FALSE(maps.back().refined);
    EXPECT_EQ(maps.back().relaxation_exactness, +certified_map_t::EXACTNESS_NOT_CHECKED);  // streamed
    const std::size_t published = maps.size();
    const std::int64_t not_exact_before = stats_.snapshot().maps_not_exact;
    ASSERT_TRUE(w.refine());
    ASSERT_EQ(maps.size(), published + 1);
    // (status_t.maps_not_exact counts it: one more only with the check)
    EXPECT_EQ(stats_.snapshot().maps_not_exact, not_exact_before + (check ? 1 : 0));
    const certified_map_t& refined = maps.back();
    EXPECT_TRUE(refined.refined);
    ASSERT_FALSE(refined.certified);
    const std::string last_line = text.str().substr(text.str().rfind("{\"event\""));
    if (check) {
      EXPECT_EQ(refined.relaxation_exactness, +certified_map_t::EXACTNESS_NOT_EXACT);
      EXPECT_NE(last_line.find("\"exactness\":\"not exact\",\"exactness_reason\":\"the optimum of (SDP) is "
                               "unique and has rank 2"),
                std::string::npos)
          << last_line;
      EXPECT_NE(last_line.find("\"exactness_ms\":"), std::string::npos);
    } else {
      EXPECT_EQ(refined.relaxation_exactness, +certified_map_t::EXACTNESS_NOT_CHECKED);
      EXPECT_EQ(last_line.find("exactness"), std::string::npos) << last_line;
    }
  }
}

TEST_F(SolverWorkerTest, ARefineGivesWayToAQueuedMeasurement) {
  // The noisy stream's first uncertified map, with a measurement queued when
  // its refinement starts: the refine's solve stops at once, nothing is
  // published, the log says so, and the measurement's update then goes on
  // from the map as it was; the next pause refines.
  const auto s = cplslam::testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  const auto steps = online_messages(s.graph);
  const std::size_t step = update_to_first_uncertified_map(steps);
  ASSERT_FALSE(HasFailure());
  const std::size_t published = maps_.size();
  queue_.push(record(steps[step].front()));
  EXPECT_FALSE(worker_.refine());
  EXPECT_EQ(maps_.size(), published);
  const std::string last_line = log_text_.str().substr(log_text_.str().rfind("{\"event\""));
  EXPECT_NE(last_line.find("\"event\":\"refine_interrupted\""), std::string::npos) << last_line;
  EXPECT_NE(last_line.find(" ms: a measurement is queued\""), std::string::npos) << last_line;
  ASSERT_EQ(queue_.size(), 1u);  // still there for the next update
  EXPECT_EQ(stats_.snapshot().refines_interrupted, 1);  // status_t.refines_interrupted
  ASSERT_TRUE(worker_.update(queue_.take_all(std::chrono::milliseconds(0), std::chrono::microseconds(0))));
  EXPECT_EQ(maps_.size(), published + 1);
  EXPECT_FALSE(maps_.back().refined);
  ASSERT_TRUE(worker_.refine());
  EXPECT_TRUE(maps_.back().refined);
  EXPECT_EQ(maps_.size(), published + 2);
}

TEST_F(SolverWorkerTest, AnExactnessCheckGivesWayToAQueuedMeasurement) {
  // As above, but the measurement is queued once the refine's solve is done:
  // the check stops before its first iteration, the refined map is
  // published NOT_CHECKED, and the log says "interrupted".
  const auto s = cplslam::testing::square_loops(12, 4, 0.3, 0.6, false, 6);
  const auto steps = online_messages(s.graph);
  const std::size_t step = update_to_first_uncertified_map(steps);
  ASSERT_FALSE(HasFailure());
  worker_.set_before_exactness_check([&] { queue_.push(record(steps[step].front())); });
  ASSERT_TRUE(worker_.refine());
  const certified_map_t& refined = maps_.back();
  EXPECT_TRUE(refined.refined);
  EXPECT_EQ(refined.relaxation_exactness, +certified_map_t::EXACTNESS_NOT_CHECKED);
  const std::string last_line = log_text_.str().substr(log_text_.str().rfind("{\"event\""));
  EXPECT_NE(last_line.find("\"exactness\":\"interrupted\",\"exactness_reason\":\"interrupted after 0 iterations"),
            std::string::npos)
      << last_line;
  EXPECT_EQ(queue_.size(), 1u);  // still there for the next update
}

TEST_F(SolverWorkerTest, RunRefinesWhenTheStreamPauses) {
  MeasurementQueue queue;
  std::mutex mutex;
  std::vector<certified_map_t> out;
  SolverWorker w(SolverOptions{}, queue, stats_, log_, [&](const certified_map_t& m) {
    std::lock_guard<std::mutex> lock(mutex);
    out.push_back(m);
  });
  w.set_refine_idle(0.02);
  const auto stream = testing::circle_stream(3, 16, 2);
  std::vector<MeasurementRecord> first;
  for (std::size_t k = 0; k < 6; ++k) first.push_back(record(stream.poses[k]));
  ASSERT_TRUE(w.update(first));  // the first solve (refined: batch tolerance)
  for (std::size_t k = 6; k < stream.poses.size(); ++k) queue.push(record(stream.poses[k]));
  std::thread t([&] { w.run(); });
  auto refined_count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return std::count_if(out.begin(), out.end(), [](const certified_map_t& m) { return m.refined; });
  };
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (refined_count() < 2 && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  queue.close();
  t.join();
  // Map 0 (first solve), map 1 (the rest, streamed), map 2 (its refinement
  // during the pause); the shutdown had nothing left to refine and
  // republished map 2.
  ASSERT_GE(out.size(), 3u);
  EXPECT_FALSE(out[1].refined);
  EXPECT_TRUE(out[2].refined);
  EXPECT_EQ(out[2].map_sequence, 2);
  std::set<std::int64_t> refined_maps;
  for (const auto& m : out)
    if (m.refined) refined_maps.insert(m.map_sequence);
  EXPECT_EQ(refined_maps, (std::set<std::int64_t>{0, 2}));
  EXPECT_EQ(out.back().map_sequence, 2);
  EXPECT_EQ(out.back().num_poses, 16);
}

}  // namespace
void SolverWorkerTest::stream_with_idle_prepares(SolverWorker::PrepareMode mode) {
  // Every growth of the fill makes a re-ordering due (reorder_fill_growth ~ 0):
  // run() starts it on another thread once the queue is empty after a map,
  // and the update that starts from it reports its time as prepare_ms.
  SolverOptions options;
  options.reorder_fill_growth = 1e-12;
  MeasurementQueue queue;
  std::mutex mutex;
  std::vector<certified_map_t> out;
  SolverWorker w(options, queue, stats_, log_, [&](const certified_map_t& m) {
    std::lock_guard<std::mutex> lock(mutex);
    out.push_back(m);
  });
  w.set_prepare_mode(mode);
  std::thread t([&] { w.run(); });
  const auto stream = testing::circle_stream(5, 30, 0);
  for (const auto& p : stream.poses) {  // lock-step: the next one after the map that has this one
    const MeasurementRecord r = record(p);
    queue.push(r);
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    auto included = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      return !out.empty() && out.back().newest_sequence >= r.sequence;
    };
    while (!included() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::microseconds(200));
    ASSERT_TRUE(included()) << "no map for sequence " << r.sequence;
    // The idle moment the background re-ordering runs in (any solve after
    // it is ready starts from it).
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  queue.close();
  t.join();
  const int prepared = updates_with_prepare_time(log_text_.str());
  // On its own thread (SCHED_IDLE) the re-ordering may not get a core
  // during the pauses when other tests load the machine: only the idle mode
  // must have used one (IncrementalSolver's tests check the adoption itself).
  if (mode == SolverWorker::PrepareMode::kIdle) {
    EXPECT_GE(prepared, 1) << log_text_.str();
  }
  for (const auto& m : out) EXPECT_TRUE(m.certified) << "map " << m.map_sequence;
  EXPECT_EQ(out.back().num_poses, 30);
}

TEST_F(SolverWorkerTest, RunPreparesTheNextSolveWhileIdleAndLogsItsTime) {
  stream_with_idle_prepares(SolverWorker::PrepareMode::kIdle);
}

TEST_F(SolverWorkerTest, RunPreparesInTheBackgroundWithPrepareModeBackground) {
  // The same stream with the re-ordering on another thread: solves take it
  // when it is ready and never wait for it; every map is still certified.
  stream_with_idle_prepares(SolverWorker::PrepareMode::kBackground);
  EXPECT_EQ(log_text_.str().find("prepare_error"), std::string::npos);
}

}  // namespace cplslam::daemon
