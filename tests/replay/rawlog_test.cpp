// MRPT rawlogs: MRPT's own demo rawlog loads and agrees with its ground truth;
// a rawlog written with MRPT round-trips to the expected graph.
#include <gtest/gtest.h>

#ifdef CPLSLAM_REPLAY_HAVE_MRPT

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationBearingRange.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CRawlog.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPosePDFGaussian.h>

#include "cplslam/pose2.h"
#include "online_order.h"
#include "rawlog_loader.h"

namespace cplslam::replay {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string demo_path() { return std::string(CPLSLAM_MRPT_DATASET_DIR) + "/kf-slam_demo.rawlog"; }

std::vector<Pose2> read_gt_path(const std::string& path) {
  std::ifstream f(path);
  std::vector<Pose2> out;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ls(line);
    double x, y, z, yaw;
    if (ls >> x >> y >> z >> yaw) out.push_back({x, y, yaw});
  }
  return out;
}

std::map<long, Point2> read_gt_landmarks(const std::string& path) {
  std::ifstream f(path);
  std::map<long, Point2> out;
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream ls(line);
    std::vector<double> v;
    double d;
    while (ls >> d) v.push_back(d);
    if (v.size() >= 7) out[static_cast<long>(v.back())] = {v[0], v[1]};
  }
  return out;
}

TEST(Rawlog, MrptDemoRawlogLoadsAndMatchesGroundTruth) {
  const std::string path = demo_path();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "mrpt-common not installed: " << path;
  const RawlogData data = load_rawlog(path);
  const auto gt = read_gt_path(std::string(CPLSLAM_MRPT_DATASET_DIR) + "/kf-slam_demo_ground_truth_robot_path.txt");
  const auto lms = read_gt_landmarks(std::string(CPLSLAM_MRPT_DATASET_DIR) + "/kf-slam_demo_ground_truth.txt");
  ASSERT_GT(data.stats.odometry, 100u);
  ASSERT_GT(data.stats.sightings, 100u);
  EXPECT_EQ(data.graph.num_poses(), data.stats.odometry + 1);
  ASSERT_GE(gt.size(), data.graph.num_poses());
  EXPECT_EQ(data.graph.pose_measurements().size(), data.stats.odometry);
  EXPECT_EQ(data.graph.landmark_measurements().size(), data.stats.sightings);
  // Sightings from the true pose land near the true landmark (noise is small).
  std::size_t near = 0;
  for (const LandmarkMeasurement& m : data.graph.landmark_measurements()) {
    ASSERT_TRUE(lms.count(m.landmark)) << "landmark id " << m.landmark;
    ASSERT_GT(m.nu, 0.0);
    const Point2 p = gt[static_cast<std::size_t>(m.pose)].transform({m.dx, m.dy});
    const Point2 t = lms.at(m.landmark);
    if (std::hypot(p.x - t.x, p.y - t.y) < 0.5) ++near;
  }
  EXPECT_GT(near, data.stats.sightings * 9 / 10);
  // Odometry increments agree with the true path's.
  std::size_t good = 0;
  for (const PoseMeasurement& m : data.graph.pose_measurements()) {
    const Pose2 rel = gt[static_cast<std::size_t>(m.from)].inverse().compose(gt[static_cast<std::size_t>(m.to)]);
    if (std::hypot(rel.x - m.dx, rel.y - m.dy) < 0.2 && std::abs(std::remainder(rel.theta - m.dtheta, 2 * kPi)) < 0.1) ++good;
  }
  EXPECT_GT(good, data.stats.odometry * 9 / 10);
  const auto steps = online_order(data.graph);
  EXPECT_EQ(check_online_order(steps), "");
  EXPECT_EQ(stats_of(steps).steps_without_odometry, 0u);
}

TEST(Rawlog, WrittenWithMrptRoundTripsToExpectedGraph) {
  const std::string path = testing::TempDir() + "/cplslam_roundtrip.rawlog";
  mrpt::obs::CRawlog log;
  // Sensor mounted 0.2 m ahead, rotated by +90 degrees.
  const mrpt::poses::CPose3D sensor(0.2, 0.0, 0.0, kPi / 2, 0.0, 0.0);
  const double step_dx = 1.0, step_dth = 0.1;
  std::vector<mrpt::math::CMatrixDouble33> expected_cov;
  for (int k = 0; k < 3; ++k) {
    mrpt::obs::CActionCollection acts;
    mrpt::obs::CActionRobotMovement2D mv;
    // MRPT stores the raw increment and recomputes poseChange from its motion
    // model on load, so the expected covariance is the model's.
    mrpt::obs::CActionRobotMovement2D::TMotionModelOptions model;
    model.modelSelection = mrpt::obs::CActionRobotMovement2D::mmGaussian;
    mv.computeFromOdometry(mrpt::poses::CPose2D(step_dx, 0.0, step_dth), model);
    expected_cov.push_back(std::get<0>(mv.poseChange->getCovarianceAndMean()));
    acts.insert(mv);
    log.insert(acts);
    mrpt::obs::CSensoryFrame sf;
    auto br = mrpt::obs::CObservationBearingRange::Create();
    br->sensorLocationOnRobot = sensor;
    br->sensor_std_range = 0.1f;
    br->sensor_std_yaw = 0.02f;
    br->validCovariances = false;
    mrpt::obs::CObservationBearingRange::TMeasurement m;
    m.range = 2.0f;
    m.yaw = 0.0f;
    m.pitch = 0.0f;
    m.landmarkID = 7 + k;
    br->sensedData.push_back(m);
    m.landmarkID = -1;  // no data association: skipped
    br->sensedData.push_back(m);
    sf.insert(br);
    log.insert(sf);
  }
  ASSERT_TRUE(log.saveToRawLogFile(path));
  const RawlogData data = load_rawlog(path);
  std::remove(path.c_str());
  EXPECT_EQ(data.stats.odometry, 3u);
  EXPECT_EQ(data.stats.sightings, 3u);
  EXPECT_EQ(data.stats.sightings_without_id, 3u);
  ASSERT_EQ(data.graph.pose_measurements().size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const PoseMeasurement& p = data.graph.pose_measurements()[static_cast<std::size_t>(k)];
    EXPECT_EQ(p.from, k);
    EXPECT_EQ(p.to, k + 1);
    EXPECT_NEAR(p.dx, step_dx, 1e-12);
    EXPECT_NEAR(p.dy, 0.0, 1e-12);
    EXPECT_NEAR(p.dtheta, step_dth, 1e-12);
    // kappa = 2 I_tt, tau = 2 / trace(I_xy^-1) with I = cov^-1 (the rawlog stores
    // floats, hence the tolerance).
    const auto& C = expected_cov[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d I = C.asEigen().inverse();
    const Eigen::Matrix2d Ixy_inv = I.topLeftCorner<2, 2>().inverse();
    EXPECT_NEAR(p.kappa, 2.0 * I(2, 2), 1e-6 * p.kappa);
    EXPECT_NEAR(p.tau, 2.0 / Ixy_inv.trace(), 1e-6 * p.tau);
    const LandmarkMeasurement& l = data.graph.landmark_measurements()[static_cast<std::size_t>(k)];
    EXPECT_EQ(l.pose, k + 1);
    EXPECT_EQ(l.landmark, 7 + k);
    // 2 m straight ahead of a sensor facing +y at (0.2, 0): (0.2, 2.0).
    EXPECT_NEAR(l.dx, 0.2, 1e-6);
    EXPECT_NEAR(l.dy, 2.0, 1e-6);
    // Covariance in the sensor frame diag(0.01, (2 * 0.02)^2); rotation keeps the
    // trace: nu = 2 / (0.01 + 0.0016).
    EXPECT_NEAR(l.nu, 2.0 / (0.01 + 0.0016), 1e-3);
  }
}

TEST(Rawlog, ObservationOnlyFormatUsesOdometryIncrements) {
  const std::string path = testing::TempDir() + "/cplslam_obsonly.rawlog";
  mrpt::obs::CRawlog log;
  const mrpt::poses::CPose2D odo[3] = {{5.0, 5.0, 1.0}, {5.5, 5.2, 1.1}, {6.0, 5.0, 0.9}};
  for (const auto& o : odo) {
    auto ob = mrpt::obs::CObservationOdometry::Create();
    ob->odometry = o;
    log.insert(ob);
  }
  ASSERT_TRUE(log.saveToRawLogFile(path));
  RawlogOptions opt;
  opt.first_pose_id = 100;
  const RawlogData data = load_rawlog(path, opt);
  std::remove(path.c_str());
  ASSERT_EQ(data.graph.pose_measurements().size(), 2u);
  const PoseMeasurement& m = data.graph.pose_measurements()[1];
  EXPECT_EQ(m.from, 101);
  EXPECT_EQ(m.to, 102);
  const mrpt::poses::CPose2D inc = odo[2] - odo[1];
  EXPECT_NEAR(m.dx, inc.x(), 1e-12);
  EXPECT_NEAR(m.dy, inc.y(), 1e-12);
  EXPECT_NEAR(m.dtheta, inc.phi(), 1e-12);
  EXPECT_EQ(data.stats.odometry_default_covariance, 2u);
}

TEST(Rawlog, MissingFileIsAClearError) {
  try {
    (void)load_rawlog("/nonexistent/a.rawlog");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/a.rawlog"), std::string::npos);
  }
}

}  // namespace
}  // namespace cplslam::replay

#endif  // CPLSLAM_REPLAY_HAVE_MRPT
