#include "solution_writer.h"

#include <cmath>
#include <iomanip>
#include <limits>

namespace cplslam {
namespace {

// Full precision: round-trips every double.
constexpr int kDigits = std::numeric_limits<double>::max_digits10;

}  // namespace

void write_g2o_vertices(std::ostream& out, const Solution& s) {
  out << std::setprecision(kDigits);
  for (std::size_t k = 0; k < s.poses.size(); ++k)
    out << "VERTEX_SE2 " << s.pose_ids[k] << ' ' << s.poses[k].x << ' ' << s.poses[k].y << ' '
        << s.poses[k].theta << '\n';
  for (std::size_t l = 0; l < s.landmarks.size(); ++l)
    out << "VERTEX_XY " << s.landmark_ids[l] << ' ' << s.landmarks[l].x << ' ' << s.landmarks[l].y << '\n';
}

void write_tum_trajectory(std::ostream& out, const Solution& s) {
  // TUM: timestamp tx ty tz qx qy qz qw; a planar yaw is a rotation about z.
  out << std::setprecision(kDigits);
  for (std::size_t k = 0; k < s.poses.size(); ++k) {
    const double half = s.poses[k].theta / 2;
    out << s.pose_ids[k] << ' ' << s.poses[k].x << ' ' << s.poses[k].y << " 0 0 0 " << std::sin(half)
        << ' ' << std::cos(half) << '\n';
  }
}

void write_json_summary(std::ostream& out, const MeasurementGraph& g, const Solution& s,
                        double time_parse, double time_total) {
  const Certificate& c = s.certificate;
  const SolveStatistics& st = s.stats;
  out << std::setprecision(kDigits) << "{\"n_poses\":" << g.num_poses()
      << ",\"n_landmarks\":" << g.num_landmarks() << ",\"m_pose\":" << g.pose_measurements().size()
      << ",\"m_landmark\":" << g.landmark_measurements().size() << ",\"objective\":" << c.objective
      << ",\"lower_bound\":" << c.lower_bound << ",\"relative_gap\":" << c.relative_gap
      << ",\"eta\":" << c.eta << ",\"lambda_min\":" << c.lambda_min << ",\"rank\":" << c.rank
      << ",\"certified\":" << (c.certified ? "true" : "false")
      << ",\"iterations\":{\"rtr\":" << st.rtr_iterations << ",\"tcg\":" << st.tcg_iterations
      << ",\"rank_escalations\":" << st.rank_escalations
      << ",\"data_matrix_products\":" << st.data_matrix_products << "}"
      << ",\"times\":{\"parse\":" << time_parse << ",\"build\":" << st.time_build
      << ",\"init\":" << st.time_init << ",\"optimize\":" << st.time_optimize
      << ",\"certify\":" << st.time_certify << ",\"recover\":" << st.time_recover
      << ",\"total\":" << time_total << "}}\n";
}

}  // namespace cplslam
