#include "daemon/daemon.h"

#include <chrono>
#include <utility>

#include "daemon/lcm_transport.h"
#include "daemon/messages.h"
#include "daemon/solver_worker.h"

namespace cplslam::daemon {

Daemon::Daemon(DaemonOptions options, lcm::LCM* shared)
    : options_(std::move(options)), log_(options_.log_path) {
  transport_ = shared != nullptr ? std::make_unique<LcmTransport>(*shared, options_.channels)
                                 : std::make_unique<LcmTransport>(options_.lcm_url,
                                                                  options_.channels);
  LcmTransport* transport = transport_.get();
  worker_ = std::make_unique<SolverWorker>(
      options_.solver, queue_, stats_, log_,
      [transport](const certified_map_t& map) { transport->publish(map); });
}

Daemon::~Daemon() { stop(true); }

void Daemon::on_message(MessageKind kind, const void* data, std::size_t size,
                        const std::string& channel) {
  ValidationResult r = validator_.decode_and_validate(kind, data, size, Clock::now());
  for (const Rejection& rej : r.rejected) {
    stats_.count_rejection(rej);
    log_.log_rejection(rej, channel);
  }
  if (!r.accepted.empty()) {
    stats_.count_accepted(static_cast<std::int64_t>(r.accepted.size()));
    queue_.push(std::move(r.accepted));
  }
}

void Daemon::start() {
  std::lock_guard<std::mutex> lock(stop_mutex_);
  if (started_) return;
  started_ = true;
  const Channels& c = options_.channels;
  log_.log_event("start", "cplslamd listening on " + c.pose + ", " + c.landmark + ", " + c.batch +
                              "; publishing " + c.map + ", " + c.status);
  solver_thread_ = std::thread([this] { worker_->run(); });
  // Receiving first: the first heartbeat tells senders the daemon is listening.
  transport_->start([this](MessageKind kind, const void* data, std::size_t size,
                           const std::string& channel) { on_message(kind, data, size, channel); });
  if (options_.status_period > 0) status_thread_ = std::thread(&Daemon::status_loop, this);
}

void Daemon::publish_status() {
  transport_->publish(to_status(stats_.snapshot(), static_cast<std::int64_t>(queue_.size()),
                                now_utime()));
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
