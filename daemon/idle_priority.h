// The idle scheduling class (Linux SCHED_IDLE) for the solver thread's idle
// time work (the next solve's re-ordering, SolverWorker::prepare): while it
// runs, any other thread that wakes up preempts it at once, above all a
// front-end on the same machine woken by the map just published. At the
// default policy that front-end could wait for the whole re-ordering
// (lock-step intel on 2 cores: map publication to receipt up to 1.4 ms, as
// long as the re-ordering; see daemon/README.md).
//
// A thread may always lower itself to SCHED_IDLE, but coming back needs
// CAP_SYS_NICE or an RLIMIT_NICE that allows nice 0 (ulimit -e 20; systemd
// LimitNICE=0), and a real-time policy needs privilege anyway. So the scope
// lowers the thread only if the process has been found to be able to
// restore it; otherwise the work runs at the thread's own policy.
#pragma once

#include <atomic>

#ifdef __linux__
#include <pthread.h>
#endif

namespace cplslam::daemon {

// Whether the calling thread's policy can be lowered to SCHED_IDLE and
// restored: tried once per process on a probe thread started from the first
// caller (it inherits that caller's policy), then remembered.
bool idle_priority_restorable();

// Lowers the calling thread to SCHED_IDLE for the scope's lifetime when
// idle_priority_restorable(), and restores its policy and priority after,
// or earlier on restore().
class IdlePriorityScope {
 public:
  IdlePriorityScope();
  ~IdlePriorityScope();  // restore()
  IdlePriorityScope(const IdlePriorityScope&) = delete;
  IdlePriorityScope& operator=(const IdlePriorityScope&) = delete;
  // The thread's own policy again, now (idempotent; from any thread while
  // the scope lives): cplslamd's receive thread calls it when a measurement
  // arrives, so that the step under way is not starved by other work on the
  // machine while the measurement waits for it.
  void restore();
  bool lowered() const { return lowered_.load(); }

 private:
  std::atomic<bool> lowered_{false};
  int policy_ = 0;
  int priority_ = 0;
#ifdef __linux__
  pthread_t thread_{};
#endif
};

}  // namespace cplslam::daemon
