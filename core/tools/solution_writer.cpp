#include "solution_writer.h"

#include <cmath>
#include <iomanip>
#include <limits>
#include <string>
#include <vector>

#include "json_text.h"

namespace cplslam {
namespace {

// Full precision: round-trips every double.
constexpr int kDigits = std::numeric_limits<double>::max_digits10;

void write_numbers(std::ostream& out, const std::vector<double>& xs) {
  out << '[';
  for (std::size_t i = 0; i < xs.size(); ++i) out << (i > 0 ? "," : "") << json_number(xs[i]);
  out << ']';
}

void write_exactness(std::ostream& out, const ExactnessReport& r, double seconds) {
  const auto key = [&out](const char* name) { out << ",\"" << name << "\":"; };
  out << ",\"exactness\":{\"verdict\":" << json_string(to_string(r.verdict));
  key("reason"); out << json_string(r.reason);
  key("y_singular_values"); write_numbers(out, r.y_singular_values);
  key("s_eigenvalues"); write_numbers(out, r.s_eigenvalues);
  key("null_dimension"); out << r.null_dimension;
  key("null_gap"); out << json_number(r.null_gap);
  key("uniqueness_conditioning"); out << json_number(r.uniqueness_conditioning);
  key("optimum_eigenvalues"); write_numbers(out, r.optimum_eigenvalues);
  key("optimum_rank"); out << r.optimum_rank;
  key("distance_to_optimum"); out << json_number(r.distance_to_optimum);
  key("seconds"); out << seconds;
  out << '}';
}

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
                        double time_parse, double time_total, const ExactnessReport* exactness,
                        double time_exactness) {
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
      << ",\"total\":" << time_total << '}';
  if (exactness != nullptr) write_exactness(out, *exactness, time_exactness);
  out << "}\n";
}

}  // namespace cplslam
