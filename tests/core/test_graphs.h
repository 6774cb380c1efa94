// Small synthetic graphs for solver tests: exact relative measurements from
// known poses, optionally perturbed with a fixed seed.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "cplslam/measurement_graph.h"

namespace cplslam::testing {

struct SyntheticGraph {
  MeasurementGraph graph;
  std::vector<Pose2> truth;
  std::vector<Point2> landmarks;
};

// Relative pose measurement of b seen from a, plus Gaussian noise.
inline PoseMeasurement relative(PoseId i, PoseId j, const Pose2& a, const Pose2& b, double sigma_t,
                                double sigma_r, std::mt19937_64& rng, double kappa = 100,
                                double tau = 50) {
  std::normal_distribution<double> nt(0, sigma_t), nr(0, sigma_r);
  const Pose2 rel = a.inverse().compose(b);
  PoseMeasurement m;
  m.from = i;
  m.to = j;
  m.dx = rel.x + nt(rng);
  m.dy = rel.y + nt(rng);
  m.dtheta = rel.theta + nr(rng);
  m.kappa = kappa;
  m.tau = tau;
  return m;
}

// A robot driving around a square loop `laps` times (n poses a lap) with
// odometry, loop closures to the previous lap and, optionally, landmarks at
// the loop's corners. Ids are offset to check id handling.
inline SyntheticGraph square_loops(int n_per_lap, int laps, double sigma_t, double sigma_r,
                                   bool with_landmarks, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  SyntheticGraph s;
  const int n = n_per_lap * laps;
  for (int k = 0; k < n; ++k) {
    const double phase = 2 * M_PI * (k % n_per_lap) / n_per_lap;
    s.truth.push_back({5 * std::cos(phase), 5 * std::sin(phase), phase + M_PI / 2});
  }
  const PoseId offset = 1000;
  for (int k = 0; k + 1 < n; ++k)
    s.graph.add_pose_measurement(relative(offset + k, offset + k + 1, s.truth[k], s.truth[k + 1],
                                          sigma_t, sigma_r, rng));
  for (int k = n_per_lap; k < n; k += 3)
    s.graph.add_pose_measurement(relative(offset + k, offset + k - n_per_lap, s.truth[k],
                                          s.truth[k - n_per_lap], sigma_t, sigma_r, rng));
  if (with_landmarks) {
    s.landmarks = {{6, 6}, {-6, 6}, {-6, -6}, {6, -6}, {0, 0}};
    std::normal_distribution<double> nl(0, sigma_t);
    for (int k = 0; k < n; k += 2) {
      for (std::size_t l = 0; l < s.landmarks.size(); ++l) {
        if ((k + static_cast<int>(l)) % 3 != 0) continue;
        const Pose2& p = s.truth[k];
        const Complex rel = std::conj(p.z()) * (Complex(s.landmarks[l].x, s.landmarks[l].y) - p.c());
        LandmarkMeasurement m;
        m.pose = offset + k;
        m.landmark = static_cast<LandmarkId>(l);  // overlaps pose ids: separate key space
        m.dx = rel.real() + nl(rng);
        m.dy = rel.imag() + nl(rng);
        m.nu = 20;
        s.graph.add_landmark_measurement(m);
      }
    }
  }
  return s;
}

// A robot walking a width x rows lattice row by row (east, then west), with
// odometry and a loop closure to the pose below each one: a grid-like graph.
inline SyntheticGraph lattice_walk(int width, int rows, double sigma_t, double sigma_r, unsigned seed = 11) {
  std::mt19937_64 rng(seed);
  SyntheticGraph s;
  for (int r = 0; r < rows; ++r)
    for (int i = 0; i < width; ++i) {
      const bool east = r % 2 == 0;
      s.truth.push_back({static_cast<double>(east ? i : width - 1 - i), static_cast<double>(r), east ? 0.0 : M_PI});
    }
  const int n = width * rows;
  const auto index = [width](int x, int r) { return r * width + (r % 2 == 0 ? x : width - 1 - x); };
  for (int k = 0; k + 1 < n; ++k)
    s.graph.add_pose_measurement(relative(k, k + 1, s.truth[k], s.truth[k + 1], sigma_t, sigma_r, rng));
  for (int r = 1; r < rows; ++r)
    for (int x = 0; x < width; ++x) {
      const int k = index(x, r), j = index(x, r - 1);
      s.graph.add_pose_measurement(relative(k, j, s.truth[k], s.truth[j], sigma_t, sigma_r, rng));
    }
  return s;
}

}  // namespace cplslam::testing
