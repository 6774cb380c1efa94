// Streaming an online order over LCM: message conversion, pacing (as fast as
// possible, --rate, --lockstep), batching, an optional LCM log (file://
// provider), and end-to-end latency from the certified maps that come back.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/gap_report_t.hpp>
#include <cplslam/landmark_measurement_t.hpp>
#include <cplslam/measurement_batch_t.hpp>
#include <cplslam/pose_measurement_t.hpp>

#include "cplslam/measurement.h"
#include "online_order.h"

namespace cplslam::replay {

// Channel names; the defaults are cplslamd's (daemon/channels.h).
struct Channels {
  std::string pose = "CPLSLAM_POSE";
  std::string landmark = "CPLSLAM_LANDMARK";
  std::string batch = "CPLSLAM_BATCH";
  std::string map = "CPLSLAM_MAP";
  std::string gaps = "CPLSLAM_GAPS";  // in: gap_report_t (what the daemon is missing)
};

// Microseconds since the Unix epoch (system clock).
std::int64_t now_utime();

// Measurements <-> messages. The information matrix sent is the isotropic one
// whose core reduction gives back the measurement's weights exactly:
//   pose: diag(tau, tau, kappa / 2), landmark: diag(nu, nu).
pose_measurement_t to_message(const PoseMeasurement& m, std::int64_t source, std::int64_t sequence,
                              std::int64_t utime);
landmark_measurement_t to_message(const LandmarkMeasurement& m, std::int64_t source,
                                  std::int64_t sequence, std::int64_t utime);
// Through the core's validation (throws InvalidMeasurementError on bad values).
PoseMeasurement from_message(const pose_measurement_t& msg);
LandmarkMeasurement from_message(const landmark_measurement_t& msg);

// A map as g2o vertices (VERTEX_SE2 id x y theta, VERTEX_XY id x y) preceded by
// '#' lines with its certificate (map_sequence, certified, objective, lower_bound,
// relative_gap, newest_sequence), 17 significant digits.
void write_map_g2o(std::ostream& out, const certified_map_t& map);

struct StreamOptions {
  Channels channels;
  std::int64_t source = 1;          // source id of every message
  std::int64_t first_sequence = 0;  // sequence of the first measurement (then +1 each)
  double rate_hz = 0.0;             // steps per second; 0 = as fast as possible
  bool lockstep = false;            // after each send, wait for a map that includes it
  double lockstep_timeout_s = 10.0; // per send; a timeout is reported, not fatal
  std::size_t batch = 0;            // > 0: K steps per measurement_batch_t
  double drain_s = 5.0;             // after the last send, wait up to this for maps
  // Drain also until a map with certified_map_t.refined arrives (cplslamd
  // refines when the stream pauses), so that the last map is batch-accurate.
  bool wait_refined = false;
  // Resend what gap_report_t says the daemon is missing (and what it has not
  // seen after resend_after_s), as single pose/landmark messages.
  bool resend = true;
  double resend_after_s = 0.5;
  // Fault injection for tests: skip the live first transmission of a message
  // with this probability (the log, if any, still gets it).
  double drop = 0.0;
  std::uint64_t drop_seed = 1;
  bool progress = true;             // progress lines on `progress_out`
  std::ostream* progress_out = nullptr;  // default std::cerr
};

// What happened to one step.
struct StepRecord {
  std::size_t step = 0;
  PoseId pose = 0;
  std::size_t measurements = 0;
  std::int64_t first_sequence = -1, last_sequence = -1;  // -1: nothing sent
  std::int64_t sent_utime = 0;       // utime of its messages
  double sent_s = 0.0;               // steady clock, since the start of run()
  double map_s = -1.0;               // first map that includes it (steady), -1: none
  std::int64_t map_sequence = -1;
  bool certified = false;
  bool lockstep_timeout = false;
};

struct StreamSummary {
  std::size_t steps = 0, steps_sent = 0, messages = 0, measurements = 0;
  std::size_t maps_received = 0, maps_certified = 0, maps_foreign = 0;
  std::size_t steps_with_map = 0, lockstep_timeouts = 0;
  std::size_t dropped = 0, resent = 0, gap_reports = 0;
  double elapsed_s = 0.0;
  double latency_min_s = 0, latency_median_s = 0, latency_p95_s = 0, latency_max_s = 0;
  std::int64_t last_map_sequence = -1;
  bool last_map_certified = false;
  std::int8_t last_map_relaxation_exactness = 0;  // certified_map_t.relaxation_exactness
  std::size_t last_map_poses = 0, last_map_landmarks = 0;
};

class Streamer {
 public:
  // `live` (may be null: log only) carries the stream and the maps; `log` (may
  // be null) is an LCM opened on "file://PATH?mode=w" that gets every message too.
  Streamer(lcm::LCM* live, lcm::LCM* log, StreamOptions options);
  Streamer(const Streamer&) = delete;
  Streamer& operator=(const Streamer&) = delete;
  ~Streamer();

  StreamSummary run(const std::vector<Step>& steps);

  const std::vector<StepRecord>& records() const { return records_; }
  const certified_map_t* last_map() const { return have_map_ ? &last_map_ : nullptr; }
  // One JSON object per line and step: step, pose, measurements, sequences,
  // sent_utime, latency_s (null without a map), map_sequence, certified, timeout.
  void write_latency_jsonl(std::ostream& out) const;
  static void print_summary(std::ostream& out, const StreamSummary& s);

 private:
  void on_map(const lcm::ReceiveBuffer* rbuf, const std::string& channel, const certified_map_t* msg);
  void on_gaps(const lcm::ReceiveBuffer* rbuf, const std::string& channel, const gap_report_t* msg);
  void resend(std::int64_t sequence);
  bool drop_first_transmission();
  template <class Msg>
  void publish(const std::string& channel, const Msg& msg);
  void pump(double seconds);                     // handle incoming maps for up to `seconds`
  bool wait_for(std::size_t record, double timeout_s);
  void progress(bool final_line);
  double clock_s() const;

  lcm::LCM* live_;
  lcm::LCM* log_;
  StreamOptions opt_;
  lcm::Subscription* sub_ = nullptr;
  lcm::Subscription* gap_sub_ = nullptr;
  // Every measurement sent, by sequence - first_sequence, for resending.
  struct Sent {
    bool is_pose = true;
    pose_measurement_t pose;
    landmark_measurement_t landmark;
    double sent_s = 0.0;  // last (re)transmission, steady clock
  };
  std::vector<Sent> sent_;
  // Resends per gap report: a burst of resends into a receiver that just lost a
  // burst would be lost again.
  static constexpr std::size_t kResendsPerReport = 200;
  static constexpr int kReceiveQueueCapacity = 10000;  // maps and gap reports
  std::size_t resend_budget_ = 0;
  std::uint64_t drop_state_ = 0;
  std::vector<StepRecord> records_;
  std::size_t first_unresolved_ = 0;  // first sent step without a map
  std::size_t processed_ = 0;         // steps [0, processed_) have been sent
  StreamSummary summary_;
  certified_map_t last_map_;
  bool have_map_ = false;
  std::int64_t start_ns_ = 0;
  double last_progress_s_ = -1.0;
  bool tty_ = false;
};

}  // namespace cplslam::replay
