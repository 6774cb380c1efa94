// cplslamd in-process over memq:// (one LCM instance shared by the test and
// the daemon; memq messages never leave it).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/status_t.hpp>

#include "daemon/daemon.h"
#include "test_graph.h"
#include "message_log.h"
#include "test_messages.h"

namespace cplslam::daemon {
namespace {

using namespace std::chrono_literals;
using testing::circle_stream;
using testing::landmark_msg;
using testing::pose_msg;

// Maps and status messages; callbacks run on the daemon's receive thread.
struct Listener {
  testing::MessageLog<certified_map_t> maps;
  testing::MessageLog<status_t> statuses;
};

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::size_t count_containing(const std::vector<std::string>& lines, const std::string& s) {
  return static_cast<std::size_t>(std::count_if(
      lines.begin(), lines.end(), [&](const std::string& l) { return l.find(s) != std::string::npos; }));
}

class DaemonInProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(lcm_.good());
    lcm_.subscribe("CPLSLAM_MAP", &testing::MessageLog<certified_map_t>::on_message, &listener_.maps);
    lcm_.subscribe("CPLSLAM_STATUS", &testing::MessageLog<status_t>::on_message, &listener_.statuses);
    log_path_ = ::testing::TempDir() + "cplslamd_inprocess_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".jsonl";
    std::remove(log_path_.c_str());
    options_.log_path = log_path_;
    options_.status_period = 0.05;
  }
  void TearDown() override { std::remove(log_path_.c_str()); }

  // Dispatches what the daemon published after its receive thread stopped.
  void drain_after_stop() {
    while (lcm_.handleTimeout(50) > 0) {
    }
  }

  lcm::LCM lcm_{"memq://"};
  Listener listener_;
  DaemonOptions options_;
  std::string log_path_;
};

TEST_F(DaemonInProcess, EveryMeasurementAppearsAndBadMessagesAreCountedNotFatal) {
  const auto stream = circle_stream(/*source=*/1, /*n=*/24, /*num_landmarks=*/3);
  Daemon daemon(options_, &lcm_);
  daemon.start();

  std::int64_t sent = 0;
  std::int64_t last_sequence = -1;
  // Bad messages interleaved with good ones.
  const std::vector<std::uint8_t> garbage = {0xde, 0xad, 0xbe, 0xef, 1, 2, 3};
  lcm_.publish("CPLSLAM_POSE", garbage.data(), static_cast<unsigned>(garbage.size()));
  for (std::size_t i = 0; i < stream.poses.size(); ++i) {
    lcm_.publish("CPLSLAM_POSE", &stream.poses[i]);
    ++sent;
    last_sequence = std::max(last_sequence, stream.poses[i].sequence);
    if (i == 3) {
      auto self_loop = pose_msg(9, 1, 2, 2);
      lcm_.publish("CPLSLAM_POSE", &self_loop);
      auto nan = pose_msg(9, 2, 2, 3);
      nan.dx = std::numeric_limits<double>::quiet_NaN();
      lcm_.publish("CPLSLAM_POSE", &nan);
      lcm_.publish("CPLSLAM_POSE", &stream.poses[0]);  // duplicate (source, sequence)
    }
  }
  auto not_pd = landmark_msg(9, 3, 0, 500);
  not_pd.information[1] = 100;
  lcm_.publish("CPLSLAM_LANDMARK", &not_pd);
  // Landmark sightings as one batch.
  const auto batch = testing::batch_msg({}, stream.landmarks);
  lcm_.publish("CPLSLAM_BATCH", &batch);
  sent += static_cast<std::int64_t>(stream.landmarks.size());
  for (const auto& l : stream.landmarks) last_sequence = std::max(last_sequence, l.sequence);

  const std::size_t n_poses = stream.pose_ids.size();
  const std::size_t n_landmarks = stream.landmark_ids.size();
  ASSERT_TRUE(listener_.maps.wait(
      [&](const certified_map_t& m) {
        return static_cast<std::size_t>(m.num_poses) == n_poses &&
               static_cast<std::size_t>(m.num_landmarks) == n_landmarks &&
               m.num_measurements == sent;
      },
      60s))
      << "no map with every measurement";
  ASSERT_TRUE(listener_.statuses.wait(
      [&](const status_t& s) { return s.accepted == sent && s.rejected == 5; }, 10s));
  daemon.stop();
  drain_after_stop();

  const auto maps = listener_.maps.all();
  ASSERT_FALSE(maps.empty());
  const certified_map_t& last = maps.back();
  EXPECT_EQ(std::set<std::int64_t>(last.pose_ids.begin(), last.pose_ids.end()),
            std::set<std::int64_t>(stream.pose_ids.begin(), stream.pose_ids.end()));
  EXPECT_EQ(std::set<std::int64_t>(last.landmark_ids.begin(), last.landmark_ids.end()),
            std::set<std::int64_t>(stream.landmark_ids.begin(), stream.landmark_ids.end()));
  EXPECT_EQ(last.newest_source, 1);
  EXPECT_EQ(last.newest_sequence, last_sequence);
  EXPECT_TRUE(last.certified) << "objective " << last.objective << " gap " << last.relative_gap;
  EXPECT_GT(last.objective, 0);
  EXPECT_LE(last.lower_bound, last.objective * (1 + 1e-9));
  // Map sequence numbers increase by one.
  for (std::size_t i = 1; i < maps.size(); ++i) {
    EXPECT_GE(maps[i].map_sequence, maps[i - 1].map_sequence);
    EXPECT_LE(maps[i].map_sequence, maps[i - 1].map_sequence + 1);
  }
  // Every published map is certified on this easy problem.
  for (const auto& m : maps) EXPECT_TRUE(m.certified) << "map " << m.map_sequence;

  const StatsSnapshot s = daemon.stats();
  EXPECT_EQ(s.accepted, sent);
  EXPECT_EQ(s.rejected, 5);
  EXPECT_EQ(s.rejected_for(RejectReason::kUndecodable), 1);
  EXPECT_EQ(s.rejected_for(RejectReason::kSelfLoop), 1);
  EXPECT_EQ(s.rejected_for(RejectReason::kNonFinite), 1);
  EXPECT_EQ(s.rejected_for(RejectReason::kDuplicate), 1);
  EXPECT_EQ(s.rejected_for(RejectReason::kNotPositiveDefinite), 1);
  EXPECT_NE(s.last_rejection.find("positive definite"), std::string::npos) << s.last_rejection;
  EXPECT_EQ(s.pending, 0);

  const auto statuses = listener_.statuses.all();
  ASSERT_FALSE(statuses.empty());
  const status_t& st = statuses.back();  // the final heartbeat after stop
  EXPECT_EQ(st.accepted, sent);
  EXPECT_EQ(st.rejected_undecodable, 1);
  EXPECT_EQ(st.rejected_self_loop, 1);
  EXPECT_EQ(st.rejected_non_finite, 1);
  EXPECT_EQ(st.rejected_duplicate, 1);
  EXPECT_EQ(st.rejected_not_positive_definite, 1);
  EXPECT_EQ(st.num_poses, static_cast<std::int64_t>(n_poses));
  EXPECT_EQ(st.maps_certified + st.maps_uncertified, static_cast<std::int64_t>(maps.size()));
  EXPECT_EQ(st.queue_depth, 0);

  const auto lines = read_lines(log_path_);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_NE(lines.front().find("\"event\":\"start\""), std::string::npos);
  EXPECT_NE(lines.back().find("\"event\":\"stop\""), std::string::npos);
  EXPECT_EQ(count_containing(lines, "\"event\":\"rejected\""), 5u);
  EXPECT_EQ(count_containing(lines, "\"reason\":\"undecodable\""), 1u);
  EXPECT_EQ(count_containing(lines, "\"reason\":\"duplicate\""), 1u);
  // One update line per published map (plus updates that published nothing).
  const std::size_t published_updates =
      lines.size() - count_containing(lines, "\"map_seq\":-1") -
      count_containing(lines, "\"event\":\"rejected\"") - 2;
  EXPECT_EQ(published_updates, static_cast<std::size_t>(maps.back().map_sequence + 1));
}

TEST_F(DaemonInProcess, PendingMeasurementsAppearOnceConnected) {
  Daemon daemon(options_, &lcm_);
  daemon.start();
  // 0-1-2 known; 5-6 and a sighting from 4 wait until 2-3-4-5 arrives.
  const std::vector<pose_measurement_t> first = {pose_msg(1, 0, 0, 1), pose_msg(1, 1, 1, 2)};
  for (const auto& m : first) lcm_.publish("CPLSLAM_POSE", &m);
  ASSERT_TRUE(listener_.maps.wait([](const certified_map_t& m) { return m.num_poses == 3; }, 30s));

  const auto floating = pose_msg(1, 2, 5, 6, 1.0, 0.1, 0.05);
  lcm_.publish("CPLSLAM_POSE", &floating);
  const auto sighting = landmark_msg(1, 3, 4, 77, 0.5, 2.0);
  lcm_.publish("CPLSLAM_LANDMARK", &sighting);
  ASSERT_TRUE(listener_.statuses.wait([](const status_t& s) { return s.pending == 2; }, 10s));
  EXPECT_EQ(listener_.maps.all().back().num_poses, 3);

  const std::vector<pose_measurement_t> bridge = {pose_msg(1, 4, 2, 3, 1.0, 0.0, 0.1),
                                                  pose_msg(1, 5, 3, 4, 1.0, 0.0, 0.1),
                                                  pose_msg(1, 6, 4, 5, 1.0, 0.0, 0.1),
                                                  pose_msg(1, 7, 6, 0, -5.0, 0.5, -0.2)};
  for (const auto& m : bridge) lcm_.publish("CPLSLAM_POSE", &m);
  ASSERT_TRUE(listener_.maps.wait(
      [](const certified_map_t& m) { return m.num_poses == 7 && m.num_landmarks == 1; }, 30s));
  ASSERT_TRUE(listener_.statuses.wait([](const status_t& s) { return s.pending == 0; }, 10s));
  daemon.stop();
  const auto last = listener_.maps.all().back();
  EXPECT_EQ(std::set<std::int64_t>(last.pose_ids.begin(), last.pose_ids.end()),
            (std::set<std::int64_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(last.landmark_ids, std::vector<std::int64_t>{77});
  EXPECT_EQ(last.num_measurements, 8);
  EXPECT_EQ(daemon.stats().pending, 0);
}

TEST_F(DaemonInProcess, StopWithoutInputExitsCleanlyAndPublishesStatus) {
  Daemon daemon(options_, &lcm_);
  daemon.start();
  ASSERT_TRUE(listener_.statuses.wait([](const status_t& s) { return s.last_map_sequence == -1; }, 10s));
  daemon.stop();
  daemon.stop();  // idempotent
  drain_after_stop();
  EXPECT_TRUE(listener_.maps.all().empty());
  const auto lines = read_lines(log_path_);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines.back().find("\"event\":\"stop\""), std::string::npos);
}

TEST_F(DaemonInProcess, StopAppliesWhatIsQueuedAndPublishesTheLastMap) {
  const auto stream = circle_stream(3, 30, 0);
  options_.status_period = 0;  // no heartbeat thread
  Daemon daemon(options_, &lcm_);
  daemon.start();
  const auto batch = testing::batch_msg(stream.poses, {});
  lcm_.publish("CPLSLAM_BATCH", &batch);
  // Wait until the daemon has accepted it, then stop at once.
  for (int i = 0; i < 500 && daemon.stats().accepted < static_cast<std::int64_t>(stream.poses.size()); ++i) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(daemon.stats().accepted, static_cast<std::int64_t>(stream.poses.size()));
  daemon.stop();
  drain_after_stop();
  const auto maps = listener_.maps.all();
  ASSERT_FALSE(maps.empty());
  EXPECT_EQ(maps.back().num_poses, 30);
  EXPECT_EQ(maps.back().num_measurements, static_cast<std::int32_t>(stream.poses.size()));
  EXPECT_TRUE(listener_.statuses.all().size() == 1u);  // only the final one
}

TEST_F(DaemonInProcess, ReceivingGoesOnDuringASolveAndItsArrivalsCoalesce) {
  // A first update big enough that its solve outlasts 20 more arrivals
  // (3000 poses were solved before they were all accepted on a loaded machine).
  constexpr int kBig = 20000;
  const auto big = circle_stream(5, kBig, 0);
  Daemon daemon(options_, &lcm_);
  daemon.start();
  const auto batch = testing::batch_msg(big.poses, {});
  lcm_.publish("CPLSLAM_BATCH", &batch);
  const auto n_big = static_cast<std::int64_t>(big.poses.size());
  // updates counts an update once its measurements are added, before the solve.
  for (int i = 0; i < 3000 && daemon.stats().updates < 1; ++i) std::this_thread::sleep_for(1ms);
  ASSERT_EQ(daemon.stats().updates, 1);

  // While it solves: 20 more measurements (leaves off pose 0, another source).
  for (int k = 0; k < 20; ++k) {
    const auto m = pose_msg(6, k, 0, 100000 + k, 0.5, 0.1 * k, 0.01);
    lcm_.publish("CPLSLAM_POSE", &m);
  }
  for (int i = 0; i < 3000 && daemon.stats().accepted < n_big + 20; ++i) {
    std::this_thread::sleep_for(1ms);
  }
  const StatsSnapshot during = daemon.stats();
  EXPECT_EQ(during.accepted, n_big + 20);
  ASSERT_TRUE(listener_.maps.wait([](const certified_map_t& m) { return m.num_poses == kBig + 20; }, 120s));
  daemon.stop();
  if (during.maps_certified + during.maps_uncertified > 0) {
    GTEST_SKIP() << "the first solve ended before the 20 arrivals were accepted: inconclusive";
  }
  // They were accepted while the solver was busy, and all went into the next update.
  const auto maps = listener_.maps.all();
  ASSERT_GE(maps.size(), 2u);
  EXPECT_EQ(maps[0].num_poses, kBig);
  EXPECT_EQ(maps[1].num_poses, kBig + 20);
  EXPECT_EQ(maps[1].newest_source, 6);
  EXPECT_EQ(maps[1].newest_sequence, 19);
  const auto lines = read_lines(log_path_);
  EXPECT_EQ(count_containing(lines, "\"map_seq\":1,\"n_poses\":" + std::to_string(kBig + 20) + ","), 1u);
  EXPECT_EQ(count_containing(lines, "\"measurements\":20,"), 1u);
}

}  // namespace
}  // namespace cplslam::daemon
