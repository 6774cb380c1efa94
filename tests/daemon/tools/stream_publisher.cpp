// Stream publisher for the journal crash test: waits for cplslamd's
// heartbeat, sends the whole synthetic stream (one message per measurement,
// from the first; the daemon ignores what it already has as duplicates),
// and with --wait-final waits for the map that holds every measurement and
// prints one line:
//   FINAL <num_measurements> <num_poses> <num_landmarks> <certified 0|1> <objective %.17g>
// With --drop P, each measurement's first transmission is skipped with
// probability P (a deterministic hash of its sequence number: injected loss),
// and --wait-final resends whatever the daemon's gap_report_t says is missing
// (the missing ranges, and everything above the highest sequence received)
// until the map holds every measurement; with --no-resend it only waits (a
// lost first transmission then makes it time out: the burst test).
// Exit 0 on success, 1 on failure or timeout, 2 on bad usage.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/gap_report_t.hpp>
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
  bool have_gaps = false;
  int gap_reports = 0;
  cplslam::gap_report_t gaps;
  void on_gaps(const lcm::ReceiveBuffer*, const std::string&, const cplslam::gap_report_t* g) {
    std::lock_guard<std::mutex> lock(mutex);
    gaps = *g;
    have_gaps = true;
    ++gap_reports;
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
  double drop = 0;
  bool resend = true;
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
    } else if (a == "--drop") {
      drop = std::atof(value().c_str());
    } else if (a == "--wait-final") {
      wait_final = true;
    } else if (a == "--no-resend") {
      resend = false;
    } else {
      std::cerr << "usage: cplslam_stream_publisher [--lcm-url URL] [--poses N] [--landmarks K]"
                   " [--pace-us US] [--timeout SECONDS] [--wait-final] [--no-resend] [--drop P]\n";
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
  lcm.subscribe("CPLSLAM_GAPS", &Received::on_gaps, &rx);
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
  // Sequence numbers are 0 .. total-1 in stream order (see circle_stream).
  auto send = [&](std::int64_t seq) {
    const auto np = static_cast<std::int64_t>(stream.poses.size());
    if (seq < np) {
      lcm.publish("CPLSLAM_POSE", &stream.poses[static_cast<std::size_t>(seq)]);
    } else {
      lcm.publish("CPLSLAM_LANDMARK", &stream.landmarks[static_cast<std::size_t>(seq - np)]);
    }
    pace();
  };
  auto dropped = [&](std::int64_t seq) {  // deterministic pseudo-random loss
    std::uint64_t h = static_cast<std::uint64_t>(seq) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return static_cast<double>(h % 1000000) / 1e6 < drop;
  };
  std::int64_t skipped = 0;
  for (std::int64_t seq = 0; seq < total; ++seq) {
    if (drop > 0 && dropped(seq)) {
      ++skipped;
      continue;
    }
    send(seq);
  }
  std::cerr << "stream_publisher: sent " << total - skipped << " of " << total
            << " measurements (" << skipped << " dropped on purpose)\n";
  if (!wait_final) return 0;

  // Resend what the gap reports say is missing until the map is complete.
  std::int64_t resent = 0;
  int rounds = 0;
  while (resend) {
    const int seen_reports = [&] {
      std::lock_guard<std::mutex> lock(rx.mutex);
      return rx.gap_reports;
    }();
    if (!pump_until([&] {
          return (rx.have_map && rx.map.num_measurements == total) ||
                 rx.gap_reports >= seen_reports + 2;  // a report after the last resend
        })) {
      break;
    }
    std::vector<std::int64_t> missing;
    {
      std::lock_guard<std::mutex> lock(rx.mutex);
      if (rx.have_map && rx.map.num_measurements == total) break;
      std::int64_t lowest = 0, highest = -1;
      for (int i = 0; i < rx.gaps.num_sources; ++i) {
        if (rx.gaps.source[static_cast<std::size_t>(i)] != 21) continue;
        lowest = rx.gaps.lowest[static_cast<std::size_t>(i)];
        highest = rx.gaps.highest[static_cast<std::size_t>(i)];
      }
      for (std::int64_t s = 0; s < std::min<std::int64_t>(lowest, total); ++s) missing.push_back(s);
      for (int i = 0; i < rx.gaps.num_ranges; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (rx.gaps.range_source[k] != 21) continue;
        for (std::int64_t s = rx.gaps.range_first[k]; s <= rx.gaps.range_last[k]; ++s) {
          missing.push_back(s);
        }
      }
      for (std::int64_t s = highest + 1; s < total; ++s) missing.push_back(s);
    }
    ++rounds;
    for (std::int64_t s : missing) send(s);
    resent += static_cast<std::int64_t>(missing.size());
  }
  if (drop > 0) {
    std::cerr << "stream_publisher: resent " << resent << " measurements in " << rounds
              << " rounds from gap reports\n";
  }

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
