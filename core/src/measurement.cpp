// Weights from g2o information matrices and validated measurement builders.
#include "cplslam/measurement.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "cplslam/errors.h"

namespace cplslam {
namespace {

template <std::size_t N>
void require_finite(const std::array<double, N>& info) {
  for (double v : info) {
    if (!std::isfinite(v)) throw InvalidMeasurementError("non-finite value in information matrix");
  }
}

void require_finite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw InvalidMeasurementError(std::string("non-finite value in ") + name);
  }
}

[[noreturn]] void not_positive_definite() {
  throw InvalidMeasurementError("information matrix is not positive definite");
}

// Cholesky of a symmetric 2x2 [[a, b], [b, d]]: positive definite iff both
// pivots are positive (Sylvester's criterion, evaluated stably). Returns the
// determinant a d - b^2 computed as the product of the pivots.
double pd_det2(double a, double b, double d) {
  if (!(a > 0)) not_positive_definite();
  const double p2 = d - b * b / a;
  if (!(p2 > 0)) not_positive_definite();
  return a * p2;
}

}  // namespace

void require_weight_in_range(double weight, const char* name) {
  if (weight >= kMinWeight && weight <= kMaxWeight) return;  // (false for NaN)
  if (!std::isfinite(weight) || !(weight > 0))
    throw InvalidMeasurementError(std::string("weight ") + name + " must be positive and finite, got " +
                                  std::to_string(weight));
  char text[200];
  std::snprintf(text, sizeof text,
                "weight %s = %.3g is outside [%.0e, %.0e]: an information this %s cannot be solved in double "
                "precision next to ordinary measurements",
                name, weight, kMinWeight, kMaxWeight, weight > kMaxWeight ? "large" : "small");
  throw InvalidMeasurementError(text);
}

PoseWeights pose_weights_from_information(const std::array<double, 6>& info) {
  require_finite(info);
  // g2o order: I11 I12 I13 I22 I23 I33 over (x, y, theta).
  const double a = info[0], b = info[1], c = info[2], d = info[3], e = info[4], f = info[5];
  // Full 3x3 check via Cholesky pivots: the xy block first, then the theta pivot
  // f - [c e] Ixy^-1 [c e]^T (the Schur complement).
  const double det_xy = pd_det2(a, b, d);
  const double schur = f - (d * c * c - 2 * b * c * e + a * e * e) / det_xy;
  if (!(schur > 0)) not_positive_definite();
  // trace(Ixy^-1) = (a + d) / det_xy.
  const PoseWeights w{2 * f, 2 * det_xy / (a + d)};
  if (!std::isfinite(w.kappa) || !std::isfinite(w.tau) || !(w.kappa > 0) || !(w.tau > 0)) {
    throw InvalidMeasurementError("information matrix gives non-finite or zero weights");
  }
  require_weight_in_range(w.tau, "tau");
  require_weight_in_range(w.kappa, "kappa");
  return w;
}

double landmark_weight_from_information(const std::array<double, 3>& info) {
  require_finite(info);
  const double a = info[0], b = info[1], d = info[2];
  const double det = pd_det2(a, b, d);
  const double nu = 2 * det / (a + d);
  if (!std::isfinite(nu) || !(nu > 0)) {
    throw InvalidMeasurementError("information matrix gives a non-finite or zero weight");
  }
  require_weight_in_range(nu, "nu");
  return nu;
}

PoseMeasurement make_pose_measurement(PoseId from, PoseId to, double dx, double dy,
                                      double dtheta, const std::array<double, 6>& info) {
  if (from == to) throw InvalidMeasurementError("self-loop on pose " + std::to_string(from));
  require_finite(dx, "dx");
  require_finite(dy, "dy");
  require_finite(dtheta, "dtheta");
  const PoseWeights w = pose_weights_from_information(info);
  PoseMeasurement m;
  m.from = from;
  m.to = to;
  m.dx = dx;
  m.dy = dy;
  m.dtheta = dtheta;
  m.kappa = w.kappa;
  m.tau = w.tau;
  return m;
}

LandmarkMeasurement make_landmark_measurement(PoseId pose, LandmarkId landmark, double dx,
                                              double dy, const std::array<double, 3>& info) {
  // Pose and landmark ids live in separate key spaces, so pose == landmark is fine.
  require_finite(dx, "dx");
  require_finite(dy, "dy");
  LandmarkMeasurement m;
  m.pose = pose;
  m.landmark = landmark;
  m.dx = dx;
  m.dy = dy;
  m.nu = landmark_weight_from_information(info);
  return m;
}

}  // namespace cplslam
