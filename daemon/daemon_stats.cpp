#include "daemon/daemon_stats.h"

namespace cplslam::daemon {

void DaemonStats::count_accepted(std::int64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  s_.accepted += n;
}

void DaemonStats::count_rejection(const Rejection& rejection) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++s_.rejected;
  ++s_.rejected_by_reason[static_cast<std::size_t>(rejection.reason)];
  s_.last_rejection = rejection.message;
}

void DaemonStats::set_graph(std::int64_t poses, std::int64_t landmarks,
                            std::int64_t measurements, std::int64_t pending) {
  std::lock_guard<std::mutex> lock(mutex_);
  s_.num_poses = poses;
  s_.num_landmarks = landmarks;
  s_.num_measurements = measurements;
  s_.pending = pending;
}

void DaemonStats::count_map(bool certified, bool not_exact, std::int64_t map_sequence) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++(certified ? s_.maps_certified : s_.maps_uncertified);
  if (!certified && not_exact) ++s_.maps_not_exact;
  s_.last_map_sequence = map_sequence;
}

void DaemonStats::count_refine_interrupted() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++s_.refines_interrupted;
}

void DaemonStats::count_update() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++s_.updates;
}

void DaemonStats::count_solve_failure() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++s_.solve_failures;
}

StatsSnapshot DaemonStats::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return s_;
}

}  // namespace cplslam::daemon
