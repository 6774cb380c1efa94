// Stream publisher for the journal crash test: waits for cplslamd's
// heartbeat, sends the whole synthetic stream (one message per measurement,
// from the first; the daemon ignores what it already has as duplicates),
// and with --wait-final waits for the map that holds every measurement and
// prints one line:
//   FINAL <num_measurements> <num_poses> <num_landmarks> <certified 0|1> <objective %.17g>
// Exit 0 on success, 1 on failure or timeout, 2 on bad usage.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/status_t.hpp>

#include "test_graph.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Received {
  std::mutex mutex;
  bool have_status = false;
  bool have_map = false;
  cplslam::certified_map_t map;
  void on_map(const lcm::ReceiveBuffer*, const std::string&, const cplslam::certified_map_t* m) {
    std::lock_guard<std::mutex> lock(mutex);
    map = *m;
    have_map = true;
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const cplslam::status_t*) {
    std::lock_guard<std::mutex> lock(mutex);
    have_status = true;
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string url;
  int n = 200;
  int num_landmarks = 6;
  double timeout_s = 60;
  long pace_us = 1000;
  bool wait_final = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << ": missing value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--lcm-url") {
      url = value();
    } else if (a == "--poses") {
      n = std::atoi(value().c_str());
    } else if (a == "--landmarks") {
      num_landmarks = std::atoi(value().c_str());
    } else if (a == "--timeout") {
      timeout_s = std::atof(value().c_str());
    } else if (a == "--pace-us") {
      pace_us = std::atol(value().c_str());
    } else if (a == "--wait-final") {
      wait_final = true;
    } else {
      std::cerr << "usage: cplslam_stream_publisher [--lcm-url URL] [--poses N] [--landmarks K]"
                   " [--pace-us US] [--timeout SECONDS] [--wait-final]\n";
      return 2;
    }
  }
  if (n < 6) n = 6;

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "stream_publisher: cannot initialise LCM with '" << url << "'\n";
    return 1;
  }
  Received rx;
  lcm.subscribe("CPLSLAM_MAP", &Received::on_map, &rx);
  lcm.subscribe("CPLSLAM_STATUS", &Received::on_status, &rx);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  auto pump_until = [&](auto done) {
    while (Clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(rx.mutex);
        if (done()) return true;
      }
      lcm.handleTimeout(20);
    }
    std::lock_guard<std::mutex> lock(rx.mutex);
    return done();
  };
  if (!pump_until([&] { return rx.have_status; })) {
    std::cerr << "stream_publisher: no status_t heartbeat from cplslamd\n";
    return 1;
  }

  const auto stream = cplslam::daemon::testing::circle_stream(/*source=*/21, n, num_landmarks);
  const auto total = static_cast<std::int32_t>(stream.poses.size() + stream.landmarks.size());
  auto pace = [&] {
    lcm.handleTimeout(0);
    std::this_thread::sleep_for(std::chrono::microseconds(pace_us));
  };
  for (const auto& m : stream.poses) {
    lcm.publish("CPLSLAM_POSE", &m);
    pace();
  }
  for (const auto& m : stream.landmarks) {
    lcm.publish("CPLSLAM_LANDMARK", &m);
    pace();
  }
  std::cerr << "stream_publisher: sent " << total << " measurements\n";
  if (!wait_final) return 0;

  if (!pump_until([&] { return rx.have_map && rx.map.num_measurements == total; })) {
    std::lock_guard<std::mutex> lock(rx.mutex);
    std::cerr << "stream_publisher: timed out; last map has " << rx.map.num_measurements
              << " of " << total << " measurements\n";
    return 1;
  }
  std::lock_guard<std::mutex> lock(rx.mutex);
  std::printf("FINAL %d %d %d %d %.17g\n", rx.map.num_measurements, rx.map.num_poses,
              rx.map.num_landmarks, rx.map.certified ? 1 : 0, rx.map.objective);
  return 0;
}
