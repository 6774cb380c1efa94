// A small synthetic planar SLAM stream for daemon tests: a closed loop of
// poses with odometry, loop closures and landmark sightings, with small
// deterministic noise (so the optimum is not exactly zero).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "test_messages.h"

namespace cplslam::daemon::testing {

struct Stream {
  std::vector<pose_measurement_t> poses;
  std::vector<landmark_measurement_t> landmarks;
  std::vector<std::int64_t> pose_ids;
  std::vector<std::int64_t> landmark_ids;
};

// Deterministic noise in [-a, a] (no <random>: identical on every platform).
inline double wiggle(std::int64_t k, double a) {
  return a * std::sin(12.9898 * static_cast<double>(k) + 0.5);
}

// `n` poses on a circle of radius 5 m (ids first_id, first_id + 1, ...):
// odometry between neighbours, a loop closure from every 5th pose to the pose
// 5 back and one from the last pose to the first; `num_landmarks` landmarks
// near the centre, each seen by every 3rd pose. Pose measurements come first
// in time order, landmark sightings after them.
inline Stream circle_stream(std::int64_t source, int n, int num_landmarks,
                            std::int64_t first_id = 0, std::int64_t first_landmark = 500) {
  Stream s;
  const double step = 2 * M_PI / n;
  const double radius = 5.0;
  std::int64_t seq = 0;
  auto relative = [&](int i, int j, pose_measurement_t& m) {
    // Pose k at angle k*step on the circle, heading tangent: relative pose of j from i.
    const double ti = i * step, tj = j * step;
    const double xi = radius * std::cos(ti), yi = radius * std::sin(ti), hi = ti + M_PI / 2;
    const double xj = radius * std::cos(tj), yj = radius * std::sin(tj), hj = tj + M_PI / 2;
    const double c = std::cos(hi), sn = std::sin(hi);
    m.dx = c * (xj - xi) + sn * (yj - yi) + wiggle(seq, 0.01);
    m.dy = -sn * (xj - xi) + c * (yj - yi) + wiggle(seq + 7, 0.01);
    m.dtheta = std::remainder(hj - hi, 2 * M_PI) + wiggle(seq + 13, 0.005);
  };
  for (int i = 0; i < n; ++i) s.pose_ids.push_back(first_id + i);
  for (int i = 0; i + 1 < n; ++i) {
    auto m = pose_msg(source, seq, first_id + i, first_id + i + 1);
    relative(i, i + 1, m);
    s.poses.push_back(m);
    ++seq;
    if (i + 1 >= 5 && (i + 1) % 5 == 0) {
      auto lc = pose_msg(source, seq, first_id + i + 1, first_id + i - 4);
      relative(i + 1, i - 4, lc);
      s.poses.push_back(lc);
      ++seq;
    }
  }
  auto close = pose_msg(source, seq++, first_id + n - 1, first_id);
  relative(n - 1, 0, close);
  s.poses.push_back(close);

  for (int l = 0; l < num_landmarks; ++l) {
    const std::int64_t lid = first_landmark + l;
    s.landmark_ids.push_back(lid);
    const double lx = 1.5 * std::cos(l * 2.0), ly = 1.5 * std::sin(l * 2.0);
    for (int i = l % 3; i < n; i += 3) {
      const double ti = i * step;
      const double xi = radius * std::cos(ti), yi = radius * std::sin(ti), hi = ti + M_PI / 2;
      const double c = std::cos(hi), sn = std::sin(hi);
      auto m = landmark_msg(source, seq, first_id + i, lid);
      m.dx = c * (lx - xi) + sn * (ly - yi) + wiggle(seq, 0.01);
      m.dy = -sn * (lx - xi) + c * (ly - yi) + wiggle(seq + 3, 0.01);
      s.landmarks.push_back(m);
      ++seq;
    }
  }
  return s;
}

}  // namespace cplslam::daemon::testing
