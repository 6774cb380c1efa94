// A fresh elimination order (AMD's, or nested dissection's) for the
// incremental solver's kept matrices, computed in steps that an idle thread
// can stop between when work arrives (StepwiseReordering,
// IncrementalSolver::prepare), or on another thread while solves go on with
// the current order (IncrementalSolver::prepare_in_background). The job reads
// only its own snapshot of the matrices, which nobody modifies any more (they
// are shared const, and a solve grows matrices in place only if nothing else
// holds them: else into new ones, grow_problem_matrices), so it needs no lock;
// the solver takes the result when it is ready and never waits for it.
#pragma once

#include <atomic>
#include <cstddef>
#include <future>
#include <memory>
#include <optional>

#include "problem_matrices.h"

namespace cplslam {

struct ReorderingResult {
  // The snapshot in the method's order of its own node graph (reordered_problem_matrices).
  std::shared_ptr<const ProblemMatrices> problem;
  NodeOrdering method = NodeOrdering::kAmd;
  double seconds = 0;  // the job's time (its steps', on the thread that ran them)
};

// Augmented factorization flops per graph entry (GraphPrefix::entries) of
// `p`'s order: what the incremental solver measures fill by.
double fill_per_entry(const ProblemMatrices& p);

// Whether `r` replaces the current order, computed for a graph of
// `ordered_entries` entries at `fill_at_order` flops per entry: a result of
// an older graph never does (a solve ordered afresh meanwhile), one of a
// newer graph always, one of the same graph (the other method's order of the
// snapshot the current one came from) only if it needs fewer flops.
bool replaces(const ReorderingResult& r, std::size_t ordered_entries, double fill_at_order);

// The re-ordering of a snapshot in steps (the method's order of the node
// graph; the entries moved into the new order; Lambda's symbolic analysis; the augmented
// matrix's), so that cplslamd's solver thread, which re-orders while its
// queue is empty, is at most one step late for the next measurement. The two
// analyses go in pieces of about kAnalysisEntriesPerStep entries of L each
// (extend_symbolic_partly; on intel's augmented matrix a whole analysis took
// 0.35 ms on average in lock-step, the longest wait behind a step after AMD's
// 0.41 ms); AMD and the move are one step each. Holds the snapshot: it may
// be resumed after solves of a newer graph (the result is of the snapshot's).
class StepwiseReordering {
 public:
  static constexpr std::size_t kAnalysisEntriesPerStep = 8192;
  explicit StepwiseReordering(std::shared_ptr<const ProblemMatrices> snapshot,
                              std::size_t analysis_entries_per_step = kAnalysisEntriesPerStep,
                              NodeOrdering method = NodeOrdering::kAmd);
  bool done() const { return step_ == kSteps; }
  // GraphPrefix::entries() of the snapshot it re-orders.
  std::size_t snapshot_entries() const { return snapshot_->entries(); }
  // Does the next step (std::logic_error once done()).
  void step();
  // The result once done() (std::logic_error before), once.
  ReorderingResult take();

 private:
  static constexpr int kSteps = 4;
  std::shared_ptr<const ProblemMatrices> snapshot_;
  std::size_t analysis_entries_per_step_;
  NodeOrdering method_;
  int step_ = 0;  // phase: the order, move, Lambda's analysis, the augmented one's
  NodeOrder order_;
  std::shared_ptr<ProblemMatrices> reordered_;
  double seconds_ = 0;
};

class BackgroundReordering {
 public:
  using Result = ReorderingResult;

  // The job itself, on the calling thread (all of StepwiseReordering's steps).
  // Once `*abandoned` is set it stops before its next step, with no result
  // (Result::problem null).
  static Result reorder(std::shared_ptr<const ProblemMatrices> snapshot, NodeOrdering method = NodeOrdering::kAmd,
                        const std::atomic<bool>* abandoned = nullptr);

  BackgroundReordering() = default;
  BackgroundReordering(const BackgroundReordering&) = delete;
  BackgroundReordering& operator=(const BackgroundReordering&) = delete;
  // Abandons a running job instead of waiting for it: the job's thread runs
  // at idle priority, so on a machine that other work keeps busy it may get
  // almost no CPU (measured: nested dissection of city10000's matrices,
  // 0.1 s alone, took 35 s beside two busy loops on 2 cores). It stops before
  // its next step (nested dissection's order is one step) and frees its
  // snapshot then; its result is dropped.
  ~BackgroundReordering();

  // Starts re-ordering `snapshot` on a new thread. Throws std::logic_error if
  // a job is running already (take() it first).
  void start(std::shared_ptr<const ProblemMatrices> snapshot, NodeOrdering method = NodeOrdering::kAmd);
  // A job was started and its result not taken yet.
  bool running() const { return job_.valid(); }
  // The result, if the job has finished (or, with `wait`, once it has);
  // nullopt while it runs or if none was started. Rethrows the job's
  // exception; either way the job is then no longer running.
  std::optional<Result> take(bool wait);

 private:
  static void run_when_idle();  // lowers the calling thread's priority (Linux: SCHED_IDLE)
  std::future<Result> job_;     // (of a std::promise: its destruction does not wait)
  std::shared_ptr<std::atomic<bool>> abandoned_;
};

}  // namespace cplslam
