// Weights from g2o information matrices and measurement validation.
#include "cplslam/measurement.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "cplslam/errors.h"

namespace cplslam {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// what() of the InvalidMeasurementError thrown by f ("" and a failure if none).
template <class F>
std::string invalid_message(F&& f) {
  try {
    f();
  } catch (const InvalidMeasurementError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InvalidMeasurementError";
  return "";
}

TEST(PoseWeights, DiagonalInformation) {
  // g2o order I11 I12 I13 I22 I23 I33.
  const PoseWeights w = pose_weights_from_information({100, 0, 0, 500, 0, 250});
  EXPECT_DOUBLE_EQ(w.kappa, 500.0);                     // 2 I_tt
  EXPECT_DOUBLE_EQ(w.tau, 2.0 / (1.0 / 100 + 1.0 / 500));  // 2 / trace(I_xy^-1)
}

TEST(PoseWeights, CorrelatedInformationMatchesDenseInverse) {
  const std::array<double, 6> info{4.0, 1.0, 0.5, 3.0, -0.2, 10.0};
  Eigen::Matrix3d I;
  I << 4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 10.0;
  ASSERT_EQ(I.llt().info(), Eigen::Success);
  const PoseWeights w = pose_weights_from_information(info);
  EXPECT_DOUBLE_EQ(w.kappa, 2 * I(2, 2));
  const double tr = I.topLeftCorner<2, 2>().inverse().trace();
  EXPECT_NEAR(w.tau, 2.0 / tr, 1e-12 * w.tau);
}

TEST(PoseWeights, RejectsNonPositiveDefinite) {
  const std::string msg = "information matrix is not positive definite";
  // Indefinite xy block.
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({1, 2, 0, 1, 0, 1}); }), msg);
  // Negative or zero theta information.
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({1, 0, 0, 1, 0, -1}); }), msg);
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({1, 0, 0, 1, 0, 0}); }), msg);
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({0, 0, 0, 0, 0, 0}); }), msg);
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({-1, 0, 0, 1, 0, 1}); }), msg);
  // Positive diagonal and positive definite xy block, but the full 3x3 matrix
  // is indefinite: only a check on the whole matrix catches this.
  {
    Eigen::Matrix3d I;
    I << 1, 0, 0.9, 0, 1, 0.9, 0.9, 0.9, 1;
    // Positive diagonal, negative determinant: an odd number of negative
    // eigenvalues (and no general eigensolver, which costs 20 s to compile).
    ASSERT_LT(I.determinant(), 0);
  }
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({1, 0, 0.9, 1, 0.9, 1}); }), msg);
}

TEST(PoseWeights, RejectsNonFinite) {
  const std::string msg = "non-finite value in information matrix";
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({kNaN, 0, 0, 1, 0, 1}); }), msg);
  EXPECT_EQ(invalid_message([] { pose_weights_from_information({1, 0, 0, 1, 0, kInf}); }), msg);
}

TEST(LandmarkWeight, Values) {
  EXPECT_DOUBLE_EQ(landmark_weight_from_information({4, 0, 4}), 4.0);
  Eigen::Matrix2d I;
  I << 5.0, -1.5, -1.5, 2.0;
  EXPECT_NEAR(landmark_weight_from_information({5.0, -1.5, 2.0}), 2.0 / I.inverse().trace(),
              1e-12);
}

TEST(LandmarkWeight, RejectsBadInformation) {
  EXPECT_EQ(invalid_message([] { landmark_weight_from_information({1, 2, 1}); }),
            "information matrix is not positive definite");
  EXPECT_EQ(invalid_message([] { landmark_weight_from_information({1, 0, 0}); }),
            "information matrix is not positive definite");
  EXPECT_EQ(invalid_message([] { landmark_weight_from_information({1, kNaN, 1}); }),
            "non-finite value in information matrix");
}

TEST(MakePoseMeasurement, CopiesValuesAndWeights) {
  const PoseMeasurement m =
      make_pose_measurement(-3, 1LL << 40, 1.5, -2.5, 0.25, {100, 0, 0, 500, 0, 250});
  EXPECT_EQ(m.from, -3);
  EXPECT_EQ(m.to, 1LL << 40);
  EXPECT_EQ(m.dx, 1.5);
  EXPECT_EQ(m.dy, -2.5);
  EXPECT_EQ(m.dtheta, 0.25);
  EXPECT_DOUBLE_EQ(m.kappa, 500.0);
  EXPECT_DOUBLE_EQ(m.tau, 2.0 / (1.0 / 100 + 1.0 / 500));
}

TEST(MakePoseMeasurement, RejectsBadValues) {
  const std::array<double, 6> ok{1, 0, 0, 1, 0, 1};
  EXPECT_EQ(invalid_message([&] { make_pose_measurement(7, 7, 0, 0, 0, ok); }),
            "self-loop on pose 7");
  EXPECT_EQ(invalid_message([&] { make_pose_measurement(1, 2, kNaN, 0, 0, ok); }),
            "non-finite value in dx");
  EXPECT_EQ(invalid_message([&] { make_pose_measurement(1, 2, 0, -kInf, 0, ok); }),
            "non-finite value in dy");
  EXPECT_EQ(invalid_message([&] { make_pose_measurement(1, 2, 0, 0, kInf, ok); }),
            "non-finite value in dtheta");
  EXPECT_EQ(invalid_message([] { make_pose_measurement(1, 2, 0, 0, 0, {1, 0, 0, 1, 0, -1}); }),
            "information matrix is not positive definite");
}

TEST(MakeLandmarkMeasurement, SeparateKeySpaces) {
  // Pose 5 observing landmark 5 is not a self-loop.
  const LandmarkMeasurement m = make_landmark_measurement(5, 5, 1.0, 2.0, {4, 0, 4});
  EXPECT_EQ(m.pose, 5);
  EXPECT_EQ(m.landmark, 5);
  EXPECT_EQ(m.dx, 1.0);
  EXPECT_EQ(m.dy, 2.0);
  EXPECT_DOUBLE_EQ(m.nu, 4.0);
}

TEST(MakeLandmarkMeasurement, RejectsBadValues) {
  EXPECT_EQ(invalid_message([] { make_landmark_measurement(1, 2, kNaN, 0, {1, 0, 1}); }),
            "non-finite value in dx");
  EXPECT_EQ(invalid_message([] { make_landmark_measurement(1, 2, 0, kInf, {1, 0, 1}); }),
            "non-finite value in dy");
  EXPECT_EQ(invalid_message([] { make_landmark_measurement(1, 2, 0, 0, {1, 3, 1}); }),
            "information matrix is not positive definite");
}

}  // namespace
}  // namespace cplslam
