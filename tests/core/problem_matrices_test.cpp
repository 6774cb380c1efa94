// update_problem_matrices(): growing kept matrices by the new measurements
// gives exactly what assembling the grown graph in the same order gives.
#include "problem_matrices.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_graphs.h"

namespace cplslam {
namespace {

template <typename Scalar>
void expect_same_matrix(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SpIndex>& a,
                        const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SpIndex>& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  ASSERT_EQ(a.nonZeros(), b.nonZeros()) << what;
  for (SpIndex c = 0; c <= a.cols(); ++c) ASSERT_EQ(a.outerIndexPtr()[c], b.outerIndexPtr()[c]) << what << " column " << c;
  double largest = 0;
  for (SpIndex k = 0; k < b.nonZeros(); ++k) largest = std::max(largest, std::abs(b.valuePtr()[k]));
  for (SpIndex k = 0; k < a.nonZeros(); ++k) {
    ASSERT_EQ(a.innerIndexPtr()[k], b.innerIndexPtr()[k]) << what << " entry " << k;
    EXPECT_LE(std::abs(a.valuePtr()[k] - b.valuePtr()[k]), 1e-14 * largest) << what << " entry " << k;
  }
}

void expect_same(const ProblemMatrices& a, const ProblemMatrices& b) {
  EXPECT_EQ(a.num_poses, b.num_poses);
  EXPECT_EQ(a.num_landmarks, b.num_landmarks);
  EXPECT_EQ(a.num_pose_measurements, b.num_pose_measurements);
  EXPECT_EQ(a.num_landmark_measurements, b.num_landmark_measurements);
  EXPECT_EQ(a.node_order, b.node_order);
  EXPECT_EQ(a.beta_pinv, b.beta_pinv);
  EXPECT_EQ(a.augmented_pinv, b.augmented_pinv);
  expect_same_matrix(a.lambda_upper, b.lambda_upper, "Lambda");
  expect_same_matrix(a.theta, b.theta, "Theta");
  expect_same_matrix(a.q, b.q, "Q");
  expect_same_matrix(a.augmented_upper, b.augmented_upper, "K");
  EXPECT_DOUBLE_EQ(a.scale, b.scale);
  EXPECT_EQ(a.lambda_symbolic.parent, b.lambda_symbolic.parent);
  EXPECT_EQ(a.lambda_symbolic.column_counts, b.lambda_symbolic.column_counts);
  EXPECT_EQ(a.augmented_symbolic.parent, b.augmented_symbolic.parent);
  EXPECT_EQ(a.augmented_symbolic.column_counts, b.augmented_symbolic.column_counts);
  EXPECT_DOUBLE_EQ(a.augmented_symbolic.flops, b.augmented_symbolic.flops);
  for (const auto* sym : {&a.lambda_symbolic, &a.augmented_symbolic}) {
    const CholeskySymbolic& other = sym == &a.lambda_symbolic ? b.lambda_symbolic : b.augmented_symbolic;
    EXPECT_EQ(sym->row_start, other.row_start);
    EXPECT_EQ(sym->row_columns, other.row_columns);
    EXPECT_EQ(sym->row_offsets, other.row_offsets);
  }
}

// The graph of `s` as an online front-end sends it: pose by pose, each step
// with the measurements whose newest pose it is, up to pose `last`.
MeasurementGraph online_prefix(const MeasurementGraph& full, std::size_t last) {
  MeasurementGraph g;
  for (std::size_t k = 0; k <= last; ++k) {
    for (const PoseMeasurement& m : full.pose_measurements())
      if (std::max(*full.pose_index(m.from), *full.pose_index(m.to)) == k) g.add_pose_measurement(m);
    for (const LandmarkMeasurement& m : full.landmark_measurements())
      if (*full.pose_index(m.pose) == k) g.add_landmark_measurement(m);
  }
  return g;
}

// `order` followed by the graph's nodes it lacks: new landmarks, then new
// poses (as IncrementalSolver extends it).
NodeOrder extended(NodeOrder order, const ProblemMatrices& p, const MeasurementGraph& g) {
  for (std::size_t l = p.num_landmarks; l < g.num_landmarks(); ++l) order.push_back(landmark_node(l));
  for (std::size_t k = p.num_poses; k < g.num_poses(); ++k) order.push_back(static_cast<long>(k));
  return order;
}

TEST(ProblemMatrices, GrowingByNewMeasurementsEqualsAssemblingTheGrownGraph) {
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 5));
  // Steps that add poses, landmarks (which shift every pose's natural beta
  // row) and loop closures to old poses, one at a time and several at once.
  for (const std::size_t last : {6u, 7u, 13u, 14u, 20u, 35u}) {
    const MeasurementGraph g = online_prefix(s.graph, last);
    const NodeOrder order = extended(kept.node_order, kept, g);
    EXPECT_TRUE(update_problem_matrices(g, &order, &kept)) << last;
    expect_same(kept, build_problem_matrices(g, &order));
  }
  EXPECT_GT(kept.num_landmarks, 0u);
}

TEST(ProblemMatrices, AnOnlineStreamOnlyEverExtendsTheSymbolicAnalyses) {
  // Pose by pose, each step's measurements all touch its new pose (placed
  // last), so no old column of Lambda or K grows: not even the first
  // measurement from a pose, whose Theta(c_k, z_k) entry exists from the
  // start (a structural zero).
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 5));
  EXPECT_FALSE(kept.symbolic_extended);  // nothing to extend
  for (std::size_t last = 6; last < 36; ++last) {
    const MeasurementGraph g = online_prefix(s.graph, last);
    const NodeOrder order = extended(kept.node_order, kept, g);
    ASSERT_TRUE(update_problem_matrices(g, &order, &kept)) << last;
    EXPECT_TRUE(kept.symbolic_extended) << "step " << last;
    expect_same(kept, build_problem_matrices(g, &order));
  }
  EXPECT_GT(kept.num_landmarks, 0u);
}

TEST(ProblemMatrices, GrowingInPlaceEqualsGrowingACopy) {
  // Pose by pose in the extended order, in place: the same matrices and
  // analyses as assembling the grown graph (or growing a copy).
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 5));
  for (std::size_t last = 6; last < 36; ++last) {
    const MeasurementGraph g = online_prefix(s.graph, last);
    const NodeOrder order = extended(kept.node_order, kept, g);
    ASSERT_TRUE(grow_problem_matrices_in_place(&kept, g, &order)) << last;
    EXPECT_TRUE(kept.symbolic_extended) << last;
    expect_same(kept, build_problem_matrices(g, &order));
  }
  // Not in place (false, unchanged): without an order that extends the kept
  // one, and for a measurement between two old poses (an old column grows).
  MeasurementGraph g = online_prefix(s.graph, 35);
  const ProblemMatrices copy = kept;
  EXPECT_FALSE(grow_problem_matrices_in_place(&kept, g, nullptr));
  PoseMeasurement late = g.pose_measurements().front();
  late.from = g.pose_ids()[2];
  late.to = g.pose_ids()[30];
  g.add_pose_measurement(late);
  const NodeOrder same = kept.node_order;
  EXPECT_FALSE(grow_problem_matrices_in_place(&kept, g, &same));
  expect_same(kept, copy);
  EXPECT_FALSE(grow_problem_matrices_in_place(&kept, online_prefix(s.graph, 4), &same));  // not a prefix
  ProblemMatrices empty;
  EXPECT_FALSE(grow_problem_matrices_in_place(&empty, g, &same));
}

TEST(ProblemMatrices, AnOrderWhoseFactorWouldNeedTooManyFlopsGivesWayToAmds) {
  // A burst (30 poses appended to the order of the first 5), grown with a
  // limit on the augmented factor's flops in that order: just above it the
  // order is kept; below it the matrices are AMD's, as if assembled anew.
  const auto s = testing::square_loops(12, 3, 0.05, 0.02, true);
  const ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 5));
  const MeasurementGraph g = online_prefix(s.graph, 35);
  const NodeOrder order = extended(kept.node_order, kept, g);
  const ProblemMatrices in_order = build_problem_matrices(g, &order);
  const ProblemMatrices amd = build_problem_matrices(g);
  ASSERT_NE(in_order.node_order, amd.node_order);
  const double flops = in_order.augmented_symbolic.flops;
  for (const bool in_place : {false, true}) {
    SCOPED_TRACE(in_place ? "in place" : "into a copy");
    for (const double limit : {flops, flops - 1}) {
      SCOPED_TRACE(limit);
      ProblemMatrices grown;
      if (in_place) {
        grown = kept;
        ASSERT_TRUE(grow_problem_matrices_in_place(&grown, g, &order, limit));
      } else {
        ASSERT_TRUE(grow_problem_matrices(kept, g, &order, &grown, limit));
      }
      EXPECT_EQ(grown.fell_back_to_amd, limit < flops);
      expect_same(grown, limit < flops ? amd : in_order);
      // Grown on from AMD's order: the flag tells of the last grow only.
      const MeasurementGraph next = online_prefix(s.graph, 36);
      const NodeOrder next_order = extended(grown.node_order, grown, next);
      ASSERT_TRUE(grow_problem_matrices_in_place(&grown, next, &next_order));
      EXPECT_FALSE(grown.fell_back_to_amd);
    }
  }
}

TEST(ProblemMatrices, AMeasurementBetweenOldPosesIsAddedToTheKeptColumns) {
  const auto s = testing::square_loops(10, 2, 0.05, 0.02, true);
  MeasurementGraph g = online_prefix(s.graph, 19);
  ProblemMatrices kept = build_problem_matrices(g);
  // A late loop closure between two solved poses and a second sighting of
  // an old landmark from an old pose: new entries inside the old block.
  PoseMeasurement late = g.pose_measurements().front();
  late.from = g.pose_ids()[2];
  late.to = g.pose_ids()[15];
  g.add_pose_measurement(late);
  LandmarkMeasurement again = g.landmark_measurements().front();
  again.pose = g.pose_ids()[11];
  g.add_landmark_measurement(again);
  const NodeOrder order = kept.node_order;
  const std::size_t before = static_cast<std::size_t>(kept.augmented_upper.nonZeros());
  EXPECT_TRUE(update_problem_matrices(g, &order, &kept));
  EXPECT_FALSE(kept.symbolic_extended);  // old columns grew: analyzed afresh
  EXPECT_GT(static_cast<std::size_t>(kept.augmented_upper.nonZeros()), before);
  expect_same(kept, build_problem_matrices(g, &order));
}

TEST(ProblemMatrices, InAnotherOrderTheKeptEntriesMoveToTheNewRows) {
  const auto s = testing::square_loops(10, 2, 0.05, 0.02, true);
  ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 3));
  const MeasurementGraph g = online_prefix(s.graph, 16);
  ASSERT_GT(g.num_landmarks(), kept.num_landmarks);  // natural rows shift too
  // Not an extension: every node in reverse.
  NodeOrder reversed;
  for (std::size_t k = g.num_poses(); k-- > 0;) reversed.push_back(static_cast<long>(k));
  for (std::size_t l = g.num_landmarks(); l-- > 0;) reversed.push_back(landmark_node(l));
  EXPECT_TRUE(update_problem_matrices(g, &reversed, &kept));
  expect_same(kept, build_problem_matrices(g, &reversed));
  // AMD's order for the grown graph.
  const MeasurementGraph grown = online_prefix(s.graph, 19);
  EXPECT_TRUE(update_problem_matrices(grown, nullptr, &kept));
  expect_same(kept, build_problem_matrices(grown));
  // Nothing new: kept as is.
  const NodeOrder same = kept.node_order;
  EXPECT_TRUE(update_problem_matrices(grown, &same, &kept));
  expect_same(kept, build_problem_matrices(grown, &same));
}

TEST(ProblemMatrices, AssemblesEverythingWhenTheKeptMatricesAreNotOfAPrefix) {
  const auto s = testing::square_loops(10, 2, 0.05, 0.02, false);
  ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 15));
  const MeasurementGraph smaller = online_prefix(s.graph, 10);
  EXPECT_FALSE(update_problem_matrices(smaller, nullptr, &kept));
  expect_same(kept, build_problem_matrices(smaller));
  ProblemMatrices none;
  EXPECT_FALSE(update_problem_matrices(smaller, nullptr, &none));
  expect_same(none, build_problem_matrices(smaller));
}

TEST(ProblemMatrices, AnOrderThatIsNotAPermutationLeavesTheKeptMatricesUnchanged) {
  const auto s = testing::square_loops(10, 2, 0.05, 0.02, false);
  ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 10));
  const ProblemMatrices copy = kept;
  const MeasurementGraph g = online_prefix(s.graph, 12);
  NodeOrder bad = extended(kept.node_order, kept, g);
  bad.back() = bad.front();  // a node twice, another missing
  EXPECT_THROW(update_problem_matrices(g, &bad, &kept), std::invalid_argument);
  expect_same(kept, copy);
}

TEST(ProblemMatrices, GrowingIntoAnotherObjectLeavesTheKeptOneAsItWas) {
  const auto s = testing::square_loops(10, 2, 0.05, 0.02, true);
  const ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 8));
  const ProblemMatrices copy = kept;
  const MeasurementGraph g = online_prefix(s.graph, 14);
  const NodeOrder order = extended(kept.node_order, kept, g);
  EXPECT_FALSE(is_up_to_date(kept, g, &order));
  ProblemMatrices grown;
  EXPECT_TRUE(grow_problem_matrices(kept, g, &order, &grown));
  expect_same(grown, build_problem_matrices(g, &order));
  expect_same(kept, copy);
  EXPECT_TRUE(is_up_to_date(grown, g, &order));
  EXPECT_FALSE(is_up_to_date(grown, g, nullptr));  // (AMD asked for)
  EXPECT_THROW(grow_problem_matrices(grown, g, &order, &grown), std::logic_error);
}

TEST(ProblemMatrices, AmdOrderFromTheMatricesIsTheGraphsAndReorderingMovesTheEntries) {
  // The background re-ordering sees only the matrices: the node graph read
  // off Q and Theta must give AMD the same input as the measurement graph,
  // with and without landmarks (node numbers n + l), so the order and
  // everything re-assembled in it are the same.
  for (const bool landmarks : {false, true}) {
    const auto s = testing::square_loops(12, 3, 0.05, 0.02, landmarks);
    const MeasurementGraph g = online_prefix(s.graph, 30);
    ProblemMatrices kept = build_problem_matrices(online_prefix(s.graph, 5));
    for (std::size_t last = 6; last <= 30; ++last) {  // grown in the extended order, as streamed
      const MeasurementGraph gl = online_prefix(s.graph, last);
      const NodeOrder order = extended(kept.node_order, kept, gl);
      update_problem_matrices(gl, &order, &kept);
    }
    const NodeOrder amd = amd_node_order(kept);
    EXPECT_EQ(amd, amd_node_order(g)) << landmarks;
    EXPECT_NE(amd, kept.node_order) << landmarks;  // (else nothing moves)
    const ProblemMatrices reordered = reordered_problem_matrices(kept, amd);
    expect_same(reordered, build_problem_matrices(g));
    EXPECT_FALSE(reordered.symbolic_extended);
  }
}

TEST(AugmentedMatrix, KeepsTheShiftApartAndWritesItIntoACopy) {
  // shifted_upper() (CHOLMOD's input) is K's upper triangle plus the shift on
  // the rotations' diagonal; diagonal_shift() has it row by row, zero on the
  // translations and landmarks.
  const auto s = testing::square_loops(6, 2, 0.05, 0.02, true);
  const ProblemMatrices p = build_problem_matrices(s.graph);
  AugmentedMatrix k(p);
  Eigen::VectorXd d(static_cast<Eigen::Index>(p.num_poses));
  for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = 0.5 + static_cast<double>(i);
  k.set_shift(d);
  const Eigen::VectorXd& shift = k.diagonal_shift();
  ASSERT_EQ(static_cast<std::size_t>(shift.size()), p.num_beta + p.num_poses);
  for (std::size_t i = 0; i < p.num_beta; ++i) EXPECT_EQ(shift(k.row(i)), 0.0) << i;
  for (std::size_t z = 0; z < p.num_poses; ++z) EXPECT_EQ(shift(k.rotation_row(z)), d(static_cast<Eigen::Index>(z))) << z;
  Eigen::MatrixXcd expected = Eigen::MatrixXcd(p.augmented_upper);
  expected.diagonal() += shift.cast<std::complex<double>>();
  EXPECT_EQ(Eigen::MatrixXcd(k.shifted_upper()), expected);
  EXPECT_EQ(&k.permuted_upper(), &p.augmented_upper);  // no copy
  try {
    k.set_shift(Eigen::VectorXd::Zero(3));
    FAIL() << "a shift of the wrong size was taken";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("3 shifts for"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cplslam
