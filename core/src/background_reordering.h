// A fresh AMD elimination order for the incremental solver's kept matrices,
// computed on another thread while solves go on with the current order
// (IncrementalSolver::prepare_in_background). The job reads only its own
// snapshot of the matrices, which nobody modifies any more (they are shared
// const: the next solve grows them into new ones, grow_problem_matrices), so
// it needs no lock; the solver takes the result when it is ready and never
// waits for it.
#pragma once

#include <future>
#include <memory>
#include <optional>

#include "problem_matrices.h"

namespace cplslam {

class BackgroundReordering {
 public:
  struct Result {
    // The snapshot in AMD's order of its own node graph (reordered_problem_matrices).
    std::shared_ptr<const ProblemMatrices> problem;
    double seconds = 0;  // the job's time on its own thread
  };

  // The job itself, on the calling thread.
  static Result reorder(const ProblemMatrices& snapshot);

  BackgroundReordering() = default;
  BackgroundReordering(const BackgroundReordering&) = delete;
  BackgroundReordering& operator=(const BackgroundReordering&) = delete;
  ~BackgroundReordering();  // waits for a running job

  // Starts re-ordering `snapshot` on a new thread. Throws std::logic_error if
  // a job is running already (take() it first).
  void start(std::shared_ptr<const ProblemMatrices> snapshot);
  // A job was started and its result not taken yet.
  bool running() const { return job_.valid(); }
  // The result, if the job has finished (or, with `wait`, once it has);
  // nullopt while it runs or if none was started. Rethrows the job's
  // exception; either way the job is then no longer running.
  std::optional<Result> take(bool wait);

 private:
  static void run_when_idle();  // lowers the calling thread's priority (Linux: SCHED_IDLE)
  std::future<Result> job_;
};

}  // namespace cplslam
