// cplslamd --journal in-process over memq://: a restarted daemon rebuilds the
// graph from the journal, publishes the same map before taking input, and
// still rejects what it had accepted before the restart as duplicates; a
// journal holding records a restart cannot use is compacted to the kept set.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/certified_map_t.hpp>

#include "daemon/daemon.h"
#include "daemon/journal.h"
#include "test_graph.h"
#include "message_log.h"
#include "test_messages.h"

namespace cplslam::daemon {
namespace {

using namespace std::chrono_literals;

using MapListener = testing::MessageLog<certified_map_t>;

// memq:// keeps what a stopped daemon published last (its final map) until
// someone calls handle(): deliver it now, so that the next daemon's receive
// thread does not hand it to the listener as if it were the new daemon's.
void drain_stale_messages(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

TEST(JournalRestart, RebuildsTheSameMapAndKeepsDuplicatesOut) {
  const std::string dir = ::testing::TempDir() + "cplslamd_journal_restart";
  std::filesystem::remove_all(dir);
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  MapListener listener;
  lcm.subscribe("CPLSLAM_MAP", &MapListener::on_message, &listener);
  DaemonOptions options;
  options.status_period = 0;
  options.journal_dir = dir;
  const auto stream = testing::circle_stream(/*source=*/5, /*n=*/30, /*num_landmarks=*/3);
  const auto total = static_cast<std::int32_t>(stream.poses.size() + stream.landmarks.size());

  certified_map_t before;
  {
    Daemon daemon(options, &lcm);
    daemon.start();
    EXPECT_EQ(daemon.recovered(), 0);
    for (const auto& m : stream.poses) lcm.publish("CPLSLAM_POSE", &m);
    for (const auto& m : stream.landmarks) lcm.publish("CPLSLAM_LANDMARK", &m);
    ASSERT_TRUE(listener.wait([&](const certified_map_t& m) { return m.num_measurements == total; },
                              60s));
    daemon.stop();
    before = listener.last();
  }
  ASSERT_TRUE(before.certified);
  drain_stale_messages(lcm);
  listener.clear();

  // A half-written record at the end, as a crash would leave it.
  {
    const std::string rec = encode_record("torn", 4);
    std::ofstream out(dir + "/measurements.journal", std::ios::binary | std::ios::app);
    out.write(rec.data(), 6);
  }

  Daemon daemon(options, &lcm);
  daemon.start();
  EXPECT_EQ(daemon.recovered(), total);
  ASSERT_TRUE(listener.wait([&](const certified_map_t& m) { return m.num_measurements == total; },
                            30s))
      << "no map after recovery";
  const certified_map_t after = listener.last();
  EXPECT_EQ(after.map_sequence, 0);
  EXPECT_TRUE(after.certified);
  EXPECT_EQ(after.num_poses, before.num_poses);
  EXPECT_EQ(after.num_landmarks, before.num_landmarks);
  EXPECT_NEAR(after.objective, before.objective, 1e-9 * before.objective);

  // Everything again: all duplicates, no new measurement, no new map.
  for (const auto& m : stream.poses) lcm.publish("CPLSLAM_POSE", &m);
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (daemon.stats().rejected < static_cast<std::int64_t>(stream.poses.size()) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  daemon.stop();
  const StatsSnapshot s = daemon.stats();
  EXPECT_EQ(s.accepted, total);  // the recovered ones
  EXPECT_EQ(s.rejected_for(RejectReason::kDuplicate),
            static_cast<std::int64_t>(stream.poses.size()));
  EXPECT_EQ(s.num_measurements, total);
  std::filesystem::remove_all(dir);
}

std::string encoded(const pose_measurement_t& m) {
  const auto bytes = testing::encode(m);
  return std::string(bytes.begin(), bytes.end());
}
std::string encoded(const landmark_measurement_t& m) {
  const auto bytes = testing::encode(m);
  return std::string(bytes.begin(), bytes.end());
}

int count_events(const std::string& log, const std::string& event) {
  std::ifstream in(log);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find("\"event\":\"" + event + "\"") != std::string::npos) ++n;
  }
  return n;
}

// A journal (as an older version or a bug could leave it) with a repeated
// record and one that no longer validates: the restart skips both, compacts
// the journal to the kept set, and the next restart rebuilds the identical
// map from it without skipping or compacting anything.
TEST(JournalRestart, CompactsToTheKeptSetAndRestartsIdentically) {
  const std::string dir = ::testing::TempDir() + "cplslamd_journal_compaction";
  std::filesystem::remove_all(dir);
  const auto stream = testing::circle_stream(/*source=*/6, /*n=*/30, /*num_landmarks=*/3);
  const auto total = static_cast<std::int32_t>(stream.poses.size() + stream.landmarks.size());
  std::vector<std::string> kept;
  for (const auto& m : stream.poses) kept.push_back(encoded(m));
  for (const auto& m : stream.landmarks) kept.push_back(encoded(m));
  {
    std::vector<std::string> records = kept;
    records.insert(records.begin() + 5, kept[2]);                      // a duplicate key
    records.push_back(encoded(testing::pose_msg(6, 9999, 3, 3)));      // a self-loop
    Journal j(dir);
    j.append(records);
    j.sync();
  }
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  MapListener listener;
  lcm.subscribe("CPLSLAM_MAP", &MapListener::on_message, &listener);
  DaemonOptions options;
  options.status_period = 0;
  options.journal_dir = dir;
  options.log_path = dir + "/cplslamd.jsonl";
  auto complete = [&](const certified_map_t& m) { return m.num_measurements == total; };

  certified_map_t first;
  {
    Daemon daemon(options, &lcm);
    daemon.start();
    EXPECT_EQ(daemon.recovered(), total);
    ASSERT_TRUE(listener.wait(complete, 30s));
    first = listener.last();
    daemon.stop();
    EXPECT_EQ(daemon.stats().rejected, 2);
  }
  EXPECT_EQ(count_events(options.log_path, "journal_compaction"), 1);
  EXPECT_EQ(Journal(dir).recovered(), kept);  // exactly the kept set, in order
  drain_stale_messages(lcm);
  listener.clear();

  Daemon daemon(options, &lcm);
  daemon.start();
  EXPECT_EQ(daemon.recovered(), total);
  ASSERT_TRUE(listener.wait(complete, 30s));
  const certified_map_t second = listener.last();
  daemon.stop();
  EXPECT_EQ(daemon.stats().rejected, 0);
  EXPECT_EQ(count_events(options.log_path, "journal_compaction"), 1);  // nothing more to drop
  EXPECT_TRUE(second.certified);
  EXPECT_EQ(second.pose_ids, first.pose_ids);
  EXPECT_EQ(second.landmark_ids, first.landmark_ids);
  EXPECT_NEAR(second.objective, first.objective, 1e-12 * first.objective);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cplslam::daemon
