#include "daemon/solver_worker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <variant>

#include "cplslam/errors.h"
#include "daemon/idle_priority.h"
#include "daemon/messages.h"

namespace cplslam::daemon {
namespace {

double ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

}  // namespace

SolverWorker::SolverWorker(const SolverOptions& options, MeasurementQueue& queue,
                           DaemonStats& stats, UpdateLog& log, MapSink publish)
    : solver_(options), queue_(queue), stats_(stats), log_(log), publish_(std::move(publish)) {}

bool SolverWorker::connected(const MeasurementRecord& r) const {
  const MeasurementGraph& g = solver_.graph();
  if (const auto* p = std::get_if<PoseMeasurement>(&r.measurement)) {
    return g.pose_index(p->from).has_value() || g.pose_index(p->to).has_value();
  }
  return g.pose_index(std::get<LandmarkMeasurement>(r.measurement).pose).has_value();
}

std::int64_t SolverWorker::num_measurements() const {
  const MeasurementGraph& g = solver_.graph();
  return static_cast<std::int64_t>(g.pose_measurements().size() + g.landmark_measurements().size());
}

void SolverWorker::publish(const certified_map_t& map) {
  if (publish_) publish_(map);
  stats_.count_map(map.certified, map.relaxation_exactness == certified_map_t::EXACTNESS_NOT_EXACT, map.map_sequence);
}

bool SolverWorker::update(std::vector<MeasurementRecord> records) {
  return apply(std::move(records), journal_, nullptr);
}

bool SolverWorker::recover(std::vector<MeasurementRecord> records, std::vector<std::string>* kept) {
  return apply(std::move(records), nullptr, kept);
}

bool SolverWorker::apply(std::vector<MeasurementRecord> records, Journal* journal,
                         std::vector<std::string>* kept) {
  const auto taken = Clock::now();
  UpdateRecord u;
  u.measurements = static_cast<std::int64_t>(records.size());

  const bool collect = journal != nullptr || kept != nullptr;
  std::vector<std::string> durable;  // journal payloads of what the solver took
  if (collect) durable.reserve(records.size());
  for (MeasurementRecord& r : records) {
    try {
      std::visit([this](const auto& m) { solver_.add(m); }, r.measurement);
    } catch (const std::exception& e) {
      // The validator accepted it, so this is a check only the solver makes.
      Rejection rej;
      rej.reason = RejectReason::kOther;
      rej.message = "measurement (source " + std::to_string(r.source) + ", sequence " +
                    std::to_string(r.sequence) + ") rejected by the solver: " + e.what();
      rej.has_key = true;
      rej.source = r.source;
      rej.sequence = r.sequence;
      stats_.count_accepted(-1);
      stats_.count_rejection(rej);
      log_.log_rejection(rej, "solver");
      continue;
    }
    if (collect) durable.push_back(std::move(r.wire));
    waiting_.push_back(std::move(r));
  }
  if (journal && !durable.empty()) {
    journal->append(durable);
    journal->sync();
  }
  if (kept) *kept = std::move(durable);
  // Whatever got connected is in the graph now, in arrival order.
  std::vector<MeasurementRecord> still_waiting;
  for (MeasurementRecord& r : waiting_) {
    (connected(r) ? unpublished_ : still_waiting).push_back(std::move(r));
  }
  waiting_ = std::move(still_waiting);

  const MeasurementGraph& g = solver_.graph();
  const std::int64_t m = num_measurements();
  const auto pending = static_cast<std::int64_t>(solver_.num_pending());
  stats_.count_update();
  u.pending = pending;
  u.m = m;
  u.n_poses = static_cast<std::int64_t>(g.num_poses());
  u.n_landmarks = static_cast<std::int64_t>(g.num_landmarks());

  const bool nothing_new = solver_.has_solution() ? solver_.num_unsolved() == 0 : m == 0;
  if (nothing_new) {
    stats_.set_graph(u.n_poses, u.n_landmarks, m, pending);
    u.queue_depth = static_cast<std::int64_t>(queue_.size());
    log_.log_update(u);
    return false;
  }

  const auto t0 = Clock::now();
  const Solution* solution = nullptr;
  try {
    solution = &solver_.solve();
  } catch (const std::exception& e) {
    stats_.count_solve_failure();
    stats_.set_graph(u.n_poses, u.n_landmarks, m, pending);
    u.error = e.what();
    u.solve_ms = ms_between(t0, Clock::now());
    u.queue_depth = static_cast<std::int64_t>(queue_.size());
    log_.log_update(u);
    return false;
  }
  const auto t1 = Clock::now();

  const auto published = publish_solution(*solution, m, t0, t1, u);
  stats_.set_graph(u.n_poses, u.n_landmarks, m, pending);
  u.included = static_cast<std::int64_t>(unpublished_.size());
  if (!unpublished_.empty()) {
    u.latency_newest_ms = ms_between(unpublished_.back().received, published);
    u.latency_oldest_ms = ms_between(unpublished_.front().received, published);
    // A measurement that waited for its pose was taken in an earlier update.
    u.wait_ms = std::max(0.0, ms_between(unpublished_.back().received, taken));
  }
  u.apply_ms = ms_between(taken, t0);
  u.queue_depth = static_cast<std::int64_t>(queue_.size());
  log_.log_update(u);
  unpublished_.clear();
  return true;
}

Clock::time_point SolverWorker::publish_solution(const Solution& solution, std::int64_t num_measurements,
                                                 Clock::time_point t0, Clock::time_point t1, UpdateRecord& u,
                                                 std::int8_t exactness) {
  const auto start = Clock::now();  // (t1, unless an exactness check ran in between)
  MapInfo info;
  info.relaxation_exactness = exactness;
  info.map_sequence = next_map_sequence_++;
  info.num_measurements = static_cast<std::int32_t>(num_measurements);
  info.solve_us = std::chrono::duration_cast<std::chrono::microseconds>(t1 - t0).count();
  info.refined = solver_.is_refined();
  if (!unpublished_.empty()) {
    const MeasurementRecord& newest = unpublished_.back();
    info.newest = {newest.source, newest.sequence, newest.utime};
  } else if (last_map_) {
    info.newest = {last_map_->newest_source, last_map_->newest_sequence, last_map_->newest_utime};
  }
  info.utime = now_utime();
  certified_map_t map = to_certified_map(solution, info);
  publish(map);
  const auto published = Clock::now();

  u.map_sequence = map.map_sequence;
  u.n_poses = map.num_poses;
  u.n_landmarks = map.num_landmarks;
  u.solve_ms = ms_between(t0, t1);
  u.publish_ms = ms_between(start, published);
  u.certify_ms = solution.stats.time_certify * 1e3;
  u.prepare_ms = solution.stats.time_prepare * 1e3;
  u.dissection = solution.stats.dissection_order;
  u.rank = solution.certificate.rank;
  u.escalations = solution.stats.rank_escalations;
  u.iterations = solution.stats.rtr_iterations;
  u.certified = solution.certificate.certified;
  u.trivial = solution.stats.trivial_extension;
  u.refined = info.refined;
  u.objective = solution.certificate.objective;
  u.relative_gap = solution.certificate.relative_gap;
  last_map_ = std::move(map);
  return published;
}

bool SolverWorker::refine() {
  if (!last_map_ || !solver_.has_solution() || solver_.is_refined() || solver_.num_unsolved() > 0) return false;
  UpdateRecord u;
  const std::int64_t m = num_measurements();
  u.m = m;
  u.pending = static_cast<std::int64_t>(solver_.num_pending());
  const auto t0 = Clock::now();
  const auto measurement_waits = [this] { return abandon_ || queue_.size() > 0; };
  const Solution* solution = nullptr;
  try {
    // Stopped as soon as a measurement waits (dropped: the next idle moment
    // starts it over), rather than delay that measurement's map.
    solution = &solver_.refine(measurement_waits);
  } catch (const std::exception& e) {
    stats_.count_solve_failure();
    u.error = std::string("refine: ") + e.what();
    u.solve_ms = ms_between(t0, Clock::now());
    log_.log_update(u);
    return false;
  }
  const auto t1 = Clock::now();
  if (!solver_.is_refined()) {
    char message[96];
    std::snprintf(message, sizeof message, "after %.1f ms: %s", ms_between(t0, t1),
                  abandon_ ? "the daemon is stopping" : "a measurement is queued");
    log_.log_event("refine_interrupted", message);
    stats_.count_refine_interrupted();
    return false;
  }
  std::int8_t exactness = certified_map_t::EXACTNESS_NOT_CHECKED;
  if (check_exactness_ && !solution->certificate.certified) {
    if (before_exactness_check_) before_exactness_check_();
    try {
      // Stopped as soon as a measurement waits: that map is published
      // without the verdict (NOT_CHECKED) rather than delay the next solve.
      const ExactnessReport r = solver_.check_exactness(measurement_waits);
      exactness = r.interrupted ? certified_map_t::EXACTNESS_NOT_CHECKED : exactness_code(r.verdict);
      u.exactness = r.interrupted ? "interrupted" : to_string(r.verdict);
      u.exactness_reason = r.reason;
    } catch (const std::exception& e) {  // the refined map is published all the same
      exactness = certified_map_t::EXACTNESS_UNDECIDED;
      u.exactness = to_string(Exactness::kUndecided);
      u.exactness_reason = std::string("the check failed: ") + e.what();
    }
    u.exactness_ms = ms_between(t1, Clock::now());
    solution = &solver_.solution();  // (the check re-solves only a map extended since: not here)
  }
  publish_solution(*solution, m, t0, t1, u, exactness);
  stats_.set_graph(u.n_poses, u.n_landmarks, m, u.pending);
  u.apply_ms = 0;
  u.queue_depth = static_cast<std::int64_t>(queue_.size());
  log_.log_update(u);
  return true;
}

bool SolverWorker::prepare() {
  log_prepare_error();  // of the last background re-ordering, before trying again
  try {
    if (prepare_mode_ == PrepareMode::kBackground) return solver_.prepare_in_background();
    // Idle: stop between the re-ordering's steps once a measurement waits
    // (the rest at the next idle moment; that solve keeps the current
    // order), at idle priority where the process may come back from it
    // (only when there is work: no policy switches after every map).
    if (!solver_.prepare_due()) return false;
    IdlePriorityScope idle;
    {
      std::lock_guard<std::mutex> lock(idle_mutex_);
      idle_scope_ = &idle;
    }
    struct Unregister {
      SolverWorker* w;
      ~Unregister() {
        std::lock_guard<std::mutex> lock(w->idle_mutex_);
        w->idle_scope_ = nullptr;
      }
    } unregister{this};
    return solver_.prepare([this] { return abandon_ || queue_.size() > 0; });
  } catch (const std::exception& e) {
    log_.log_event("prepare_error", e.what());
    return false;
  }
}

void SolverWorker::measurement_queued() {
  std::lock_guard<std::mutex> lock(idle_mutex_);
  if (idle_scope_ != nullptr) idle_scope_->restore();
}

void SolverWorker::log_prepare_error() {
  const std::string e = solver_.take_prepare_error();
  if (!e.empty()) log_.log_event("prepare_error", e);
}

void SolverWorker::run() {
  bool published_after_close = false;
  const auto idle = std::chrono::milliseconds(
      refine_idle_s_ >= 0 ? static_cast<std::int64_t>(std::ceil(refine_idle_s_ * 1e3)) : 100);
  bool just_updated = false;
  for (;;) {
    if (abandon_) break;
    const bool closed = queue_.closed();
    const bool refine_due = refine_idle_s_ >= 0 && last_map_ && !solver_.is_refined();
    std::vector<MeasurementRecord> records =
        queue_.take_all(refine_due ? idle : std::chrono::milliseconds(100),
                        just_updated ? spin_after_update_ : std::chrono::microseconds(0));
    just_updated = !records.empty();
    if (!records.empty()) {
      if (abandon_) break;
      bool published = false;
      try {
        published = update(std::move(records));
      } catch (const JournalError& e) {
        // Cannot make measurements durable: publish nothing more.
        failed_ = true;
        log_.log_event("journal_error", e.what());
        if (on_fatal_) on_fatal_(e.what());
        return;
      }
      if (closed && published) published_after_close = true;
      // Idle after a map (nothing queued): the next solve's re-ordering now.
      if (published && !closed && queue_.size() == 0 && !abandon_) prepare();
      continue;
    }
    if (closed) break;
    // Nothing arrived for the idle period: refine the last map.
    if (refine_due && !abandon_ && refine() && queue_.size() == 0) prepare();
  }
  if (!abandon_ && refine()) published_after_close = true;
  log_prepare_error();
  if (!published_after_close && last_map_) {
    last_map_->utime = now_utime();
    publish(*last_map_);
  }
}

}  // namespace cplslam::daemon
