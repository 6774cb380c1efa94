// Loss detection over memq://: the daemon reports missing sequence numbers
// per source in status_t and gap_report_t, and the report clears once the
// sender resends them.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/gap_report_t.hpp>
#include <cplslam/status_t.hpp>

#include "daemon/daemon.h"
#include "test_messages.h"

namespace cplslam::daemon {
namespace {

using namespace std::chrono_literals;

class GapListener {
 public:
  void on_gaps(const lcm::ReceiveBuffer*, const std::string&, const gap_report_t* g) {
    std::lock_guard<std::mutex> lock(mutex_);
    gaps_ = *g;
    have_gaps_ = true;
    changed_.notify_all();
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const status_t* s) {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = *s;
    changed_.notify_all();
  }
  bool wait(const std::function<bool(const gap_report_t&, const status_t&)>& pred,
            std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return have_gaps_ && pred(gaps_, status_); });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  bool have_gaps_ = false;
  gap_report_t gaps_;
  status_t status_;
};

TEST(GapReport, MissingSequencesAreReportedUntilResent) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  GapListener listener;
  lcm.subscribe("CPLSLAM_GAPS", &GapListener::on_gaps, &listener);
  lcm.subscribe("CPLSLAM_STATUS", &GapListener::on_status, &listener);
  DaemonOptions options;
  options.status_period = 0.05;
  Daemon daemon(options, &lcm);
  daemon.start();

  // Source 4 sends sequences 0..9 but 3, 4 and 7 are "lost"; 8 is bad (a
  // self-loop): received, so not missing.
  for (std::int64_t s = 0; s < 10; ++s) {
    if (s == 3 || s == 4 || s == 7) continue;
    auto m = s == 8 ? testing::pose_msg(4, s, 8, 8) : testing::pose_msg(4, s, s, s + 1);
    lcm.publish("CPLSLAM_POSE", &m);
  }
  ASSERT_TRUE(listener.wait(
      [](const gap_report_t& g, const status_t& st) {
        return g.num_sources == 1 && g.highest[0] == 9 && g.num_ranges == 2 &&
               st.missing == 3 && st.sources == 1;
      },
      10s));
  listener.wait(
      [](const gap_report_t& g, const status_t&) {
        EXPECT_EQ(g.source[0], 4);
        EXPECT_EQ(g.lowest[0], 0);
        EXPECT_EQ(g.missing[0], 3);
        EXPECT_EQ(g.range_source[0], 4);
        EXPECT_EQ(g.range_first[0], 3);
        EXPECT_EQ(g.range_last[0], 4);
        EXPECT_EQ(g.range_first[1], 7);
        EXPECT_EQ(g.range_last[1], 7);
        EXPECT_FALSE(g.truncated);
        return true;
      },
      1s);

  // The sender resends the missing ones (and a duplicate, ignored).
  for (std::int64_t s : {3, 4, 7, 2}) {
    auto m = testing::pose_msg(4, s, s, s + 1);
    lcm.publish("CPLSLAM_POSE", &m);
  }
  EXPECT_TRUE(listener.wait(
      [](const gap_report_t& g, const status_t& st) {
        return g.num_sources == 1 && g.num_ranges == 0 && g.missing[0] == 0 && st.missing == 0;
      },
      10s));
  daemon.stop();
  const StatsSnapshot s = daemon.stats();
  EXPECT_EQ(s.accepted, 9);
  EXPECT_EQ(s.rejected_for(RejectReason::kSelfLoop), 1);
  EXPECT_EQ(s.rejected_for(RejectReason::kDuplicate), 1);
}

}  // namespace
}  // namespace cplslam::daemon
