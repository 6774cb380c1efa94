// The committed demo data is what the documented simulator command produces.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "simulator.h"

namespace cplslam::replay {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Same tokens; numbers equal to 1e-12 relative (libm may differ in the last bit).
void expect_same_text(const std::string& a, const std::string& b, const std::string& what) {
  std::istringstream sa(a), sb(b);
  std::string ta, tb;
  std::size_t n = 0;
  while (true) {
    const bool ga = static_cast<bool>(sa >> ta), gb = static_cast<bool>(sb >> tb);
    ASSERT_EQ(ga, gb) << what << ": different length after " << n << " tokens";
    if (!ga) break;
    ++n;
    if (ta == tb) continue;
    char* ea = nullptr;
    char* eb = nullptr;
    const double da = std::strtod(ta.c_str(), &ea), db = std::strtod(tb.c_str(), &eb);
    ASSERT_TRUE(*ea == '\0' && *eb == '\0') << what << ": token " << n << ": " << ta << " vs " << tb;
    ASSERT_NEAR(da, db, 1e-12 * std::max(1.0, std::abs(db))) << what << ": token " << n;
  }
}

TEST(DemoData, TreeDemoIsReproducedByTheDocumentedCommand) {
  SimulatorConfig c = SimulatorConfig::defaults(World::Tree);
  c.num_poses = 3000;
  c.num_landmarks = 100;
  c.p_landmark = 0.5;
  c.seed = 2024;
  const SimulatedDataset d = simulate(c);
  std::ostringstream g2o, tum, lms;
  write_g2o(g2o, d);
  write_tum(tum, d);
  write_landmarks(lms, d);
  const std::string dir = CPLSLAM_REPLAY_DATA_DIR;
  expect_same_text(g2o.str(), slurp(dir + "/tree_demo.g2o"), "tree_demo.g2o");
  expect_same_text(tum.str(), slurp(dir + "/tree_demo.tum"), "tree_demo.tum");
  expect_same_text(lms.str(), slurp(dir + "/tree_demo.landmarks.txt"), "tree_demo.landmarks.txt");
}

}  // namespace
}  // namespace cplslam::replay
