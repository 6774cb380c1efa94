// Statistical tests of the simulator's noise: with a fixed seed, the empirical
// mean squares must match the requested sigmas within 5 standard errors, and a
// sigma 15% off must be rejected by the same test (so it cannot pass by accident).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "cplslam/graph_reader.h"
#include "online_order.h"
#include "simulator.h"

namespace cplslam::replay {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) {
  a = std::remainder(a, 2 * kPi);
  return a;
}

// z-score of the hypothesis E[x] = mu from samples x.
double z_score(const std::vector<double>& x, double mu) {
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(x.size() - 1);
  return (mean - mu) / std::sqrt(var / static_cast<double>(x.size()));
}

double mean_of(const std::vector<double>& x) {
  double m = 0;
  for (double v : x) m += v;
  return m / static_cast<double>(x.size());
}

struct Errors {
  std::vector<double> trans_sq, trans_re, trans_im, rot_sq, rot, lm_sq;
};

Errors errors_of(const SimulatedDataset& d) {
  Errors e;
  for (const PoseMeasurement& m : d.pose_measurements) {
    const Pose2 rel = d.poses[static_cast<std::size_t>(m.from)].inverse().compose(
        d.poses[static_cast<std::size_t>(m.to)]);
    const double ex = m.dx - rel.x, ey = m.dy - rel.y;
    e.trans_sq.push_back(ex * ex + ey * ey);
    e.trans_re.push_back(ex * ex);
    e.trans_im.push_back(ey * ey);
    const double t = wrap(m.dtheta - rel.theta);
    e.rot.push_back(t);
    e.rot_sq.push_back(t * t);
  }
  for (const LandmarkMeasurement& m : d.landmark_measurements) {
    const Pose2& p = d.poses[static_cast<std::size_t>(m.pose)];
    const Point2& l = d.landmarks[static_cast<std::size_t>(m.landmark)];
    const Complex s = std::conj(p.z()) * (Complex(l.x, l.y) - p.c());
    const double ex = m.dx - s.real(), ey = m.dy - s.imag();
    e.lm_sq.push_back(ex * ex + ey * ey);
  }
  return e;
}

SimulatorConfig big_tree(double sigma_t, double sigma_r, double sigma_l) {
  SimulatorConfig c = SimulatorConfig::defaults(World::Tree);
  c.num_poses = 20000;
  c.num_landmarks = 300;
  c.p_landmark = 0.5;
  c.p_loop = 0.05;
  c.sigma_t = sigma_t;
  c.sigma_r = sigma_r;
  c.sigma_l = sigma_l;
  c.seed = 20240611;
  return c;
}

TEST(SimulatorSamplers, VonMisesMeanSquareMatchesQuadrature) {
  std::mt19937_64 rng(7);
  for (double k : {0.0, 0.5, 3.0, 40.0, 2000.0}) {
    std::vector<double> sq, c;
    for (int i = 0; i < 40000; ++i) {
      const double t = von_mises(rng, k);
      ASSERT_GT(t, -kPi - 1e-15);
      ASSERT_LE(t, kPi);
      sq.push_back(t * t);
      c.push_back(t);
    }
    EXPECT_LT(std::abs(z_score(sq, angular_mean_square(k))), 5.0) << "k=" << k;
    EXPECT_LT(std::abs(z_score(c, 0.0)), 5.0) << "k=" << k;
    if (k > 0) {
      EXPECT_GT(std::abs(z_score(sq, angular_mean_square(k * 1.15))), 5.0) << "k=" << k;
    }
  }
}

TEST(SimulatorSamplers, ConcentrationInvertsMeanSquare) {
  for (double s : {0.001, 0.03, 0.05 * kPi, 0.5, 1.2}) {
    const double k = von_mises_concentration_for_rmse(s);
    EXPECT_NEAR(std::sqrt(angular_mean_square(k)), s, 1e-9 * s) << s;
  }
  // Small noise: k ~ 1/sigma^2.
  EXPECT_NEAR(von_mises_concentration_for_rmse(0.01) * 1e-4, 1.0, 1e-3);
  EXPECT_NEAR(angular_mean_square(0.0), kPi * kPi / 3, 1e-12);
  EXPECT_THROW(von_mises_concentration_for_rmse(2.0), std::invalid_argument);
}

TEST(Simulator, NoiseMatchesRequestedSigmas) {
  const double st = 0.1, sr = 0.04 * kPi, sl = 0.07;
  const SimulatedDataset d = simulate(big_tree(st, sr, sl));
  const Errors e = errors_of(d);
  ASSERT_GT(e.trans_sq.size(), 20000u);
  ASSERT_GT(e.lm_sq.size(), 10000u);
  // Requested values pass.
  EXPECT_LT(std::abs(z_score(e.trans_sq, st * st)), 5.0);
  EXPECT_LT(std::abs(z_score(e.trans_re, st * st / 2)), 5.0);  // circular: half per axis
  EXPECT_LT(std::abs(z_score(e.trans_im, st * st / 2)), 5.0);
  EXPECT_LT(std::abs(z_score(e.rot_sq, sr * sr)), 5.0);
  EXPECT_LT(std::abs(z_score(e.rot, 0.0)), 5.0);
  EXPECT_LT(std::abs(z_score(e.lm_sq, sl * sl)), 5.0);
  // A sigma 15% off fails the same test.
  EXPECT_GT(std::abs(z_score(e.trans_sq, 1.15 * 1.15 * st * st)), 5.0);
  EXPECT_GT(std::abs(z_score(e.rot_sq, 1.15 * 1.15 * sr * sr)), 5.0);
  EXPECT_GT(std::abs(z_score(e.lm_sq, 1.15 * 1.15 * sl * sl)), 5.0);
  EXPECT_GT(std::abs(z_score(e.trans_sq, 0.85 * 0.85 * st * st)), 5.0);
  // Sanity of the mean squares themselves (5% band).
  EXPECT_NEAR(mean_of(e.trans_sq) / (st * st), 1.0, 0.05);
  EXPECT_NEAR(mean_of(e.rot_sq) / (sr * sr), 1.0, 0.05);
  EXPECT_NEAR(mean_of(e.lm_sq) / (sl * sl), 1.0, 0.05);
}

TEST(Simulator, LargeAngularNoiseIsExactNotSmallNoise) {
  // At sigma_R = 0.15 pi the small-noise relation kappa = 1/(2 sigma^2) is off by
  // ~10%; the exact relation must still match.
  const double sr = 0.15 * kPi;
  SimulatorConfig c = SimulatorConfig::defaults(World::City);
  c.num_poses = 20000;
  c.sigma_r = sr;
  c.seed = 99;
  const Errors e = errors_of(simulate(c));
  EXPECT_LT(std::abs(z_score(e.rot_sq, sr * sr)), 5.0);
  EXPECT_GT(std::abs(z_score(e.rot_sq, 1.15 * 1.15 * sr * sr)), 5.0);
}

TEST(Simulator, InformationGivesBackWeightsThroughCoreReduction) {
  SimulatorConfig c = SimulatorConfig::defaults(World::Tree);
  const NoiseWeights w = weights_of(c);
  EXPECT_DOUBLE_EQ(w.tau, 1.0 / (c.sigma_t * c.sigma_t));
  EXPECT_DOUBLE_EQ(w.nu, 1.0 / (c.sigma_l * c.sigma_l));
  const PoseWeights pw = pose_weights_from_information(pose_information(w));
  EXPECT_NEAR(pw.kappa, w.kappa, 1e-12 * w.kappa);
  EXPECT_NEAR(pw.tau, w.tau, 1e-12 * w.tau);
  EXPECT_NEAR(landmark_weight_from_information(landmark_information(w)), w.nu, 1e-12 * w.nu);
}

TEST(Simulator, DeterministicForASeedAndDifferentAcrossSeeds) {
  SimulatorConfig c = SimulatorConfig::defaults(World::Tree);
  c.num_poses = 500;
  std::ostringstream a, b, other;
  write_g2o(a, simulate(c));
  write_g2o(b, simulate(c));
  c.seed = 2;
  write_g2o(other, simulate(c));
  EXPECT_EQ(a.str(), b.str());
  EXPECT_NE(a.str(), other.str());
}

TEST(Simulator, PathIsRectilinearOnTheGrid) {
  SimulatorConfig c = SimulatorConfig::defaults(World::City);
  c.num_poses = 5000;
  const SimulatedDataset d = simulate(c);
  ASSERT_EQ(d.poses.size(), 5000u);
  EXPECT_EQ(d.num_odometry, 4999u);
  EXPECT_GT(d.num_loop_closures, 100u);
  for (std::size_t k = 0; k < d.poses.size(); ++k) {
    const Pose2& p = d.poses[k];
    ASSERT_GE(p.x, 0.0);
    ASSERT_LE(p.x, 25.0);
    ASSERT_GE(p.y, 0.0);
    ASSERT_LE(p.y, 25.0);
    ASSERT_EQ(p.x, std::round(p.x));
    ASSERT_EQ(p.y, std::round(p.y));
    if (k > 0) {
      ASSERT_DOUBLE_EQ(std::hypot(p.x - d.poses[k - 1].x, p.y - d.poses[k - 1].y), 1.0);
    }
  }
  for (const PoseMeasurement& m : d.pose_measurements) {
    if (m.to == m.from + 1) continue;
    // Loop closures: same place.
    ASSERT_EQ(d.poses[static_cast<std::size_t>(m.from)].x, d.poses[static_cast<std::size_t>(m.to)].x);
    ASSERT_EQ(d.poses[static_cast<std::size_t>(m.from)].y, d.poses[static_cast<std::size_t>(m.to)].y);
  }
}

TEST(Simulator, TreesAtSquareCentresSeenFromNearby) {
  SimulatorConfig c = SimulatorConfig::defaults(World::Tree);
  c.num_poses = 3000;
  const SimulatedDataset d = simulate(c);
  ASSERT_EQ(d.landmarks.size(), 250u);
  for (const Point2& l : d.landmarks) {
    EXPECT_EQ(l.x - std::floor(l.x), 0.5);
    EXPECT_EQ(l.y - std::floor(l.y), 0.5);
  }
  EXPECT_EQ(d.num_loop_closures, 0u);
  ASSERT_GT(d.landmark_measurements.size(), 100u);
  for (const LandmarkMeasurement& m : d.landmark_measurements) {
    const Pose2& p = d.poses[static_cast<std::size_t>(m.pose)];
    const Point2& l = d.landmarks[static_cast<std::size_t>(m.landmark)];
    EXPECT_LE(std::hypot(l.x - p.x, l.y - p.y), c.landmark_range + 1e-9);
  }
}

TEST(Simulator, G2oFileReadsBackThroughCoreParserInOnlineOrder) {
  SimulatorConfig c = SimulatorConfig::defaults(World::Tree);
  c.num_poses = 1500;
  c.p_loop = 0.1;
  const SimulatedDataset d = simulate(c);
  std::stringstream g2o;
  write_g2o(g2o, d);
  const MeasurementGraph g = read_graph(g2o, "sim.g2o");
  ASSERT_EQ(g.pose_measurements().size(), d.pose_measurements.size());
  ASSERT_EQ(g.landmark_measurements().size(), d.landmark_measurements.size());
  for (std::size_t i = 0; i < d.pose_measurements.size(); ++i) {
    const auto& a = g.pose_measurements()[i];
    const auto& b = d.pose_measurements[i];
    ASSERT_EQ(a.from, b.from);
    ASSERT_EQ(a.to, b.to);
    ASSERT_EQ(a.dx, b.dx);  // 17 digits: exact round trip
    ASSERT_EQ(a.dy, b.dy);
    ASSERT_EQ(a.dtheta, b.dtheta);
    ASSERT_NEAR(a.kappa, b.kappa, 1e-12 * b.kappa);
    ASSERT_NEAR(a.tau, b.tau, 1e-12 * b.tau);
  }
  for (std::size_t i = 0; i < d.landmark_measurements.size(); ++i) {
    const auto& a = g.landmark_measurements()[i];
    const auto& b = d.landmark_measurements[i];
    ASSERT_EQ(a.pose, b.pose);
    ASSERT_EQ(a.landmark, b.landmark);
    ASSERT_EQ(a.dx, b.dx);
    ASSERT_EQ(a.dy, b.dy);
    ASSERT_NEAR(a.nu, b.nu, 1e-12 * b.nu);
  }
  const auto steps = online_order(g);
  EXPECT_EQ(check_online_order(steps), "");
  EXPECT_EQ(steps.size(), c.num_poses);
  std::istringstream tum([&] { std::ostringstream o; write_tum(o, d); return o.str(); }());
  std::string line;
  std::getline(tum, line);
  double id, x, y, z, qx, qy, qz, qw;
  ASSERT_TRUE(static_cast<bool>(tum >> id >> x >> y >> z >> qx >> qy >> qz >> qw));
  EXPECT_EQ(id, 0);
  EXPECT_EQ(qw, 1);
}

TEST(Simulator, RejectsBadConfigs) {
  SimulatorConfig c = SimulatorConfig::defaults(World::City);
  c.p_loop = 1.5;
  EXPECT_THROW(simulate(c), std::invalid_argument);
  c = SimulatorConfig::defaults(World::Tree);
  c.num_landmarks = 626;
  EXPECT_THROW(simulate(c), std::invalid_argument);
  c = SimulatorConfig::defaults(World::Tree);
  c.sigma_t = 0;
  EXPECT_THROW(simulate(c), std::invalid_argument);
  c.tau = 10.0;  // a direct weight replaces the sigma
  EXPECT_NO_THROW(simulate(c));
}

}  // namespace
}  // namespace cplslam::replay
