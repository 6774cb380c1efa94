#include <stdexcept>

#include "cplslam/solver.h"

namespace cplslam {

// F of (MLE): sum kappa |z_j - z_i z~_ij|^2 + tau |c_j - c_i - z_i c~_ij|^2
//           + sum nu |s_l - c_i - z_i s~_il|^2, summed directly.
double evaluate_objective(const MeasurementGraph& graph, const std::vector<Pose2>& poses,
                          const std::vector<Point2>& landmarks) {
  if (poses.size() != graph.num_poses() || landmarks.size() != graph.num_landmarks())
    throw std::invalid_argument("evaluate_objective: solution size does not match the graph");
  double f = 0;
  for (const PoseMeasurement& m : graph.pose_measurements()) {
    const Pose2& pi = poses[*graph.pose_index(m.from)];
    const Pose2& pj = poses[*graph.pose_index(m.to)];
    const Complex zi = pi.z(), zj = pj.z();
    f += m.kappa * std::norm(zj - zi * std::polar(1.0, m.dtheta));
    f += m.tau * std::norm(pj.c() - pi.c() - zi * Complex(m.dx, m.dy));
  }
  for (const LandmarkMeasurement& m : graph.landmark_measurements()) {
    const Pose2& pi = poses[*graph.pose_index(m.pose)];
    const Point2& s = landmarks[*graph.landmark_index(m.landmark)];
    f += m.nu * std::norm(Complex(s.x, s.y) - pi.c() - pi.z() * Complex(m.dx, m.dy));
  }
  return f;
}

}  // namespace cplslam
