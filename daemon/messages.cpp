#include "daemon/messages.h"

#include <chrono>
#include <cmath>

namespace cplslam::daemon {

certified_map_t to_certified_map(const Solution& solution, const MapInfo& info) {
  certified_map_t map;
  map.utime = info.utime;
  map.map_sequence = info.map_sequence;

  const std::size_t n = solution.poses.size();
  map.num_poses = static_cast<std::int32_t>(n);
  map.pose_ids = solution.pose_ids;
  map.x.resize(n);
  map.y.resize(n);
  map.theta.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    map.x[i] = solution.poses[i].x;
    map.y[i] = solution.poses[i].y;
    map.theta[i] = solution.poses[i].theta;
  }

  const std::size_t k = solution.landmarks.size();
  map.num_landmarks = static_cast<std::int32_t>(k);
  map.landmark_ids = solution.landmark_ids;
  map.landmark_x.resize(k);
  map.landmark_y.resize(k);
  for (std::size_t j = 0; j < k; ++j) {
    map.landmark_x[j] = solution.landmarks[j].x;
    map.landmark_y[j] = solution.landmarks[j].y;
  }
  map.num_measurements = info.num_measurements;

  const Certificate& c = solution.certificate;
  map.certified = c.certified;
  map.objective = c.objective;
  map.lower_bound = c.lower_bound;
  map.relative_gap = c.relative_gap;
  map.eta = c.eta;
  map.lambda_min = c.lambda_min;
  map.rank = c.rank;
  map.refined = info.refined;
  map.relaxation_exactness =
      c.certified ? static_cast<std::int8_t>(certified_map_t::EXACTNESS_EXACT) : info.relaxation_exactness;

  const SolveStatistics& s = solution.stats;
  map.iterations = s.rtr_iterations;
  map.rank_escalations = s.rank_escalations;
  map.solve_us = info.solve_us;
  map.certify_us = static_cast<std::int64_t>(std::llround(s.time_certify * 1e6));

  map.newest_source = info.newest.source;
  map.newest_sequence = info.newest.sequence;
  map.newest_utime = info.newest.utime;
  return map;
}

std::int8_t exactness_code(Exactness verdict) {
  switch (verdict) {
    case Exactness::kExact: return certified_map_t::EXACTNESS_EXACT;
    case Exactness::kNotExact: return certified_map_t::EXACTNESS_NOT_EXACT;
    case Exactness::kUndecided: return certified_map_t::EXACTNESS_UNDECIDED;
  }
  return certified_map_t::EXACTNESS_UNDECIDED;
}

status_t to_status(const StatsSnapshot& s, std::int64_t queue_depth, std::int64_t utime) {
  status_t st;
  st.utime = utime;
  st.queue_depth = queue_depth;
  st.num_poses = s.num_poses;
  st.num_landmarks = s.num_landmarks;
  st.num_measurements = s.num_measurements;
  st.accepted = s.accepted;
  st.rejected = s.rejected;
  st.pending = s.pending;
  st.rejected_undecodable = s.rejected_for(RejectReason::kUndecodable);
  st.rejected_non_finite = s.rejected_for(RejectReason::kNonFinite);
  st.rejected_not_positive_definite = s.rejected_for(RejectReason::kNotPositiveDefinite);
  st.rejected_self_loop = s.rejected_for(RejectReason::kSelfLoop);
  st.rejected_duplicate = s.rejected_for(RejectReason::kDuplicate);
  st.rejected_other = s.rejected_for(RejectReason::kOther);
  st.last_rejection = s.last_rejection;
  st.maps_certified = s.maps_certified;
  st.maps_uncertified = s.maps_uncertified;
  st.last_map_sequence = s.last_map_sequence;
  st.solve_failures = s.solve_failures;
  st.maps_not_exact = s.maps_not_exact;
  st.refines_interrupted = s.refines_interrupted;
  return st;
}

status_t to_status(const StatsSnapshot& stats, const GapSnapshot& gaps, std::int64_t queue_depth,
                   std::int64_t utime) {
  status_t st = to_status(stats, queue_depth, utime);
  st.sources = static_cast<std::int64_t>(gaps.sources.size());
  st.missing = gaps.missing;
  return st;
}

gap_report_t to_gap_report(const GapSnapshot& gaps, std::int64_t utime) {
  gap_report_t g;
  g.utime = utime;
  g.num_sources = static_cast<std::int32_t>(gaps.sources.size());
  for (const SourceGaps& s : gaps.sources) {
    g.source.push_back(s.source);
    g.lowest.push_back(s.lowest);
    g.highest.push_back(s.highest);
    g.missing.push_back(s.missing);
  }
  g.num_ranges = static_cast<std::int32_t>(gaps.ranges.size());
  for (const GapRange& r : gaps.ranges) {
    g.range_source.push_back(r.source);
    g.range_first.push_back(r.first);
    g.range_last.push_back(r.last);
  }
  g.truncated = gaps.truncated;
  return g;
}

std::int64_t now_utime() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

}  // namespace cplslam::daemon
