#include "background_reordering.h"

#include <chrono>
#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#endif
#include <stdexcept>
#include <thread>
#include <utility>

namespace cplslam {

double fill_per_entry(const ProblemMatrices& p) {
  return p.augmented_symbolic.flops / static_cast<double>(p.entries());
}

bool replaces(const ReorderingResult& r, std::size_t ordered_entries, double fill_at_order) {
  const std::size_t entries = r.problem->entries();
  return entries > ordered_entries || (entries == ordered_entries && fill_per_entry(*r.problem) < fill_at_order);
}

StepwiseReordering::StepwiseReordering(std::shared_ptr<const ProblemMatrices> snapshot,
                                       std::size_t analysis_entries_per_step, NodeOrdering method)
    : snapshot_(std::move(snapshot)), analysis_entries_per_step_(analysis_entries_per_step), method_(method) {
  if (snapshot_ == nullptr) throw std::logic_error("StepwiseReordering without matrices");
}

void StepwiseReordering::step() {
  const auto t0 = std::chrono::steady_clock::now();
  bool phase_done = true;  // the analyses' phases take several calls
  switch (step_) {
    case 0:
      order_ = node_order(method_, *snapshot_);
      break;
    case 1: {
      auto p = std::make_shared<ProblemMatrices>();
      ProblemMatrices moved = reordered_problem_matrices(*snapshot_, order_, false);
      p->swap(moved);
      reordered_ = std::move(p);
      break;
    }
    // (reordered_problem_matrices left both analyses empty: started here)
    case 2:
      phase_done = extend_symbolic_partly(reordered_->lambda_upper, &reordered_->lambda_symbolic,
                                          analysis_entries_per_step_);
      break;
    case 3:
      phase_done = extend_symbolic_partly(reordered_->augmented_upper, &reordered_->augmented_symbolic,
                                          analysis_entries_per_step_);
      break;
    default:
      throw std::logic_error("StepwiseReordering::step after the last step");
  }
  if (phase_done) ++step_;
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

ReorderingResult StepwiseReordering::take() {
  if (!done() || reordered_ == nullptr) throw std::logic_error("StepwiseReordering::take before the last step, or twice");
  ReorderingResult r;
  r.problem = std::move(reordered_);
  r.method = method_;
  r.seconds = seconds_;
  return r;
}

BackgroundReordering::Result BackgroundReordering::reorder(std::shared_ptr<const ProblemMatrices> snapshot,
                                                          NodeOrdering method, const std::atomic<bool>* abandoned) {
  StepwiseReordering steps(std::move(snapshot), StepwiseReordering::kAnalysisEntriesPerStep, method);
  while (!steps.done()) {
    if (abandoned != nullptr && abandoned->load(std::memory_order_relaxed)) return Result{};
    steps.step();
  }
  return steps.take();
}

void BackgroundReordering::run_when_idle() {
#ifdef __linux__
  // SCHED_IDLE: any other thread that wakes up (cplslamd's receive thread, a
  // front-end on the same machine) preempts this one at once. Measured on 2
  // cores, lock-step intel: with the default policy the re-ordering kept the
  // replayer's wake-ups waiting (arrival-to-map beyond the daemon's own
  // latency p99 1.3-1.4 ms instead of 1.0). Best effort: on failure the job
  // runs at the default policy.
  sched_param none{};
  none.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_IDLE, &none);
#endif
}

BackgroundReordering::~BackgroundReordering() {
  if (abandoned_ != nullptr) abandoned_->store(true, std::memory_order_relaxed);
}

void BackgroundReordering::start(std::shared_ptr<const ProblemMatrices> snapshot, NodeOrdering method) {
  if (job_.valid()) throw std::logic_error("BackgroundReordering::start while a job is running");
  if (snapshot == nullptr) throw std::logic_error("BackgroundReordering::start without matrices");
  // The thread owns the snapshot, the flag and the promise: it may outlive
  // this object (abandoned, see the destructor) and touches nothing else.
  // (Nothing changes here if the thread cannot be started: start() throws.)
  std::promise<Result> promise;
  std::future<Result> job = promise.get_future();
  auto abandoned = std::make_shared<std::atomic<bool>>(false);
  std::thread([snapshot = std::move(snapshot), method, abandoned, promise = std::move(promise)]() mutable {
    run_when_idle();
    try {
      promise.set_value(reorder(std::move(snapshot), method, abandoned.get()));
    } catch (...) {
      promise.set_exception(std::current_exception());
    }
  }).detach();
  job_ = std::move(job);
  abandoned_ = std::move(abandoned);
}

std::optional<BackgroundReordering::Result> BackgroundReordering::take(bool wait) {
  if (!job_.valid()) return std::nullopt;
  if (!wait && job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
  return job_.get();  // (get() leaves job_ invalid, also when it throws)
}

}  // namespace cplslam
