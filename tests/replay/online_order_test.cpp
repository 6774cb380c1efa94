// Online order of the 20 shared datasets: exactly the file's measurements (same
// count, same values), each once, in a valid online order; plus agreement of the
// core parser with MRPT's own loader on the pose edges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cplslam/errors.h"
#include "cplslam/graph_reader.h"
#include "online_order.h"

#ifdef CPLSLAM_REPLAY_HAVE_MRPT_GRAPHS
#include <mrpt/graphs/CNetworkOfPoses.h>
#endif

namespace cplslam::replay {
namespace {

constexpr double kPi = 3.14159265358979323846;

const std::vector<std::string>& dataset_names() {
  static const std::vector<std::string> names = {
      "CSAIL", "FR079", "M3500", "M3500a", "M3500b", "M3500c", "MITb",
      "ais2klinik", "city10000", "cityTrees10000", "intel", "kitti_00", "kitti_02",
      "kitti_05", "kitti_06", "kitti_07", "kitti_08", "kitti_09", "manhattan", "victoriaPark"};
  return names;
}

std::string dataset_path(const std::string& name) {
  return std::string(CPLSLAM_DATASET_DIR) + "/" + name + ".g2o";
}

// Independent count of measurement lines by tag.
void count_lines(const std::string& path, std::size_t& edges, std::size_t& landmarks) {
  std::ifstream f(path);
  std::string line, tag;
  edges = landmarks = 0;
  while (std::getline(f, line)) {
    std::istringstream ls(line);
    if (!(ls >> tag)) continue;
    if (tag == "EDGE_SE2" || tag == "EDGE2") ++edges;
    if (tag == "LANDMARK2" || tag == "EDGE_SE2_XY") ++landmarks;
  }
}

bool same(const PoseMeasurement& a, const PoseMeasurement& b) {
  return a.from == b.from && a.to == b.to && a.dx == b.dx && a.dy == b.dy && a.dtheta == b.dtheta &&
         a.kappa == b.kappa && a.tau == b.tau;
}
bool same(const LandmarkMeasurement& a, const LandmarkMeasurement& b) {
  return a.pose == b.pose && a.landmark == b.landmark && a.dx == b.dx && a.dy == b.dy && a.nu == b.nu;
}

// The shared benchmarks live outside the project (../shared/datasets/2D): a
// checkout without them skips these tests; a missing file in the folder fails.
class DatasetTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!std::filesystem::is_directory(CPLSLAM_DATASET_DIR))
      GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  }
};

TEST_P(DatasetTest, OnlineOrderYieldsExactlyTheFilesMeasurements) {
  const std::string path = dataset_path(GetParam());
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const MeasurementGraph g = read_graph_file(path);
  std::size_t file_edges = 0, file_landmarks = 0;
  count_lines(path, file_edges, file_landmarks);
  ASSERT_EQ(g.pose_measurements().size(), file_edges);
  ASSERT_EQ(g.landmark_measurements().size(), file_landmarks);

  for (PoseOrder order : {PoseOrder::ById, PoseOrder::ByFirstAppearance}) {
    const std::vector<Step> steps = online_order(g, order);
    EXPECT_EQ(check_online_order(steps), "");
    ASSERT_EQ(steps.size(), g.num_poses());
    std::vector<int> seen_pose(g.pose_measurements().size(), 0);
    std::vector<int> seen_lm(g.landmark_measurements().size(), 0);
    std::size_t total_pose = 0, total_lm = 0;
    for (const Step& s : steps) {
      ASSERT_EQ(s.pose_measurement_indices.size(), s.odometry.size() + s.loop_closures.size());
      ASSERT_EQ(s.landmark_measurement_indices.size(), s.landmarks.size());
      for (std::size_t i = 0; i < s.pose_measurement_indices.size(); ++i) {
        const std::size_t idx = s.pose_measurement_indices[i];
        const PoseMeasurement& m =
            i < s.odometry.size() ? s.odometry[i] : s.loop_closures[i - s.odometry.size()];
        ASSERT_TRUE(same(m, g.pose_measurements()[idx]));
        ++seen_pose[idx];
      }
      for (std::size_t i = 0; i < s.landmarks.size(); ++i) {
        const std::size_t idx = s.landmark_measurement_indices[i];
        ASSERT_TRUE(same(s.landmarks[i], g.landmark_measurements()[idx]));
        ++seen_lm[idx];
      }
      total_pose += s.odometry.size() + s.loop_closures.size();
      total_lm += s.landmarks.size();
    }
    EXPECT_EQ(total_pose, file_edges);
    EXPECT_EQ(total_lm, file_landmarks);
    EXPECT_TRUE(std::all_of(seen_pose.begin(), seen_pose.end(), [](int c) { return c == 1; }));
    EXPECT_TRUE(std::all_of(seen_lm.begin(), seen_lm.end(), [](int c) { return c == 1; }));
    if (order == PoseOrder::ById) {
      for (std::size_t k = 1; k < steps.size(); ++k) ASSERT_LT(steps[k - 1].pose, steps[k].pose);
      // Every public dataset is a trajectory: nearly every step has odometry.
      const OrderStats st = stats_of(steps);
      EXPECT_LE(st.steps_without_odometry, steps.size() / 50 + 1) << GetParam();
    }
  }
}

#ifdef CPLSLAM_REPLAY_HAVE_MRPT_GRAPHS
double wrap(double a) { return std::remainder(a, 2 * kPi); }

TEST_P(DatasetTest, CoreParserAgreesWithMrptLoaderOnPoseEdges) {
  const std::string path = dataset_path(GetParam());
  const MeasurementGraph g = read_graph_file(path);
  mrpt::graphs::CNetworkOfPoses2DInf mg;
  mg.loadFromTextFile(path, false);  // do not fuse duplicate edges; skips landmark lines
  ASSERT_EQ(mg.edges.size(), g.pose_measurements().size());
  // Match as multisets keyed by (from, to); duplicates matched in order.
  std::map<std::pair<PoseId, PoseId>, std::vector<const PoseMeasurement*>> ours;
  for (const PoseMeasurement& m : g.pose_measurements()) ours[{m.from, m.to}].push_back(&m);
  std::map<std::pair<PoseId, PoseId>, std::size_t> used;
  for (const auto& [key, edge] : mg.edges) {
    const std::pair<PoseId, PoseId> k{static_cast<PoseId>(key.first), static_cast<PoseId>(key.second)};
    auto it = ours.find(k);
    ASSERT_NE(it, ours.end()) << "MRPT edge " << k.first << "->" << k.second << " not in ours";
    const std::size_t u = used[k]++;
    ASSERT_LT(u, it->second.size());
    const PoseMeasurement& m = *it->second[u];
    ASSERT_EQ(edge.mean.x(), m.dx);
    ASSERT_EQ(edge.mean.y(), m.dy);
    ASSERT_NEAR(wrap(edge.mean.phi() - m.dtheta), 0.0, 1e-12);
    // Information: the core's isotropic reduction of MRPT's matrix.
    const auto& I = edge.cov_inv;
    const double det = I(0, 0) * I(1, 1) - I(0, 1) * I(1, 0);
    const double tau = 2.0 / ((I(0, 0) + I(1, 1)) / det);
    ASSERT_NEAR(m.kappa, 2.0 * I(2, 2), 1e-9 * m.kappa);
    ASSERT_NEAR(m.tau, tau, 1e-9 * m.tau);
  }
}
#endif

INSTANTIATE_TEST_SUITE_P(Shared, DatasetTest, ::testing::ValuesIn(dataset_names()),
                         [](const auto& info) { return info.param; });

TEST(OnlineOrder, NonContiguousUnsortedIdsAndSeparateLandmarkIds) {
  std::istringstream in(
      "EDGE_SE2 30 10 1 0 0 1 0 0 1 0 1\n"   // loop closure listed first, backwards
      "EDGE_SE2 10 20 1 0 0 1 0 0 1 0 1\n"
      "LANDMARK2 20 10 0.5 0.5 1 0 1\n"      // landmark id 10 = a pose id: separate space
      "EDGE_SE2 20 30 1 0 0 1 0 0 1 0 1\n"
      "LANDMARK2 30 10 0.5 0.5 1 0 1\n"
      "EDGE_SE2 20 30 1.1 0 0 1 0 0 1 0 1\n");  // duplicate odometry
  const MeasurementGraph g = read_graph(in, "mem.g2o");
  const auto steps = online_order(g);
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].pose, 10);
  EXPECT_EQ(steps[1].pose, 20);
  EXPECT_EQ(steps[2].pose, 30);
  EXPECT_EQ(steps[1].odometry.size(), 1u);
  EXPECT_EQ(steps[1].landmarks.size(), 1u);
  EXPECT_EQ(steps[2].odometry.size(), 2u);
  EXPECT_EQ(steps[2].loop_closures.size(), 1u);
  EXPECT_EQ(steps[2].loop_closures[0].from, 30);  // direction kept
  EXPECT_EQ(steps[2].landmarks.size(), 1u);
  EXPECT_EQ(check_online_order(steps), "");
  const auto by_file = online_order(g, PoseOrder::ByFirstAppearance);
  EXPECT_EQ(by_file[0].pose, 30);
  EXPECT_EQ(check_online_order(by_file), "");

  // The checker catches a broken order.
  std::vector<Step> bad = steps;
  std::swap(bad[1], bad[2]);
  EXPECT_NE(check_online_order(bad), "");
}

TEST(OnlineOrder, BadFilesAreRejectedWithFileAndLine) {
  std::istringstream in("EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 zero 0 1 0 0 1 0 1\n");
  try {
    (void)read_graph(in, "broken.g2o");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "broken.g2o");
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(std::string(e.what()).rfind("broken.g2o:2:", 0), 0u) << e.what();
  }
  try {
    (void)read_graph_file("/nonexistent/x.g2o");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.g2o:0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cplslam::replay
