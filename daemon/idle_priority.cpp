#include "daemon/idle_priority.h"

#include <thread>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#endif

namespace cplslam::daemon {
namespace {

#ifdef __linux__
bool set_policy(int policy, int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), policy, &p) == 0;
}

bool get_policy(int* policy, int* priority) {
  sched_param p{};
  if (pthread_getschedparam(pthread_self(), policy, &p) != 0) return false;
  *priority = p.sched_priority;
  return true;
}

// On a thread of its own (with the caller's policy, inherited), which it
// may leave at SCHED_IDLE if restoring fails.
bool probe() {
  bool ok = false;
  std::thread t([&ok] {
    int policy = 0, priority = 0;
    ok = get_policy(&policy, &priority) && policy != SCHED_IDLE && set_policy(SCHED_IDLE, 0) &&
         set_policy(policy, priority);
  });
  t.join();
  return ok;
}
#endif

}  // namespace

bool idle_priority_restorable() {
#ifdef __linux__
  static const bool restorable = probe();
  return restorable;
#else
  return false;
#endif
}

IdlePriorityScope::IdlePriorityScope() {
#ifdef __linux__
  if (!idle_priority_restorable() || !get_policy(&policy_, &priority_) || policy_ == SCHED_IDLE) return;
  thread_ = pthread_self();
  lowered_.store(set_policy(SCHED_IDLE, 0));
#endif
}

IdlePriorityScope::~IdlePriorityScope() { restore(); }

void IdlePriorityScope::restore() {
#ifdef __linux__
  if (!lowered_.exchange(false)) return;
  sched_param p{};
  p.sched_priority = priority_;
  pthread_setschedparam(thread_, policy_, &p);
#endif
}

}  // namespace cplslam::daemon
