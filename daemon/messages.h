// Conversion of solver results and counters into the outgoing LCM messages.
#pragma once

#include <cstdint>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/gap_report_t.hpp>
#include <cplslam/status_t.hpp>

#include "cplslam/relaxation_exactness.h"
#include "cplslam/solver.h"
#include "daemon/daemon_stats.h"
#include "daemon/gap_tracker.h"

namespace cplslam::daemon {

// The newest measurement included in a map (see certified_map_t).
struct NewestIncluded {
  std::int64_t source = 0;
  std::int64_t sequence = 0;
  std::int64_t utime = 0;
};

struct MapInfo {
  std::int64_t utime = 0;         // publication time [us since epoch]
  std::int64_t map_sequence = 0;
  std::int32_t num_measurements = 0;
  std::int64_t solve_us = 0;      // wall time of the solve [us]
  bool refined = false;           // IncrementalSolver::is_refined()
  // certified_map_t.relaxation_exactness of an uncertified map (a certified
  // one is EXACTNESS_EXACT): exactness_code of its check, if it was checked.
  std::int8_t relaxation_exactness = certified_map_t::EXACTNESS_NOT_CHECKED;
  NewestIncluded newest;
};

certified_map_t to_certified_map(const Solution& solution, const MapInfo& info);

// certified_map_t's EXACTNESS_* for a verdict.
std::int8_t exactness_code(Exactness verdict);

status_t to_status(const StatsSnapshot& stats, std::int64_t queue_depth, std::int64_t utime);
// Also fills status_t's loss fields (sources, missing) from `gaps`.
status_t to_status(const StatsSnapshot& stats, const GapSnapshot& gaps, std::int64_t queue_depth,
                   std::int64_t utime);

gap_report_t to_gap_report(const GapSnapshot& gaps, std::int64_t utime);

// Microseconds since the Unix epoch (system clock), the utime of LCM messages.
std::int64_t now_utime();

}  // namespace cplslam::daemon
