// Stream publisher for the journal crash test: waits for cplslamd's
// heartbeat, sends the whole synthetic stream (one message per measurement,
// from the first; the daemon ignores what it already has as duplicates),
// and with --wait-final waits for the refined map that holds every measurement and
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
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "publisher_session.h"
#include "test_graph.h"

int main(int argc, char** argv) {
  long pace_us = 1000;
  bool wait_final = false;
  double drop = 0;
  bool resend = true;
  const auto args = cplslam::daemon::testing::parse_publisher_args(
      argc, argv, {"", 200, 6, 60},
      [&](const std::string& a, const std::function<std::string()>& value) {
        if (a == "--pace-us") {
          pace_us = std::atol(value().c_str());
        } else if (a == "--drop") {
          drop = std::atof(value().c_str());
        } else if (a == "--wait-final") {
          wait_final = true;
        } else if (a == "--no-resend") {
          resend = false;
        } else {
          return false;
        }
        return true;
      },
      "cplslam_stream_publisher [--lcm-url URL] [--poses N] [--landmarks K] [--pace-us US] "
      "[--timeout SECONDS] [--wait-final] [--no-resend] [--drop P]");
  const std::string& url = args.url;
  const int n = args.poses;
  const int num_landmarks = args.landmarks;
  const double timeout_s = args.timeout_s;

  cplslam::daemon::testing::PublisherSession session(url, timeout_s, "stream_publisher");
  if (!session.good() || !session.wait_for_heartbeat()) return 1;
  using cplslam::daemon::testing::Received;

  const auto stream = cplslam::daemon::testing::circle_stream(/*source=*/21, n, num_landmarks);
  const auto total = static_cast<std::int32_t>(stream.poses.size() + stream.landmarks.size());
  // Sequence numbers are 0 .. total-1 in stream order (see circle_stream).
  auto send = [&](std::int64_t seq) {
    const auto np = static_cast<std::int64_t>(stream.poses.size());
    if (seq < np) {
      session.send("CPLSLAM_POSE", stream.poses[static_cast<std::size_t>(seq)], pace_us);
    } else {
      session.send("CPLSLAM_LANDMARK", stream.landmarks[static_cast<std::size_t>(seq - np)], pace_us);
    }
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
  auto complete = [&](const Received& r) { return r.have_map && r.map.num_measurements == total; };
  std::int64_t resent = 0;
  int rounds = 0;
  while (resend) {
    const int seen_reports = session.received().gap_reports;
    if (!session.pump_until([&](const Received& r) {
          return complete(r) || r.gap_reports >= seen_reports + 2;  // a report after the last resend
        })) {
      break;
    }
    const Received rx = session.received();
    if (complete(rx)) break;
    std::vector<std::int64_t> missing;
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
    ++rounds;
    for (std::int64_t s : missing) send(s);
    resent += static_cast<std::int64_t>(missing.size());
  }
  if (drop > 0) {
    std::cerr << "stream_publisher: resent " << resent << " measurements in " << rounds
              << " rounds from gap reports\n";
  }

  // The map to compare is the refined one (F at the batch tolerance), which
  // the daemon publishes once the stream pauses.
  const bool done = session.pump_until([&](const Received& r) { return complete(r) && r.map.refined; });
  const Received rx = session.received();
  if (!done) {
    std::cerr << "stream_publisher: timed out; last map has " << rx.map.num_measurements
              << " of " << total << " measurements\n";
    return 1;
  }
  std::printf("FINAL %d %d %d %d %.17g\n", rx.map.num_measurements, rx.map.num_poses,
              rx.map.num_landmarks, rx.map.certified ? 1 : 0, rx.map.objective);
  return 0;
}
