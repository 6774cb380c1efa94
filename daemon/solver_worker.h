// The solver thread's work: take everything queued, add it to the
// IncrementalSolver, solve once, publish one certified_map_t (certified or
// not), log the update. Knows nothing about LCM: maps go to a callback.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <cplslam/certified_map_t.hpp>

#include "cplslam/incremental_solver.h"
#include "daemon/daemon_stats.h"
#include "daemon/measurement_queue.h"
#include "daemon/update_log.h"

namespace cplslam::daemon {

class SolverWorker {
 public:
  using MapSink = std::function<void(const certified_map_t&)>;

  SolverWorker(const SolverOptions& options, MeasurementQueue& queue, DaemonStats& stats,
               UpdateLog& log, MapSink publish);

  // Loops until the queue is closed and empty, then makes sure the last map
  // was published after the close (publishing it once more if the final drain
  // brought nothing new). With abandon() the final drain is skipped.
  void run();
  // Requests the loop to stop after the current solve (which always runs to
  // its end: a half-finished solve is never published), skipping what is
  // still queued. Thread-safe.
  void abandon() { abandon_ = true; }

  // One coalesced update of `records` (in arrival order). Returns true if a
  // map was published. Exposed for tests; run() calls it.
  bool update(std::vector<MeasurementRecord> records);

  const IncrementalSolver& solver() const { return solver_; }
  const std::optional<certified_map_t>& last_map() const { return last_map_; }

 private:
  bool connected(const MeasurementRecord& r) const;
  void publish(const certified_map_t& map);

  IncrementalSolver solver_;
  MeasurementQueue& queue_;
  DaemonStats& stats_;
  UpdateLog& log_;
  MapSink publish_;
  std::atomic<bool> abandon_{false};

  // Added to the solver but not yet connected to the graph, in arrival order
  // (mirrors the solver's pending list, to know which measurements a map includes).
  std::vector<MeasurementRecord> waiting_;
  // In the graph, not yet in a published map (normally emptied by every update).
  std::vector<MeasurementRecord> unpublished_;
  std::int64_t next_map_sequence_ = 0;
  std::optional<certified_map_t> last_map_;
};

}  // namespace cplslam::daemon
