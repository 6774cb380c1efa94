// Test publisher and checker for the two-process cplslamd test. Waits for the
// daemon's heartbeat, streams a synthetic graph (one message per measurement,
// plus one batch) with a known set of bad messages mixed in, then waits for a
// map holding every pose and landmark and a status counting each bad message.
// Exit 0 on success, 1 on failure (the reason on stderr), 2 on bad usage.
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "publisher_session.h"
#include "test_graph.h"
#include "test_messages.h"

namespace {
using namespace cplslam;
using daemon::testing::Received;
constexpr long kPaceUs = 500;
}  // namespace

int main(int argc, char** argv) {
  const auto args = daemon::testing::parse_publisher_args(
      argc, argv, {"", 60, 4, 60}, nullptr,
      "cplslam_test_publisher [--lcm-url URL] [--poses N] [--landmarks K] [--timeout SECONDS]");
  const std::string& url = args.url;
  const int n = args.poses;
  const int num_landmarks = args.landmarks;
  const double timeout_s = args.timeout_s;

  daemon::testing::PublisherSession session(url, timeout_s, "test_publisher");
  if (!session.good() || !session.wait_for_heartbeat()) return 1;
  lcm::LCM& lcm = session.lcm();

  const auto stream = daemon::testing::circle_stream(/*source=*/11, n, num_landmarks, 1000, 9000);
  // Bad messages: one of each reason.
  const std::vector<std::uint8_t> garbage = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  lcm.publish("CPLSLAM_POSE", garbage.data(), static_cast<unsigned>(garbage.size()));
  auto self_loop = daemon::testing::pose_msg(12, 0, 1000, 1000);
  auto non_finite = daemon::testing::pose_msg(12, 1, 1000, 1001);
  non_finite.dtheta = std::numeric_limits<double>::infinity();
  auto not_pd = daemon::testing::landmark_msg(12, 2, 1000, 9000);
  not_pd.information[2] = -3;

  std::size_t half = stream.poses.size() / 2;
  for (std::size_t i = 0; i < half; ++i) {
    session.send("CPLSLAM_POSE", stream.poses[i], kPaceUs);
  }
  lcm.publish("CPLSLAM_POSE", &self_loop);
  lcm.publish("CPLSLAM_POSE", &non_finite);
  lcm.publish("CPLSLAM_LANDMARK", &not_pd);
  lcm.publish("CPLSLAM_POSE", &stream.poses[1]);  // duplicate
  // Second half of the poses as one batch, then the sightings one by one.
  const auto batch = daemon::testing::batch_msg(
      std::vector<pose_measurement_t>(stream.poses.begin() + static_cast<long>(half),
                                      stream.poses.end()),
      {});
  lcm.publish("CPLSLAM_BATCH", &batch);
  for (const auto& l : stream.landmarks) {
    session.send("CPLSLAM_LANDMARK", l, kPaceUs);
  }
  const auto total = static_cast<std::int64_t>(stream.poses.size() + stream.landmarks.size());
  std::cerr << "test_publisher: sent " << total << " measurements and 5 bad messages\n";

  const std::set<std::int64_t> want_poses(stream.pose_ids.begin(), stream.pose_ids.end());
  const std::set<std::int64_t> want_landmarks(stream.landmark_ids.begin(),
                                              stream.landmark_ids.end());
  const bool complete = session.pump_until([&](const Received& r) {
    return r.have_map && r.map.num_measurements == total && r.status.accepted == total &&
           r.status.rejected == 5;
  });
  const Received rx = session.received();
  if (!complete) {
    std::cerr << "test_publisher: timed out; last map has " << rx.map.num_poses << " poses, "
              << rx.map.num_measurements << " of " << total << " measurements; status accepted "
              << rx.status.accepted << ", rejected " << rx.status.rejected << " (last: "
              << rx.status.last_rejection << ")\n";
    return 1;
  }
  int failures = 0;
  auto check = [&](bool ok, const std::string& what) {
    if (!ok) {
      std::cerr << "test_publisher: FAILED: " << what << '\n';
      ++failures;
    }
  };
  check(std::set<std::int64_t>(rx.map.pose_ids.begin(), rx.map.pose_ids.end()) == want_poses,
        "final map has exactly the published poses");
  check(std::set<std::int64_t>(rx.map.landmark_ids.begin(), rx.map.landmark_ids.end()) ==
            want_landmarks,
        "final map has exactly the published landmarks");
  check(rx.map.certified, "final map certified");
  check(rx.status.rejected_undecodable == 1, "one undecodable counted");
  check(rx.status.rejected_self_loop == 1, "one self-loop counted");
  check(rx.status.rejected_non_finite == 1, "one non-finite counted");
  check(rx.status.rejected_not_positive_definite == 1, "one not-positive-definite counted");
  check(rx.status.rejected_duplicate == 1, "one duplicate counted");
  check(rx.status.pending == 0, "nothing pending");
  std::cout << "test_publisher: final map " << rx.map.map_sequence << ": " << rx.map.num_poses
            << " poses, " << rx.map.num_landmarks << " landmarks, " << rx.map.num_measurements
            << " measurements, certified " << (rx.map.certified ? "yes" : "no") << ", objective "
            << rx.map.objective << "; maps received " << rx.maps << " (uncertified "
            << rx.uncertified << ")\n";
  return failures == 0 ? 0 : 1;
}
