#include "objective.h"

#include <stdexcept>

#include "cplslam/solver.h"

namespace cplslam {

// F of (MLE): sum kappa |z_j - z_i z~_ij|^2 + tau |c_j - c_i - z_i c~_ij|^2
//           + sum nu |s_l - c_i - z_i s~_il|^2, summed directly (Eq. 9).
double evaluate_objective(const MeasurementGraph& graph, const std::vector<Complex>& c, const std::vector<Complex>& z,
                          const std::vector<Complex>& s) {
  if (c.size() != graph.num_poses() || z.size() != graph.num_poses() || s.size() != graph.num_landmarks())
    throw std::invalid_argument("evaluate_objective: solution size does not match the graph");
  double f = 0;
  const auto& pm = graph.pose_measurements();
  const auto& pe = graph.pose_edges();
  for (std::size_t e = 0; e < pm.size(); ++e) {
    const PoseMeasurement& m = pm[e];
    const std::size_t i = pe[e].from, j = pe[e].to;
    f += m.kappa * std::norm(z[j] - z[i] * pe[e].rotation);
    f += m.tau * std::norm(c[j] - c[i] - z[i] * Complex(m.dx, m.dy));
  }
  const auto& lm = graph.landmark_measurements();
  const auto& le = graph.landmark_edges();
  for (std::size_t e = 0; e < lm.size(); ++e) {
    const LandmarkMeasurement& m = lm[e];
    const std::size_t i = le[e].pose;
    f += m.nu * std::norm(s[le[e].landmark] - c[i] - z[i] * Complex(m.dx, m.dy));
  }
  return f;
}

double evaluate_objective(const MeasurementGraph& graph, const std::vector<Pose2>& poses,
                          const std::vector<Point2>& landmarks) {
  if (poses.size() != graph.num_poses() || landmarks.size() != graph.num_landmarks())
    throw std::invalid_argument("evaluate_objective: solution size does not match the graph");
  std::vector<Complex> c(poses.size()), z(poses.size()), s(landmarks.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    c[k] = poses[k].c();
    z[k] = poses[k].z();
  }
  for (std::size_t l = 0; l < landmarks.size(); ++l) s[l] = {landmarks[l].x, landmarks[l].y};
  return evaluate_objective(graph, c, z, s);
}

}  // namespace cplslam
