// The solver thread's work: take everything queued, add it to the
// IncrementalSolver, solve once, publish one certified_map_t (certified or
// not), log the update. Knows nothing about LCM: maps go to a callback.
#pragma once

#include <chrono>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include <cplslam/certified_map_t.hpp>

#include "cplslam/incremental_solver.h"
#include "daemon/daemon_stats.h"
#include "daemon/idle_priority.h"
#include "daemon/journal.h"
#include "daemon/measurement_queue.h"
#include "daemon/update_log.h"

namespace cplslam::daemon {

class SolverWorker {
 public:
  using MapSink = std::function<void(const certified_map_t&)>;

  SolverWorker(const SolverOptions& options, MeasurementQueue& queue, DaemonStats& stats,
               UpdateLog& log, MapSink publish);

  // Loops until the queue is closed and empty, then refines the last map
  // (unless abandoned) and makes sure the last map was published after the
  // close (publishing it once more if the final drain brought nothing new).
  // While running, a map that is not refined is refined and published again
  // once nothing has arrived for the refine-idle period. With abandon() the
  // final drain and refinement are skipped.
  void run();
  // Seconds without a new measurement before run() refines the last map
  // (IncrementalSolver::refine); < 0: only at shutdown. Set before run().
  void set_refine_idle(double seconds) { refine_idle_s_ = seconds; }
  // After each update, poll the queue this long before sleeping on it (see
  // MeasurementQueue::take_all); 0 sleeps at once. Set before run().
  void set_spin_after_update(std::chrono::microseconds spin) { spin_after_update_ = spin; }
  // Whether refine(), when the refined map is not certified, first checks
  // whether the relaxation is exact on its graph (IncrementalSolver::
  // check_exactness), so that the map says why (certified_map_t.
  // relaxation_exactness; the log's "exactness", "exactness_reason",
  // "exactness_ms"). The map is published after the check (on M3500c's
  // uncertified maps, each checked, median 12.5 ms, max 40-49 ms, beyond a
  // refine of median 12-14 ms, see IncrementalSolver::check_exactness). A measurement queued
  // meanwhile stops it between two of its iterations (the log's exactness
  // "interrupted"; the map is then published NOT_CHECKED), so that it waits
  // a few milliseconds at most, not the whole check (as for the refine's
  // solve, see refine()). Set before run(); on by default.
  void set_check_exactness(bool check) { check_exactness_ = check; }
  // Tests only: called by refine() after its solve, before the exactness
  // check (where a test queues the measurement that stops the check).
  void set_before_exactness_check(std::function<void()> hook) { before_exactness_check_ = std::move(hook); }
  // Refines the solution and publishes it (certified_map_t.refined), if it
  // is not refined yet and the graph has nothing unsolved. Returns true if a
  // map was published. A measurement queued meanwhile stops the refine's
  // solve between two inner iterations of its trust region (a millisecond or
  // so apart at M3500c's size): nothing is published, the log has the event
  // "refine_interrupted", and the next idle moment starts it over. Exposed
  // for tests; run() calls it.
  bool refine();
  // Where prepare() runs the next solve's start-up work (a due re-ordering):
  // kIdle on this thread (IncrementalSolver::prepare, a step at a time, at
  // idle priority where the process may come back from it, IdlePriorityScope;
  // a measurement arriving meanwhile waits for the step under way, in its
  // wait_ms), kBackground on another thread
  // (IncrementalSolver::prepare_in_background; nothing waits, the first solve
  // after it is ready starts from it, and solves share the cores with it
  // meanwhile). Measured on 2 cores, lock-step intel, 4 runs each:
  // arrival-to-map p99 3.0-3.25 ms idle against 3.25-3.7 background. Set
  // before run().
  enum class PrepareMode { kIdle, kBackground };
  void set_prepare_mode(PrepareMode mode) { prepare_mode_ = mode; }
  // Does (or starts) that work; the update that starts from it reports its
  // time as prepare_ms. run() calls it when the queue is empty after a map.
  // A failure is logged (event "prepare_error") and leaves the work due for
  // the next idle moment (or the next solve). Returns true if there was work.
  bool prepare();
  // The receive thread, after queueing a measurement: an idle re-ordering
  // under way goes on at the solver thread's own priority (IdlePriorityScope)
  // until it stops at its next step. Thread-safe.
  void measurement_queued();
  // Requests the loop to stop after the current solve (which always runs to
  // its end: a half-finished solve is never published), skipping what is
  // still queued. Thread-safe.
  void abandon() { abandon_ = true; }

  // One coalesced update of `records` (in arrival order). Returns true if a
  // map was published. Exposed for tests; run() calls it. With a journal, the
  // measurements the solver takes are appended and synced (fdatasync) before
  // the solve, so every map published covers only durable measurements;
  // throws JournalError if that fails (then nothing is published).
  bool update(std::vector<MeasurementRecord> records);
  // Like update(), for measurements read back from the journal (not
  // appended again). Call before run(). With `kept`, the journal payloads
  // (`wire`) of the records the solver took are stored there, in order.
  bool recover(std::vector<MeasurementRecord> records, std::vector<std::string>* kept = nullptr);

  // The journal to append to (nullptr: none). Set before run().
  void set_journal(Journal* journal) { journal_ = journal; }
  // Called once from run() when the journal fails; run() then stops
  // without publishing anything more.
  void set_fatal_handler(std::function<void(const std::string&)> on_fatal) {
    on_fatal_ = std::move(on_fatal);
  }
  bool failed() const { return failed_; }

  const IncrementalSolver& solver() const { return solver_; }
  const std::optional<certified_map_t>& last_map() const { return last_map_; }

 private:
  bool apply(std::vector<MeasurementRecord> records, Journal* journal,
             std::vector<std::string>* kept);
  bool connected(const MeasurementRecord& r) const;
  std::int64_t num_measurements() const;  // pose + landmark measurements in the graph
  void publish(const certified_map_t& map);
  // Logs the failure of a background re-ordering, if one failed (a solve
  // finds out when it tries to take it): prepare() does before it tries
  // again, run() once more before it returns.
  void log_prepare_error();
  // Publishes `solution` as the next map (newest included: the last of
  // unpublished_, else the last map's), fills u's map and solution fields
  // (solve_ms from t0 to t1; publish_ms from this call on) and returns when
  // it was published. `exactness`: certified_map_t.relaxation_exactness of an
  // uncertified map.
  Clock::time_point publish_solution(const Solution& solution, std::int64_t num_measurements, Clock::time_point t0,
                        Clock::time_point t1, UpdateRecord& u,
                        std::int8_t exactness = certified_map_t::EXACTNESS_NOT_CHECKED);

  IncrementalSolver solver_;
  MeasurementQueue& queue_;
  DaemonStats& stats_;
  UpdateLog& log_;
  MapSink publish_;
  std::atomic<bool> abandon_{false};
  std::atomic<bool> failed_{false};
  Journal* journal_ = nullptr;
  double refine_idle_s_ = -1;
  std::chrono::microseconds spin_after_update_{0};
  bool check_exactness_ = true;
  std::function<void()> before_exactness_check_;
  PrepareMode prepare_mode_ = PrepareMode::kIdle;
  std::function<void(const std::string&)> on_fatal_;
  std::mutex idle_mutex_;
  IdlePriorityScope* idle_scope_ = nullptr;  // prepare()'s, while it runs at idle priority

  // Added to the solver but not yet connected to the graph, in arrival order
  // (mirrors the solver's pending list, to know which measurements a map includes).
  std::vector<MeasurementRecord> waiting_;
  // In the graph, not yet in a published map (normally emptied by every update).
  std::vector<MeasurementRecord> unpublished_;
  std::int64_t next_map_sequence_ = 0;
  std::optional<certified_map_t> last_map_;
};

}  // namespace cplslam::daemon
