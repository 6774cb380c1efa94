#include "lcm_stream.h"

#include "simulator.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace cplslam::replay {

std::int64_t now_utime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

pose_measurement_t to_message(const PoseMeasurement& m, std::int64_t source, std::int64_t sequence,
                              std::int64_t utime) {
  pose_measurement_t msg;
  msg.utime = utime;
  msg.source = source;
  msg.sequence = sequence;
  msg.from_id = m.from;
  msg.to_id = m.to;
  msg.dx = m.dx;
  msg.dy = m.dy;
  msg.dtheta = m.dtheta;
  const std::array<double, 6> info = pose_information({m.kappa, m.tau, 0});
  std::copy(info.begin(), info.end(), msg.information);
  return msg;
}

landmark_measurement_t to_message(const LandmarkMeasurement& m, std::int64_t source,
                                  std::int64_t sequence, std::int64_t utime) {
  landmark_measurement_t msg;
  msg.utime = utime;
  msg.source = source;
  msg.sequence = sequence;
  msg.pose_id = m.pose;
  msg.landmark_id = m.landmark;
  msg.dx = m.dx;
  msg.dy = m.dy;
  const std::array<double, 3> info = landmark_information({0, 0, m.nu});
  std::copy(info.begin(), info.end(), msg.information);
  return msg;
}

PoseMeasurement from_message(const pose_measurement_t& msg) {
  std::array<double, 6> info;
  std::copy(msg.information, msg.information + 6, info.begin());
  return make_pose_measurement(msg.from_id, msg.to_id, msg.dx, msg.dy, msg.dtheta, info);
}

LandmarkMeasurement from_message(const landmark_measurement_t& msg) {
  std::array<double, 3> info;
  std::copy(msg.information, msg.information + 3, info.begin());
  return make_landmark_measurement(msg.pose_id, msg.landmark_id, msg.dx, msg.dy, info);
}

void write_map_g2o(std::ostream& out, const certified_map_t& map) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "# certified_map_t map_sequence=%lld certified=%d objective=%.17g lower_bound=%.17g "
                "relative_gap=%.17g refined=%d\n# newest_source=%lld newest_sequence=%lld num_measurements=%d\n",
                static_cast<long long>(map.map_sequence), map.certified ? 1 : 0, map.objective,
                map.lower_bound, map.relative_gap, map.refined ? 1 : 0, static_cast<long long>(map.newest_source),
                static_cast<long long>(map.newest_sequence), map.num_measurements);
  out << buf;
  for (std::size_t i = 0; i < map.pose_ids.size(); ++i) {
    std::snprintf(buf, sizeof buf, "VERTEX_SE2 %lld %.17g %.17g %.17g\n",
                  static_cast<long long>(map.pose_ids[i]), map.x[i], map.y[i], map.theta[i]);
    out << buf;
  }
  for (std::size_t i = 0; i < map.landmark_ids.size(); ++i) {
    std::snprintf(buf, sizeof buf, "VERTEX_XY %lld %.17g %.17g\n",
                  static_cast<long long>(map.landmark_ids[i]), map.landmark_x[i], map.landmark_y[i]);
    out << buf;
  }
}

Streamer::Streamer(lcm::LCM* live, lcm::LCM* log, StreamOptions options)
    : live_(live), log_(log), opt_(std::move(options)) {
  if (!opt_.progress_out) opt_.progress_out = &std::cerr;
  tty_ = opt_.progress_out == &std::cerr && isatty(STDERR_FILENO);
  if (live_) sub_ = live_->subscribe(opt_.channels.map, &Streamer::on_map, this);
  if (live_ && opt_.resend) gap_sub_ = live_->subscribe(opt_.channels.gaps, &Streamer::on_gaps, this);
  // LCM drops a message when 30 of its subscription wait for handle() (its
  // default); while we send unpaced, maps and gap reports may pile up.
  for (lcm::Subscription* s : {sub_, gap_sub_})
    if (s) s->setQueueCapacity(kReceiveQueueCapacity);
  drop_state_ = opt_.drop_seed * 0x9E3779B97F4A7C15ull + 1;
}

Streamer::~Streamer() {
  if (live_ && sub_) live_->unsubscribe(sub_);
  if (live_ && gap_sub_) live_->unsubscribe(gap_sub_);
}

bool Streamer::drop_first_transmission() {
  if (opt_.drop <= 0) return false;
  // xorshift64*: a deterministic stream for a seed, independent of libstdc++.
  drop_state_ ^= drop_state_ >> 12;
  drop_state_ ^= drop_state_ << 25;
  drop_state_ ^= drop_state_ >> 27;
  const double u = static_cast<double>((drop_state_ * 2685821657736338717ull) >> 11) * 0x1.0p-53;
  return u < opt_.drop;
}

void Streamer::resend(std::int64_t sequence) {
  const std::int64_t k = sequence - opt_.first_sequence;
  if (k < 0 || k >= static_cast<std::int64_t>(sent_.size())) return;  // not ours
  Sent& m = sent_[static_cast<std::size_t>(k)];
  const double t = clock_s();
  if (t - m.sent_s < opt_.resend_after_s) return;  // sent recently: may be in flight
  if (resend_budget_ == 0) return;  // paced: the rest waits for the next report
  --resend_budget_;
  m.sent_s = t;
  if (m.is_pose) {
    if (live_->publish(opt_.channels.pose, &m.pose) != 0) throw std::runtime_error("LCM resend failed");
  } else if (live_->publish(opt_.channels.landmark, &m.landmark) != 0) {
    throw std::runtime_error("LCM resend failed");
  }
  ++summary_.resent;
}

// The documented protocol (lcmtypes/gap_report_t.lcm): resend every missing
// range of our source, and whatever we sent outside [lowest, highest].
void Streamer::on_gaps(const lcm::ReceiveBuffer*, const std::string&, const gap_report_t* msg) {
  ++summary_.gap_reports;
  resend_budget_ = kResendsPerReport;
  const std::int64_t last = opt_.first_sequence + static_cast<std::int64_t>(sent_.size()) - 1;
  bool ours = false;
  for (std::int32_t i = 0; i < msg->num_sources; ++i) {
    if (msg->source[i] != opt_.source) continue;
    ours = true;
    for (std::int64_t q = opt_.first_sequence; q < msg->lowest[i]; ++q) resend(q);
    for (std::int64_t q = msg->highest[i] + 1; q <= last; ++q) resend(q);
  }
  for (std::int32_t j = 0; j < msg->num_ranges; ++j) {
    if (msg->range_source[j] != opt_.source) continue;
    for (std::int64_t q = msg->range_first[j]; q <= msg->range_last[j]; ++q) resend(q);
  }
  // Nothing of ours arrived yet: all of it is missing.
  if (!ours)
    for (std::int64_t q = opt_.first_sequence; q <= last; ++q) resend(q);
}

double Streamer::clock_s() const {
  const std::int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              std::chrono::steady_clock::now().time_since_epoch())
                              .count();
  return static_cast<double>(ns - start_ns_) * 1e-9;
}

template <class Msg>
void Streamer::publish(const std::string& channel, const Msg& msg) {
  if (live_ && drop_first_transmission()) {
    ++summary_.dropped;
  } else if (live_ && live_->publish(channel, &msg) != 0)
    throw std::runtime_error("LCM publish on " + channel + " failed");
  if (log_ && log_->publish(channel, &msg) != 0)
    throw std::runtime_error("LCM log write on " + channel + " failed");
  ++summary_.messages;
}

void Streamer::on_map(const lcm::ReceiveBuffer*, const std::string&, const certified_map_t* msg) {
  const double t = clock_s();
  ++summary_.maps_received;
  if (msg->certified) ++summary_.maps_certified;
  last_map_ = *msg;
  have_map_ = true;
  if (msg->newest_source != opt_.source) {
    ++summary_.maps_foreign;
    return;
  }
  // The daemon applies measurements in receive order, so this map includes every
  // measurement of ours up to newest_sequence.
  while (first_unresolved_ < processed_) {
    StepRecord& r = records_[first_unresolved_];
    if (r.last_sequence < 0) {  // nothing was sent for it
      ++first_unresolved_;
      continue;
    }
    if (r.last_sequence > msg->newest_sequence) break;
    r.map_s = t;
    r.map_sequence = msg->map_sequence;
    r.certified = msg->certified;
    ++summary_.steps_with_map;
    ++first_unresolved_;
  }
}

void Streamer::pump(double seconds) {
  if (!live_) {
    if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return;
  }
  const double until = clock_s() + std::max(0.0, seconds);
  for (;;) {
    const double left = until - clock_s();
    const int ms = left > 0 ? static_cast<int>(std::ceil(std::min(left, 0.1) * 1000.0)) : 0;
    const int r = live_->handleTimeout(ms);
    if (r < 0) throw std::runtime_error("LCM handle failed");
    if (r == 0 && left <= 0) return;
    progress(false);
  }
}

bool Streamer::wait_for(std::size_t record, double timeout_s) {
  const double until = clock_s() + timeout_s;
  while (records_[record].map_s < 0.0 && records_[record].last_sequence >= 0) {
    const double left = until - clock_s();
    if (left <= 0) return false;
    // Return as soon as the map arrives: one handled message at a time.
    const int ms = static_cast<int>(std::ceil(std::min(left, 0.05) * 1000.0));
    if (live_->handleTimeout(ms) < 0) throw std::runtime_error("LCM handle failed");
    progress(false);
  }
  return true;
}

void Streamer::progress(bool final_line) {
  if (!opt_.progress) return;
  const double t = clock_s();
  const double period = tty_ ? 0.25 : 5.0;
  if (!final_line && last_progress_s_ >= 0 && t - last_progress_s_ < period) return;
  last_progress_s_ = t;
  std::size_t sent = 0;
  double sum = 0;
  std::size_t n = 0;
  for (const StepRecord& r : records_) {
    if (r.last_sequence >= 0) ++sent;
    if (r.map_s >= 0) {
      sum += r.map_s - r.sent_s;
      ++n;
    }
  }
  std::ostringstream line;
  line << "cplslam-replay: steps sent " << sent << "/" << summary_.steps << ", maps received "
       << summary_.maps_received << " (" << summary_.maps_certified << " certified)";
  if (n > 0) line << ", mean latency " << std::fixed << std::setprecision(1) << 1e3 * sum / static_cast<double>(n) << " ms";
  if (summary_.lockstep_timeouts > 0) line << ", lockstep timeouts " << summary_.lockstep_timeouts;
  std::ostream& out = *opt_.progress_out;
  if (tty_)
    out << "\r" << line.str() << "\x1b[K" << (final_line ? "\n" : "") << std::flush;
  else
    out << line.str() << "\n" << std::flush;
}

StreamSummary Streamer::run(const std::vector<Step>& steps) {
  if (opt_.lockstep && !live_) throw std::runtime_error("--lockstep needs a live LCM (not log only)");
  if (opt_.rate_hz < 0 || !std::isfinite(opt_.rate_hz)) throw std::runtime_error("rate must be >= 0");
  start_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                  std::chrono::steady_clock::now().time_since_epoch())
                  .count();
  summary_ = StreamSummary{};
  summary_.steps = steps.size();
  records_.assign(steps.size(), StepRecord{});
  sent_.clear();
  first_unresolved_ = 0;
  processed_ = 0;
  std::int64_t seq = opt_.first_sequence;
  const std::size_t K = std::max<std::size_t>(1, opt_.batch);

  for (std::size_t begin = 0; begin < steps.size(); begin += K) {
    const std::size_t end = std::min(steps.size(), begin + K);
    if (opt_.rate_hz > 0) {
      const double due = static_cast<double>(begin) / opt_.rate_hz;
      const double wait = due - clock_s();
      if (wait > 0) pump(wait);
    }
    const std::int64_t utime = now_utime();
    const double t = clock_s();
    measurement_batch_t batch;
    batch.utime = utime;
    batch.num_poses = 0;
    batch.num_landmarks = 0;
    std::size_t last_nonempty = steps.size();
    for (std::size_t k = begin; k < end; ++k) {
      const Step& s = steps[k];
      StepRecord& r = records_[k];
      r.step = k;
      r.pose = s.pose;
      r.measurements = s.num_measurements();
      if (r.measurements == 0) continue;
      r.first_sequence = seq;
      r.sent_utime = utime;
      r.sent_s = t;
      auto send_pose = [&](const PoseMeasurement& m) {
        const pose_measurement_t msg = to_message(m, opt_.source, seq++, utime);
        sent_.push_back({true, msg, {}, t});
        if (opt_.batch > 0) batch.poses.push_back(msg); else publish(opt_.channels.pose, msg);
      };
      for (const auto& m : s.odometry) send_pose(m);
      for (const auto& m : s.loop_closures) send_pose(m);
      for (const auto& m : s.landmarks) {
        const landmark_measurement_t msg = to_message(m, opt_.source, seq++, utime);
        sent_.push_back({false, {}, msg, t});
        if (opt_.batch > 0) batch.landmarks.push_back(msg); else publish(opt_.channels.landmark, msg);
      }
      r.last_sequence = seq - 1;
      summary_.measurements += r.measurements;
      ++summary_.steps_sent;
      last_nonempty = k;
    }
    if (opt_.batch > 0 && (!batch.poses.empty() || !batch.landmarks.empty())) {
      batch.num_poses = static_cast<std::int32_t>(batch.poses.size());
      batch.num_landmarks = static_cast<std::int32_t>(batch.landmarks.size());
      publish(opt_.channels.batch, batch);
    }
    processed_ = end;
    if (opt_.lockstep && last_nonempty < steps.size()) {
      if (!wait_for(last_nonempty, opt_.lockstep_timeout_s)) {
        records_[last_nonempty].lockstep_timeout = true;
        ++summary_.lockstep_timeouts;
        if (opt_.progress)
          *opt_.progress_out << (tty_ ? "\n" : "") << "cplslam-replay: lockstep timeout: step "
                             << last_nonempty << " (pose " << steps[last_nonempty].pose
                             << ") not in a map after " << opt_.lockstep_timeout_s << " s; continuing\n";
      }
    } else if (live_) {
      pump(0.0);
    }
    progress(false);
  }
  // Drain: wait for the maps of the last steps.
  if (live_ && opt_.drain_s > 0) {
    const double until = clock_s() + opt_.drain_s;
    const auto waiting = [&] {
      return first_unresolved_ < records_.size() || (opt_.wait_refined && !(have_map_ && last_map_.refined));
    };
    while (waiting() && clock_s() < until) {
      if (live_->handleTimeout(50) < 0) throw std::runtime_error("LCM handle failed");
      progress(false);
      // Trailing steps without measurements need no map.
      while (first_unresolved_ < records_.size() && records_[first_unresolved_].last_sequence < 0)
        ++first_unresolved_;
    }
  }
  summary_.elapsed_s = clock_s();
  std::vector<double> lat;
  for (const StepRecord& r : records_)
    if (r.map_s >= 0) lat.push_back(r.map_s - r.sent_s);
  std::sort(lat.begin(), lat.end());
  if (!lat.empty()) {
    summary_.latency_min_s = lat.front();
    summary_.latency_max_s = lat.back();
    summary_.latency_median_s = lat[lat.size() / 2];
    summary_.latency_p95_s = lat[std::min(lat.size() - 1, (lat.size() * 95) / 100)];
  }
  if (have_map_) {
    summary_.last_map_sequence = last_map_.map_sequence;
    summary_.last_map_certified = last_map_.certified;
    summary_.last_map_relaxation_exactness = last_map_.relaxation_exactness;
    summary_.last_map_poses = static_cast<std::size_t>(last_map_.num_poses);
    summary_.last_map_landmarks = static_cast<std::size_t>(last_map_.num_landmarks);
  }
  progress(true);
  return summary_;
}

void Streamer::write_latency_jsonl(std::ostream& out) const {
  char buf[512];
  for (const StepRecord& r : records_) {
    std::string latency = "null";
    if (r.map_s >= 0) {
      char l[64];
      std::snprintf(l, sizeof l, "%.9f", r.map_s - r.sent_s);
      latency = l;
    }
    std::snprintf(buf, sizeof buf,
                  "{\"step\":%zu,\"pose\":%lld,\"measurements\":%zu,\"first_sequence\":%lld,"
                  "\"last_sequence\":%lld,\"sent_utime\":%lld,\"latency_s\":%s,\"map_sequence\":%lld,"
                  "\"certified\":%s,\"lockstep_timeout\":%s}\n",
                  r.step, static_cast<long long>(r.pose), r.measurements,
                  static_cast<long long>(r.first_sequence), static_cast<long long>(r.last_sequence),
                  static_cast<long long>(r.sent_utime), latency.c_str(),
                  static_cast<long long>(r.map_sequence), r.certified ? "true" : "false",
                  r.lockstep_timeout ? "true" : "false");
    out << buf;
  }
}

namespace {

// What an uncertified map says of its graph's relaxation (certified_map_t).
const char* exactness_note(std::int8_t code) {
  switch (code) {
    case certified_map_t::EXACTNESS_NOT_EXACT:
      return " (the relaxation is not exact on this graph: no relaxation-based certificate exists)";
    case certified_map_t::EXACTNESS_EXACT: return " (the relaxation is exact on this graph)";
    case certified_map_t::EXACTNESS_UNDECIDED: return " (whether the relaxation is exact: undecided)";
    default: return "";
  }
}

}  // namespace

void Streamer::print_summary(std::ostream& out, const StreamSummary& s) {
  out << "cplslam-replay summary:\n"
      << "  steps            " << s.steps << " (" << s.steps_sent << " with measurements)\n"
      << "  measurements     " << s.measurements << " in " << s.messages << " messages\n"
      << "  elapsed          " << std::fixed << std::setprecision(3) << s.elapsed_s << " s\n"
      << "  maps received    " << s.maps_received << " (" << s.maps_certified << " certified, "
      << s.maps_foreign << " for other sources)\n"
      << "  steps in a map   " << s.steps_with_map << "/" << s.steps_sent << "\n"
      << "  lockstep timeouts " << s.lockstep_timeouts << "\n"
      << "  resent           " << s.resent << " (gap reports " << s.gap_reports << ", dropped on purpose "
      << s.dropped << ")\n";
  if (s.steps_with_map > 0)
    out << "  latency [ms]     min " << 1e3 * s.latency_min_s << ", median " << 1e3 * s.latency_median_s
        << ", p95 " << 1e3 * s.latency_p95_s << ", max " << 1e3 * s.latency_max_s << "\n";
  if (s.last_map_sequence >= 0)
    out << "  last map         #" << s.last_map_sequence << ", " << s.last_map_poses << " poses, "
        << s.last_map_landmarks << " landmarks, " << (s.last_map_certified ? "certified" : "NOT certified")
        << (s.last_map_certified ? "" : exactness_note(s.last_map_relaxation_exactness)) << "\n";
  out << std::defaultfloat;
}

}  // namespace cplslam::replay
