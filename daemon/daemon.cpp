#include "daemon/daemon.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <utility>

#include "daemon/journal.h"

#include "daemon/lcm_transport.h"
#include "daemon/messages.h"
#include "daemon/solver_worker.h"

namespace cplslam::daemon {

Daemon::Daemon(DaemonOptions options, lcm::LCM* shared)
    : options_(std::move(options)), log_(options_.log_path) {
  if (options_.solver_threads != 0) set_solver_threads(options_.solver_threads);
  if (!options_.journal_dir.empty()) {
    journal_ = std::make_unique<Journal>(options_.journal_dir);
    if (!journal_->warning().empty()) {
      std::cerr << "cplslamd: warning: " << journal_->warning() << '\n';
      log_.log_event("journal_truncated", journal_->warning());
    }
    if (!journal_->leftover_note().empty()) {
      std::cerr << "cplslamd: " << journal_->leftover_note() << '\n';
      log_.log_event("journal_compaction", journal_->leftover_note());
    }
  }
  transport_ = shared != nullptr ? std::make_unique<LcmTransport>(*shared, options_.channels)
                                 : std::make_unique<LcmTransport>(options_.lcm_url,
                                                                  options_.channels);
  LcmTransport* transport = transport_.get();
  worker_ = std::make_unique<SolverWorker>(
      options_.solver, queue_, stats_, log_,
      [transport](const certified_map_t& map) { transport->publish(map); });
  worker_->set_refine_idle(options_.refine_idle_s);
  worker_->set_check_exactness(options_.check_exactness);
  worker_->set_prepare_mode(options_.prepare_in_background ? SolverWorker::PrepareMode::kBackground
                                                           : SolverWorker::PrepareMode::kIdle);
  worker_->set_spin_after_update(
      std::chrono::microseconds(static_cast<std::int64_t>(std::llround(options_.spin_after_update_s * 1e6))));
  if (journal_) {
    worker_->set_journal(journal_.get());
    worker_->set_fatal_handler([](const std::string& what) {
      std::cerr << "cplslamd: " << what << "; no more maps are published\n";
    });
  }
}

bool Daemon::failed() const { return worker_->failed(); }

void Daemon::recover_from_journal() {
  const std::vector<std::string>& payloads = journal_->recovered();
  if (payloads.empty()) return;
  std::vector<MeasurementRecord> records;
  records.reserve(payloads.size());
  const auto now = Clock::now();
  for (const std::string& p : payloads) {
    MessageKind kind = MessageKind::kPose;
    ValidationResult r;
    if (measurement_kind(p.data(), p.size(), &kind)) {
      r = validator_.decode_and_validate(kind, p.data(), p.size(), now);
    } else {
      Rejection rej;
      rej.reason = RejectReason::kUndecodable;
      rej.message = "journal record is neither a pose_measurement_t nor a landmark_measurement_t";
      r.rejected.push_back(std::move(rej));
    }
    for (const Rejection& rej : r.rejected) {
      // A record that passed its CRC but no longer validates: only possible
      // with a journal written by a different version. Reported, skipped.
      stats_.count_rejection(rej);
      log_.log_rejection(rej, "journal");
    }
    for (MeasurementRecord& rec : r.accepted) {
      gaps_.observe(rec.source, rec.sequence);
      records.push_back(std::move(rec));
    }
  }
  stats_.count_accepted(static_cast<std::int64_t>(records.size()));
  std::vector<std::string> kept;
  worker_->recover(std::move(records), &kept);
  recovered_ = static_cast<std::int64_t>(kept.size());
  const auto journaled = static_cast<std::int64_t>(payloads.size());
  journal_->release_recovered();
  if (recovered_ < journaled) compact_journal(kept, journaled);
  const auto& map = worker_->last_map();
  std::string message = "rebuilt the graph from " + std::to_string(recovered_) +
                        " journaled measurements in " + journal_->path();
  if (recovered_ < journaled) {
    message += " (" + std::to_string(journaled - recovered_) + " of " + std::to_string(journaled) +
               " records skipped)";
  }
  message += map ? "; published map " + std::to_string(map->map_sequence) +
                       (map->certified ? " (certified)" : " (not certified)")
                 : "; no map (nothing solvable yet)";
  log_.log_event("recovered", message);
  std::cerr << "cplslamd: " << message << '\n';
}

// Compaction policy: the journal never gets a measurement twice (duplicates
// are rejected before the solver takes them; recovered records are not
// appended again), so it only holds records a restart cannot use when some
// were skipped above (they no longer validate, repeat a (source, sequence),
// or the solver refuses them). Then it is rewritten to exactly the kept set,
// atomically (Journal::compact), before any new input. A failed compaction
// is not fatal: the old journal is intact and stays in use.
void Daemon::compact_journal(const std::vector<std::string>& kept, std::int64_t journaled) {
  try {
    journal_->compact(kept);
  } catch (const JournalError& e) {
    const std::string message = std::string("compaction failed, the journal is kept as it was: ") + e.what();
    std::cerr << "cplslamd: warning: " << message << '\n';
    log_.log_event("journal_compaction", message);
    return;
  }
  const std::string message = "compacted " + journal_->path() + ": " + std::to_string(kept.size()) +
                              " of " + std::to_string(journaled) + " records kept";
  std::cerr << "cplslamd: " << message << '\n';
  log_.log_event("journal_compaction", message);
}

Daemon::~Daemon() { stop(true); }

void Daemon::on_message(MessageKind kind, const void* data, std::size_t size,
                        const std::string& channel) {
  ValidationResult r = validator_.decode_and_validate(kind, data, size, Clock::now());
  for (const MeasurementRecord& rec : r.accepted) gaps_.observe(rec.source, rec.sequence);
  for (const Rejection& rej : r.rejected) {
    // A bad measurement was received all the same: it is no gap to resend.
    if (rej.has_key && rej.reason != RejectReason::kDuplicate) gaps_.observe(rej.source, rej.sequence);
    stats_.count_rejection(rej);
    log_.log_rejection(rej, channel);
  }
  if (!r.accepted.empty()) {
    stats_.count_accepted(static_cast<std::int64_t>(r.accepted.size()));
    queue_.push(std::move(r.accepted));
    worker_->measurement_queued();
  }
}

void Daemon::start() {
  std::lock_guard<std::mutex> lock(stop_mutex_);
  if (started_) return;
  started_ = true;
  const Channels& c = options_.channels;
  log_.log_event("start", "cplslamd listening on " + c.pose + ", " + c.landmark + ", " + c.batch +
                              "; publishing " + c.map + ", " + c.status + ", " + c.gaps);
  // Rebuild from the journal before taking new input (and before the first
  // heartbeat, which tells senders the daemon listens).
  if (journal_) recover_from_journal();
  solver_thread_ = std::thread([this] { worker_->run(); });
  // Receiving first: the first heartbeat tells senders the daemon is listening.
  transport_->start([this](MessageKind kind, const void* data, std::size_t size,
                           const std::string& channel) { on_message(kind, data, size, channel); });
  if (options_.status_period > 0) status_thread_ = std::thread(&Daemon::status_loop, this);
}

void Daemon::publish_status() {
  const GapSnapshot gaps = gaps_.snapshot();
  const std::int64_t utime = now_utime();
  transport_->publish(
      to_status(stats_.snapshot(), gaps, static_cast<std::int64_t>(queue_.size()), utime));
  if (!gaps.sources.empty()) transport_->publish(to_gap_report(gaps, utime));
}

void Daemon::status_loop() {
  const auto period = std::chrono::duration<double>(options_.status_period);
  std::unique_lock<std::mutex> lock(status_mutex_);
  while (!stopping_) {
    lock.unlock();
    publish_status();
    lock.lock();
    status_wake_.wait_for(lock, period, [this] { return stopping_; });
  }
}

void Daemon::abandon() { worker_->abandon(); }

void Daemon::stop(bool abandon) {
  std::lock_guard<std::mutex> lock(stop_mutex_);
  if (!started_ || stopped_) return;
  stopped_ = true;
  transport_->stop();  // nothing more is received (publishing still works)
  if (abandon) worker_->abandon();
  queue_.close();
  if (solver_thread_.joinable()) solver_thread_.join();
  {
    std::lock_guard<std::mutex> status_lock(status_mutex_);
    stopping_ = true;
  }
  status_wake_.notify_all();
  if (status_thread_.joinable()) status_thread_.join();
  publish_status();  // final heartbeat with the final counts
  const StatsSnapshot s = stats_.snapshot();
  log_.log_event("stop", "accepted " + std::to_string(s.accepted) + ", rejected " +
                             std::to_string(s.rejected) + ", maps " +
                             std::to_string(s.maps_certified + s.maps_uncertified) +
                             " (certified " + std::to_string(s.maps_certified) + ")");
  log_.flush();
}

}  // namespace cplslam::daemon
