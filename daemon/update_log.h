// The JSON Lines log: one object per line, flushed per line, written from the
// receive thread (rejections) and the solver thread (updates) under a mutex.
// Every line has "event" and "utime" [us since epoch].
#pragma once

#include <cstdint>
#include <fstream>
#include <mutex>
#include <ostream>
#include <string>

#include "core/tools/json_text.h"  // json_string, json_number
#include "daemon/message_validator.h"

namespace cplslam::daemon {

// One solver update (event "update").
struct UpdateRecord {
  std::int64_t map_sequence = -1;  // -1: no map published (nothing new to solve, or failure)
  std::int64_t n_poses = 0;
  std::int64_t n_landmarks = 0;
  std::int64_t m = 0;              // measurements in the graph
  std::int64_t measurements = 0;   // measurements taken from the queue for this update
  std::int64_t included = 0;       // measurements newly in the map (incl. formerly pending)
  std::int64_t pending = 0;        // waiting for a pose to connect them
  std::int64_t queue_depth = 0;    // queued when the map was published
  double latency_newest_ms = -1;   // arrival -> publish, newest included measurement (-1: none)
  double latency_oldest_ms = -1;   // arrival -> publish, oldest included measurement (-1: none)
  // Where latency_newest_ms goes: queued (arrival of the newest measurement ->
  // the solver took it), applied (-> solve starts: adding, journal fsync),
  // solve_ms, then publishing (map built, encoded and sent). -1: no map.
  double wait_ms = -1;
  double apply_ms = -1;
  double publish_ms = -1;
  double solve_ms = 0;             // wall time of the solve
  // The re-ordering this solve started from (SolveStatistics::time_prepare),
  // done while idle (SolverWorker::prepare); in no latency unless a
  // measurement arrived meanwhile and waited (then also in wait_ms).
  double prepare_ms = 0;
  double certify_ms = 0;
  int rank = 0;
  int escalations = 0;
  int iterations = 0;
  bool certified = false;
  bool trivial = false;            // certificate extended without a solve (leaf poses / first sightings)
  bool refined = false;            // solved to the batch tolerance (certified_map_t.refined)
  bool dissection = false;         // in a nested dissection order (SolveStatistics::dissection_order)
  double objective = 0;
  double relative_gap = 0;
  // The relaxation's exactness check of a refined map that is not certified
  // (SolverWorker::set_check_exactness): its verdict ("exact", "not exact",
  // "undecided", or "interrupted" by a queued measurement; "" not checked),
  // reason and wall time (in no solve_ms; a measurement that arrived
  // meanwhile and stopped it counts what it waited in its wait_ms).
  std::string exactness;
  std::string exactness_reason;
  double exactness_ms = 0;
  std::string error;               // non-empty if the solve failed
};

class UpdateLog {
 public:
  UpdateLog() = default;
  // path "" disables the log, "-" writes to standard output. Throws
  // std::runtime_error naming the path if it cannot be opened.
  explicit UpdateLog(const std::string& path);
  // Writes to a caller-owned stream (tests).
  explicit UpdateLog(std::ostream* out);

  bool enabled() const { return out_ != nullptr; }

  void log_update(const UpdateRecord& u);
  void log_rejection(const Rejection& r, const std::string& channel);
  // Free-form lifecycle event ("start", "stop", ...) with a message.
  void log_event(const std::string& event, const std::string& message);
  void flush();

 private:
  void write_line(const std::string& line);

  std::mutex mutex_;
  std::ofstream file_;
  std::ostream* out_ = nullptr;
};

}  // namespace cplslam::daemon
