// Helpers for daemon tests: building and encoding measurement messages.
#pragma once

#include <cstdint>
#include <vector>

#include <cplslam/landmark_measurement_t.hpp>
#include <cplslam/measurement_batch_t.hpp>
#include <cplslam/pose_measurement_t.hpp>

namespace cplslam::daemon::testing {

inline pose_measurement_t pose_msg(std::int64_t source, std::int64_t sequence, std::int64_t from,
                                   std::int64_t to, double dx = 1.0, double dy = 0.0,
                                   double dtheta = 0.0) {
  pose_measurement_t m;
  m.utime = 1000 + sequence;
  m.source = source;
  m.sequence = sequence;
  m.from_id = from;
  m.to_id = to;
  m.dx = dx;
  m.dy = dy;
  m.dtheta = dtheta;
  const double info[6] = {100, 0, 0, 100, 0, 400};
  for (int i = 0; i < 6; ++i) m.information[i] = info[i];
  return m;
}

inline landmark_measurement_t landmark_msg(std::int64_t source, std::int64_t sequence,
                                           std::int64_t pose, std::int64_t landmark,
                                           double dx = 1.0, double dy = 1.0) {
  landmark_measurement_t m;
  m.utime = 1000 + sequence;
  m.source = source;
  m.sequence = sequence;
  m.pose_id = pose;
  m.landmark_id = landmark;
  m.dx = dx;
  m.dy = dy;
  m.information[0] = 50;
  m.information[1] = 0;
  m.information[2] = 50;
  return m;
}

template <typename Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

inline measurement_batch_t batch_msg(std::vector<pose_measurement_t> poses,
                                     std::vector<landmark_measurement_t> landmarks) {
  measurement_batch_t b;
  b.utime = 5;
  b.num_poses = static_cast<std::int32_t>(poses.size());
  b.poses = std::move(poses);
  b.num_landmarks = static_cast<std::int32_t>(landmarks.size());
  b.landmarks = std::move(landmarks);
  return b;
}

}  // namespace cplslam::daemon::testing
