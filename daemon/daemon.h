// cplslamd assembled: transport -> validator -> queue -> solver worker ->
// transport, plus the status heartbeat and the log. Three threads: receive
// (in LcmTransport), solver, status.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cplslam/solver.h"
#include "daemon/channels.h"
#include "daemon/daemon_stats.h"
#include "daemon/gap_tracker.h"
#include "daemon/measurement_queue.h"
#include "daemon/message_validator.h"
#include "daemon/update_log.h"

namespace lcm {
class LCM;
}

namespace cplslam::daemon {

class Journal;
class LcmTransport;
class SolverWorker;

struct DaemonOptions {
  std::string lcm_url;        // "" = $LCM_DEFAULT_URL, else LcmTransport::kDefaultUrl
  Channels channels;
  std::string log_path;       // "" = no log, "-" = standard output
  std::string journal_dir;    // "" = no journal (see daemon/journal.h)
  double status_period = 1.0;  // seconds between status_t heartbeats; <= 0 disables them
  // With nothing queued for this long after a map that is not refined, the
  // solver refines it and publishes the result (certified_map_t.refined);
  // < 0 never (the map published at shutdown is refined all the same).
  double refine_idle_s = 0.2;
  // After each update the solver thread polls for the next measurement this
  // long before it sleeps (a core that went idle runs the next solve slower).
  double spin_after_update_s = 3e-3;
  // Where the solver's idle-time re-ordering runs (SolverWorker::PrepareMode).
  bool prepare_in_background = false;
  // Refined maps that are not certified say whether the relaxation is exact
  // on their graph (SolverWorker::set_check_exactness).
  bool check_exactness = true;
  // Threads for the large factorizations (cplslam::set_solver_threads, set
  // by the constructor): 1 or 2; 0 leaves the process's setting (2 unless
  // CPLSLAM_THREADS=1).
  int solver_threads = 0;
  SolverOptions solver;
};

class Daemon {
 public:
  // Opens the log, the journal (if any; a torn tail is truncated with a
  // warning on stderr and in the log) and LCM (its own instance from
  // options.lcm_url, or `shared` when given). Throws std::runtime_error with
  // a clear message on failure.
  explicit Daemon(DaemonOptions options, lcm::LCM* shared = nullptr);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // With a journal holding measurements: rebuilds the graph from them,
  // solves and publishes that map first. Then starts receiving.
  void start();
  // Stops receiving, lets the solver finish its current solve and (unless
  // `abandon`) apply what is still queued, publishes the last map and a final
  // status, flushes the log. Blocks until done; idempotent.
  void stop(bool abandon = false);
  // From any thread (e.g. on a second signal): skip the final drain.
  void abandon();

  // True once the journal could not be written; the daemon then publishes
  // no more maps and should be stopped (cplslamd exits with status 3).
  bool failed() const;
  // Measurements read back from the journal by start().
  std::int64_t recovered() const { return recovered_; }

  StatsSnapshot stats() const { return stats_.snapshot(); }
  GapSnapshot gaps() const { return gaps_.snapshot(); }
  std::size_t queue_depth() const { return queue_.size(); }

 private:
  void on_message(MessageKind kind, const void* data, std::size_t size,
                  const std::string& channel);
  void status_loop();
  void publish_status();
  void recover_from_journal();
  void compact_journal(const std::vector<std::string>& kept, std::int64_t journaled);

  DaemonOptions options_;
  UpdateLog log_;
  DaemonStats stats_;
  GapTracker gaps_;
  MeasurementQueue queue_;
  MessageValidator validator_;  // receive thread only (and start() before it runs)
  std::unique_ptr<Journal> journal_;
  std::int64_t recovered_ = 0;
  std::unique_ptr<LcmTransport> transport_;
  std::unique_ptr<SolverWorker> worker_;
  std::thread solver_thread_;
  std::thread status_thread_;
  std::mutex status_mutex_;
  std::condition_variable status_wake_;
  bool stopping_ = false;
  bool started_ = false;
  bool stopped_ = false;
  std::mutex stop_mutex_;
};

}  // namespace cplslam::daemon
