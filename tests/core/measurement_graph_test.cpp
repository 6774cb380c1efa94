// Id compaction, validation and connectivity of MeasurementGraph.
#include "cplslam/measurement_graph.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "cplslam/errors.h"

namespace cplslam {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PoseMeasurement pose_edge(PoseId from, PoseId to) {
  return make_pose_measurement(from, to, 1, 0, 0, {1, 0, 0, 1, 0, 1});
}
LandmarkMeasurement landmark_edge(PoseId pose, LandmarkId lm) {
  return make_landmark_measurement(pose, lm, 1, 0, {1, 0, 1});
}

template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

TEST(MeasurementGraph, CompactsIdsInOrderOfFirstAppearance) {
  MeasurementGraph g;
  const PoseId big = std::numeric_limits<PoseId>::max();
  const PoseId small = std::numeric_limits<PoseId>::min();
  g.add_pose_measurement(pose_edge(1000, -5));
  g.add_pose_measurement(pose_edge(-5, big));
  g.add_pose_measurement(pose_edge(small, 1000));
  g.add_landmark_measurement(landmark_edge(big, 1000));  // same number as a pose id
  g.add_landmark_measurement(landmark_edge(-5, 3));
  g.add_landmark_measurement(landmark_edge(1000, 1000));

  ASSERT_EQ(g.num_poses(), 4u);
  ASSERT_EQ(g.num_landmarks(), 2u);
  EXPECT_EQ(g.pose_ids(), (std::vector<PoseId>{1000, -5, big, small}));
  EXPECT_EQ(g.landmark_ids(), (std::vector<LandmarkId>{1000, 3}));
  EXPECT_EQ(g.pose_index(1000), 0u);
  EXPECT_EQ(g.pose_index(-5), 1u);
  EXPECT_EQ(g.pose_index(big), 2u);
  EXPECT_EQ(g.pose_index(small), 3u);
  EXPECT_EQ(g.landmark_index(1000), 0u);
  EXPECT_EQ(g.landmark_index(3), 1u);
  EXPECT_FALSE(g.pose_index(3).has_value());
  EXPECT_FALSE(g.landmark_index(-5).has_value());
  EXPECT_EQ(g.pose_measurements().size(), 3u);
  EXPECT_EQ(g.landmark_measurements().size(), 3u);
  // Measurements keep the user's ids.
  EXPECT_EQ(g.pose_measurements()[1].from, -5);
  EXPECT_EQ(g.pose_measurements()[1].to, big);
  EXPECT_EQ(g.landmark_measurements()[0].landmark, 1000);
  // ... and their endpoints' compact indices, one edge per measurement.
  ASSERT_EQ(g.pose_edges().size(), 3u);
  ASSERT_EQ(g.landmark_edges().size(), 3u);
  for (std::size_t e = 0; e < 3; ++e) {
    EXPECT_EQ(g.pose_edges()[e].from, *g.pose_index(g.pose_measurements()[e].from)) << e;
    EXPECT_EQ(g.pose_edges()[e].to, *g.pose_index(g.pose_measurements()[e].to)) << e;
    EXPECT_EQ(g.landmark_edges()[e].pose, *g.pose_index(g.landmark_measurements()[e].pose)) << e;
    EXPECT_EQ(g.landmark_edges()[e].landmark, *g.landmark_index(g.landmark_measurements()[e].landmark)) << e;
  }
  EXPECT_EQ(g.landmark_edges()[2].landmark, 0u);  // landmark 1000, not pose 1000's index
}

TEST(MeasurementGraph, APoseEdgeKeepsTheUnitRotationOfItsMeasurement) {
  MeasurementGraph g;
  g.add_pose_measurement(make_pose_measurement(1, 2, 1, 0, 2.5, {1, 0, 0, 1, 0, 1}));
  EXPECT_NEAR(std::abs(g.pose_edges()[0].rotation - std::polar(1.0, 2.5)), 0, 1e-15);
}

TEST(MeasurementGraph, RejectsInvalidMeasurementsAndStaysUnchanged) {
  MeasurementGraph g;
  PoseMeasurement loop = pose_edge(1, 2);
  loop.to = 1;
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_pose_measurement(loop); }),
            "self-loop on pose 1");

  PoseMeasurement bad = pose_edge(1, 2);
  bad.dx = kNaN;
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_pose_measurement(bad); }),
            "non-finite value in dx");
  bad = pose_edge(1, 2);
  bad.dtheta = kNaN;
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_pose_measurement(bad); }),
            "non-finite value in dtheta");
  bad = pose_edge(1, 2);
  bad.kappa = 0;
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_pose_measurement(bad); }),
            "weight kappa must be positive and finite, got 0.000000");
  bad = pose_edge(1, 2);
  bad.tau = -1;
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_pose_measurement(bad); }),
            "weight tau must be positive and finite, got -1.000000");
  bad = pose_edge(1, 2);
  bad.tau = 2e12;  // a "fixed" constraint: beyond what double precision solves next to the rest
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_pose_measurement(bad); }),
            "weight tau = 2e+12 is outside [1e-09, 1e+12]: an information this large cannot be solved in double "
            "precision next to ordinary measurements");
  bad = pose_edge(1, 2);
  bad.kappa = 1e-10;
  EXPECT_NE(message_of<InvalidMeasurementError>([&] { g.add_pose_measurement(bad); }).find("this small"),
            std::string::npos);
  bad.kappa = kMinWeight;  // the range is inclusive
  EXPECT_NO_THROW(MeasurementGraph{}.add_pose_measurement(bad));

  LandmarkMeasurement lbad = landmark_edge(1, 2);
  lbad.nu = kNaN;
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_landmark_measurement(lbad); }).rfind(
                "weight nu must be positive and finite", 0),
            0u);
  lbad = landmark_edge(1, 2);
  lbad.dy = kNaN;
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.add_landmark_measurement(lbad); }),
            "non-finite value in dy");

  EXPECT_EQ(g.num_poses(), 0u);
  EXPECT_EQ(g.num_landmarks(), 0u);
  EXPECT_TRUE(g.pose_measurements().empty());
  EXPECT_TRUE(g.landmark_measurements().empty());
  EXPECT_TRUE(g.pose_edges().empty());
  EXPECT_TRUE(g.landmark_edges().empty());
}

TEST(MeasurementGraph, Guesses) {
  MeasurementGraph g;
  g.set_pose_guess(4, {1, 2, 0.5});
  g.set_landmark_guess(4, {3, 4});  // separate key space: no clash
  // A guess alone does not create a pose.
  EXPECT_EQ(g.num_poses(), 0u);
  EXPECT_EQ(g.num_landmarks(), 0u);
  ASSERT_EQ(g.pose_guesses().count(4), 1u);
  EXPECT_EQ(g.pose_guesses().at(4).theta, 0.5);
  EXPECT_EQ(g.landmark_guesses().at(4).y, 4);

  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.set_pose_guess(4, {0, 0, 0}); }),
            "duplicate initial guess for pose 4");
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.set_landmark_guess(4, {0, 0}); }),
            "duplicate initial guess for landmark 4");
  EXPECT_EQ(message_of<InvalidMeasurementError>([&] { g.set_pose_guess(5, {0, kNaN, 0}); }),
            "non-finite value in y");
  EXPECT_EQ(g.pose_guesses().at(4).x, 1);  // the first guess is kept
}

TEST(MeasurementGraph, FirstPosesKeepTheMeasurementsAmongThemTheirLandmarksAndGuesses) {
  // Poses 10, 11, 12, 13 in order of appearance; a loop closure 13 -> 10.
  MeasurementGraph g;
  g.add_pose_measurement(pose_edge(10, 11));
  g.add_landmark_measurement(landmark_edge(11, 7));
  g.add_pose_measurement(pose_edge(11, 12));
  g.add_landmark_measurement(landmark_edge(12, 8));
  g.add_pose_measurement(pose_edge(12, 13));
  g.add_pose_measurement(pose_edge(13, 10));
  g.add_landmark_measurement(landmark_edge(10, 8));
  g.set_pose_guess(12, {1, 2, 3});
  g.set_pose_guess(13, {4, 5, 6});
  g.set_landmark_guess(7, {1, 1});
  g.set_landmark_guess(8, {2, 2});

  const MeasurementGraph three = first_poses(g, 3);
  EXPECT_EQ(three.pose_ids(), (std::vector<PoseId>{10, 11, 12}));
  ASSERT_EQ(three.pose_measurements().size(), 2u);  // not 12 -> 13, not 13 -> 10
  EXPECT_EQ(three.pose_measurements()[1].to, 12);
  EXPECT_EQ(three.landmark_measurements().size(), 3u);  // pose 10 sees 8 after pose 13 came: kept
  EXPECT_EQ(three.pose_guesses().size(), 1u);
  EXPECT_EQ(three.pose_guesses().at(12).theta, 3);
  EXPECT_EQ(three.landmark_guesses().size(), 2u);

  const MeasurementGraph two = first_poses(g, 2);
  EXPECT_EQ(two.pose_measurements().size(), 1u);
  EXPECT_EQ(two.landmark_ids(), (std::vector<LandmarkId>{7, 8}));
  EXPECT_TRUE(two.pose_guesses().empty());
  EXPECT_EQ(two.landmark_guesses().count(8), 1u);

  EXPECT_EQ(first_poses(g, 4).pose_measurements().size(), 4u);
  EXPECT_EQ(first_poses(g, 0).num_poses(), 0u);
  EXPECT_EQ(message_of<std::invalid_argument>([&] { first_poses(g, 5); }), "first_poses: 5 of a graph of 4 poses");
}

TEST(MeasurementGraph, EmptyGraphIsNotSolvable) {
  MeasurementGraph g;
  EXPECT_TRUE(g.component_sizes().empty());
  EXPECT_EQ(message_of<EmptyGraphError>([&] { g.check_solvable(); }),
            "graph is empty: no pose measurements");
  g.set_pose_guess(0, {});
  EXPECT_THROW(g.check_solvable(), EmptyGraphError);
}

TEST(MeasurementGraph, ConnectedGraphIncludingLandmarks) {
  MeasurementGraph g;
  g.add_pose_measurement(pose_edge(0, 1));
  g.add_landmark_measurement(landmark_edge(0, 0));
  // Pose 2 is attached only through the landmark both poses see.
  g.add_landmark_measurement(landmark_edge(2, 0));
  EXPECT_EQ(g.component_sizes(), (std::vector<std::size_t>{4}));
  EXPECT_NO_THROW(g.check_solvable());
}

TEST(MeasurementGraph, DisconnectedGraphNamesComponentSizes) {
  MeasurementGraph g;
  for (PoseId i = 0; i < 4; ++i) g.add_pose_measurement(pose_edge(i, i + 1));  // 5 poses
  g.add_landmark_measurement(landmark_edge(2, 7));                              // + 1 landmark
  g.add_pose_measurement(pose_edge(10, 11));                                     // 2 poses
  g.add_landmark_measurement(landmark_edge(20, 3));                             // pose + landmark
  g.add_pose_measurement(pose_edge(30, 31));
  g.add_pose_measurement(pose_edge(31, 32));                                     // 3 poses

  EXPECT_EQ(g.component_sizes(), (std::vector<std::size_t>{6, 3, 2, 2}));
  try {
    g.check_solvable();
    FAIL() << "expected DisconnectedGraphError";
  } catch (const DisconnectedGraphError& e) {
    EXPECT_STREQ(e.what(),
                 "graph is disconnected: 4 components of sizes 6, 3, 2, 2 "
                 "(pose 30 is not connected to pose 0)");
    EXPECT_EQ(e.component_sizes(), (std::vector<std::size_t>{6, 3, 2, 2}));
  }

  // Joining everything makes it solvable.
  g.add_pose_measurement(pose_edge(4, 10));
  g.add_landmark_measurement(landmark_edge(11, 3));
  g.add_landmark_measurement(landmark_edge(32, 7));
  EXPECT_EQ(g.component_sizes(), (std::vector<std::size_t>{13}));
  EXPECT_NO_THROW(g.check_solvable());
}

TEST(MeasurementGraph, PoseSeenOnlyWithItsLandmarkIsAComponent) {
  MeasurementGraph g;
  g.add_pose_measurement(pose_edge(0, 1));
  g.add_pose_measurement(pose_edge(1, 2));
  g.add_landmark_measurement(landmark_edge(9, 4));
  EXPECT_EQ(message_of<DisconnectedGraphError>([&] { g.check_solvable(); }),
            "graph is disconnected: 2 components of sizes 3, 2 (pose 9 is not connected to pose 0)");
}

TEST(MeasurementGraph, ManyComponentsAreSummarized) {
  MeasurementGraph g;
  for (PoseId i = 0; i < 25; ++i) g.add_pose_measurement(pose_edge(2 * i, 2 * i + 1));
  const std::string msg = message_of<DisconnectedGraphError>([&] { g.check_solvable(); });
  std::string expected = "graph is disconnected: 25 components of sizes 2";
  for (int i = 1; i < 20; ++i) expected += ", 2";
  expected += ", ... (5 more) (pose 2 is not connected to pose 0)";
  EXPECT_EQ(msg, expected);
  EXPECT_EQ(g.component_sizes().size(), 25u);
}

}  // namespace
}  // namespace cplslam
