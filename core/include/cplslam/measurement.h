// Measurements of the planar SLAM model, Eq. (10) of the CPL-SLAM paper.
// Ids are the user's: arbitrary 64-bit integers, in two separate key spaces
// (pose ids and landmark ids may coincide).
#pragma once

#include <array>
#include <cstdint>

namespace cplslam {

using PoseId = std::int64_t;
using LandmarkId = std::int64_t;

// Relative pose of `to` seen from `from`: rho_ij = rho_i^{-1} (.) rho_j,
// c~_ij = dx + i dy, z~_ij = exp(i dtheta). Odometry and loop closures alike.
struct PoseMeasurement {
  PoseId from = 0;
  PoseId to = 0;
  double dx = 0, dy = 0, dtheta = 0;
  double kappa = 0;  // rotational weight (Eq. 10b)
  double tau = 0;    // translational weight (Eq. 10a)
};

// Position of a landmark in the frame of a pose: s~_ij = z_i^* (s_j - c_i).
struct LandmarkMeasurement {
  PoseId pose = 0;
  LandmarkId landmark = 0;
  double dx = 0, dy = 0;
  double nu = 0;  // positional weight (Eq. 10c)
};

// The weights a measurement may have. Double precision solves and certifies
// a graph only while its weights stay within ~1e12 of each other (one loop
// closure weighted 1e16 times the rest left Lambda numerically singular,
// 1e10 times left the bound 7.7e-4 below F); a weight 2 / sigma^2 outside
// this range means sigma below about a micrometre / microradian or above
// 45 km: a front-end's "fixed" or "unknown" rather than a measurement.
constexpr double kMinWeight = 1e-9;
constexpr double kMaxWeight = 1e12;

// Throws InvalidMeasurementError naming `name` unless kMinWeight <= weight
// <= kMaxWeight (a non-finite or non-positive weight included).
void require_weight_in_range(double weight, const char* name);

// The paper's isotropic reduction of a g2o information matrix. The 3x3
// pose information is in g2o upper-triangular order (xx, xy, xt, yy, yt, tt);
// the 2x2 landmark information is (xx, xy, yy).
//   kappa = 2 I_tt,  tau = 2 / trace(I_xy^-1),  nu = 2 / trace(I^-1).
// Throw InvalidMeasurementError if the matrix is not finite or not positive
// definite (Sylvester's criterion on the full matrix), or if a weight is out
// of range (require_weight_in_range).
struct PoseWeights {
  double kappa, tau;
};
PoseWeights pose_weights_from_information(const std::array<double, 6>& info);
double landmark_weight_from_information(const std::array<double, 3>& info);

// Builds and validates a measurement from raw values plus g2o information.
// Throws InvalidMeasurementError on non-finite values, a non-positive-definite
// information matrix or a self-loop.
PoseMeasurement make_pose_measurement(PoseId from, PoseId to, double dx, double dy,
                                      double dtheta, const std::array<double, 6>& info);
LandmarkMeasurement make_landmark_measurement(PoseId pose, LandmarkId landmark, double dx,
                                              double dy, const std::array<double, 3>& info);

}  // namespace cplslam
