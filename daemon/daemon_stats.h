// Counters shared by the receive, solver and status threads (mutex-guarded);
// the status heartbeat and the tests read consistent snapshots.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <string>

#include "daemon/message_validator.h"

namespace cplslam::daemon {

struct StatsSnapshot {
  std::int64_t accepted = 0;
  std::int64_t rejected = 0;
  std::array<std::int64_t, kNumRejectReasons> rejected_by_reason{};
  std::string last_rejection;  // message of the newest rejection, "" if none
  // Graph as of the last update (written by the solver thread).
  std::int64_t num_poses = 0;
  std::int64_t num_landmarks = 0;
  std::int64_t num_measurements = 0;
  std::int64_t pending = 0;
  std::int64_t maps_certified = 0;
  std::int64_t maps_uncertified = 0;
  std::int64_t maps_not_exact = 0;  // of maps_uncertified: relaxation_exactness NOT_EXACT
  std::int64_t refines_interrupted = 0;
  std::int64_t last_map_sequence = -1;
  std::int64_t updates = 0;       // solver updates run (including ones without a new map)
  std::int64_t solve_failures = 0;  // solves that threw (logged, daemon goes on)

  std::int64_t rejected_for(RejectReason r) const {
    return rejected_by_reason[static_cast<std::size_t>(r)];
  }
};

class DaemonStats {
 public:
  void count_accepted(std::int64_t n);
  void count_rejection(const Rejection& rejection);
  void set_graph(std::int64_t poses, std::int64_t landmarks, std::int64_t measurements,
                 std::int64_t pending);
  // not_exact: the map says its relaxation is not exact (relaxation_exactness).
  void count_map(bool certified, bool not_exact, std::int64_t map_sequence);
  void count_refine_interrupted();
  void count_update();
  void count_solve_failure();
  StatsSnapshot snapshot() const;

 private:
  mutable std::mutex mutex_;
  StatsSnapshot s_;
};

}  // namespace cplslam::daemon
