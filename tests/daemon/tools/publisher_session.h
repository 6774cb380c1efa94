// What the two test publishers (test_publisher.cpp, stream_publisher.cpp)
// share: one LCM instance subscribed to cplslamd's map, status and gap
// channels, one deadline, waiting for the heartbeat, the paced send, and
// the command-line flags they both take.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/gap_report_t.hpp>
#include <cplslam/status_t.hpp>

namespace cplslam::daemon::testing {

// The latest of each message cplslamd sends back, with counts.
struct Received {
  bool have_status = false;
  status_t status;
  bool have_map = false;
  certified_map_t map;
  int maps = 0;
  int uncertified = 0;
  bool have_gaps = false;
  gap_report_t gaps;
  int gap_reports = 0;
};

class PublisherSession {
 public:
  using Clock = std::chrono::steady_clock;

  // `who` prefixes error messages; the deadline is `timeout_s` from now.
  PublisherSession(const std::string& url, double timeout_s, std::string who)
      : lcm_(url), who_(std::move(who)),
        deadline_(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(timeout_s))) {
    if (!lcm_.good()) {
      std::cerr << who_ << ": cannot initialise LCM with '" << url << "'\n";
      return;
    }
    lcm_.subscribe("CPLSLAM_MAP", &PublisherSession::on_map, this);
    lcm_.subscribe("CPLSLAM_STATUS", &PublisherSession::on_status, this);
    lcm_.subscribe("CPLSLAM_GAPS", &PublisherSession::on_gaps, this);
  }
  PublisherSession(const PublisherSession&) = delete;
  PublisherSession& operator=(const PublisherSession&) = delete;

  bool good() { return lcm_.good(); }
  lcm::LCM& lcm() { return lcm_; }
  const std::string& who() const { return who_; }

  // Handles incoming messages until done(received) (called under the lock)
  // holds or the deadline passes; returns done() at the end.
  template <typename Pred>
  bool pump_until(Pred done) {
    while (Clock::now() < deadline_) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (done(static_cast<const Received&>(rx_))) return true;
      }
      lcm_.handleTimeout(20);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    return done(static_cast<const Received&>(rx_));
  }

  // Waits for cplslamd's first status_t (it is listening once it sends one).
  bool wait_for_heartbeat() {
    if (pump_until([](const Received& r) { return r.have_status; })) return true;
    std::cerr << who_ << ": no status_t heartbeat from cplslamd\n";
    return false;
  }

  // Publishes, handles what has arrived, then sleeps `pace_us` (keeps socket
  // buffers comfortable and lets the daemon coalesce; 0: back to back).
  template <typename Msg>
  void send(const std::string& channel, const Msg& msg, long pace_us) {
    lcm_.publish(channel, &msg);
    lcm_.handleTimeout(0);
    if (pace_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(pace_us));
  }

  // A copy of what has been received so far.
  Received received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return rx_;
  }

 private:
  void on_map(const lcm::ReceiveBuffer*, const std::string&, const certified_map_t* m) {
    std::lock_guard<std::mutex> lock(mutex_);
    rx_.map = *m;
    rx_.have_map = true;
    ++rx_.maps;
    if (!m->certified) ++rx_.uncertified;
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const status_t* s) {
    std::lock_guard<std::mutex> lock(mutex_);
    rx_.status = *s;
    rx_.have_status = true;
  }
  void on_gaps(const lcm::ReceiveBuffer*, const std::string&, const gap_report_t* g) {
    std::lock_guard<std::mutex> lock(mutex_);
    rx_.gaps = *g;
    rx_.have_gaps = true;
    ++rx_.gap_reports;
  }

  lcm::LCM lcm_;
  std::string who_;
  Clock::time_point deadline_;
  std::mutex mutex_;
  Received rx_;
};

// --lcm-url URL, --poses N (at least 6), --landmarks K, --timeout SECONDS;
// `extra(flag, value)` takes the publisher's own flags (value() reads the
// next argument) and returns false for an unknown one. On a bad command line
// prints `usage` and exits with status 2.
struct PublisherArgs {
  std::string url;
  int poses;
  int landmarks;
  double timeout_s = 60;
};
using ExtraFlag = std::function<bool(const std::string& flag, const std::function<std::string()>& value)>;

inline PublisherArgs parse_publisher_args(int argc, char** argv, PublisherArgs defaults, const ExtraFlag& extra,
                                          const std::string& usage) {
  PublisherArgs out = std::move(defaults);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::function<std::string()> value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << ": missing value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--lcm-url") {
      out.url = value();
    } else if (a == "--poses") {
      out.poses = std::atoi(value().c_str());
    } else if (a == "--landmarks") {
      out.landmarks = std::atoi(value().c_str());
    } else if (a == "--timeout") {
      out.timeout_s = std::atof(value().c_str());
    } else if (!extra || !extra(a, value)) {
      std::cerr << "usage: " << usage << "\n";
      std::exit(2);
    }
  }
  if (out.poses < 6) out.poses = 6;
  return out;
}

}  // namespace cplslam::daemon::testing
