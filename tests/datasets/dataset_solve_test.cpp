// Every shared planar benchmark is solved, certified, and (where a reference
// value is known) lands on the global optimum to a relative 1e-6.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "cplslam/graph_reader.h"
#include "cplslam/solver.h"

namespace cplslam {
namespace {

struct Benchmark {
  const char* name;
  double optimum;  // 0: no reference value, certification only
};

// Reference optima of the paper's objective F (core issue); manhattan with
// its blank lines skipped.
const Benchmark kBenchmarks[] = {
    {"CSAIL", 31.70371589},       {"FR079", 28.58571809},        {"MITb", 61.15411602},
    {"intel", 52.34822729},       {"M3500", 193.8622585},        {"M3500a", 1597.636318},
    {"M3500b", 3675.920701},      {"M3500c", 4574.412272},       {"city10000", 638.6246197},
    {"ais2klinik", 188.5018060},  {"cityTrees10000", 603.5453215}, {"victoriaPark", 466.0304935},
    {"manhattan", 6431.391387},   {"kitti_00", 0},               {"kitti_02", 0},
    {"kitti_05", 0},              {"kitti_06", 0},               {"kitti_07", 0},
    {"kitti_08", 0},              {"kitti_09", 0},
};

class DatasetSolve : public ::testing::TestWithParam<Benchmark> {};

TEST_P(DatasetSolve, IsCertifiedAtTheKnownOptimum) {
  const Benchmark& b = GetParam();
  const std::string path = std::string(CPLSLAM_DATASET_DIR) + "/" + b.name + ".g2o";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const MeasurementGraph g = read_graph_file(path);
  const Solution s = solve(g);
  const Certificate& c = s.certificate;
  EXPECT_TRUE(c.certified) << b.name << ": gap " << c.relative_gap << ", lambda_min " << c.lambda_min;
  EXPECT_LE(c.lower_bound, c.objective * (1 + 1e-12));
  EXPECT_LE(c.relative_gap, 1e-5);
  if (b.optimum > 0) {
    EXPECT_NEAR(c.objective, b.optimum, 1e-6 * b.optimum) << b.name;
  }
  EXPECT_NEAR(c.objective, evaluate_objective(g, s.poses, s.landmarks), 1e-9 * std::max(1.0, c.objective));
  EXPECT_EQ(s.poses.size(), g.num_poses());
  EXPECT_EQ(s.landmarks.size(), g.num_landmarks());
}

INSTANTIATE_TEST_SUITE_P(Shared2D, DatasetSolve, ::testing::ValuesIn(kBenchmarks),
                         [](const ::testing::TestParamInfo<Benchmark>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace cplslam
