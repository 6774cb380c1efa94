#include "daemon/solver_worker.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "daemon/message_validator.h"
#include "test_graph.h"
#include "test_messages.h"

namespace cplslam::daemon {
namespace {

using testing::landmark_msg;
using testing::pose_msg;

class SolverWorkerTest : public ::testing::Test {
 protected:
  template <typename Msg>
  MeasurementRecord record(const Msg& m) {
    auto r = validator_.validate(m, Clock::now());
    EXPECT_TRUE(std::holds_alternative<MeasurementRecord>(r));
    return std::get<MeasurementRecord>(r);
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
  ASSERT_EQ(maps_.size(), 1u);  // the final drain published it: no duplicate
  EXPECT_EQ(maps_[0].num_poses, 3);

  MeasurementQueue idle;
  idle.close();
  std::vector<certified_map_t> out;
  SolverWorker w(SolverOptions{}, idle, stats_, log_, [&](const certified_map_t& m) { out.push_back(m); });
  w.run();
  EXPECT_TRUE(out.empty());  // no map ever: nothing to republish
}

}  // namespace
}  // namespace cplslam::daemon
