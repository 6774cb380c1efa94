#include "daemon/idle_priority.h"

#include <gtest/gtest.h>

#include <thread>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#endif

namespace cplslam::daemon {
namespace {

#ifdef __linux__
int own_policy() { return sched_getscheduler(0); }

TEST(IdlePriorityScope, LowersTheThreadToIdleForItsLifetimeWhereThatCanBeUndone) {
  const int before = own_policy();
  ASSERT_NE(before, SCHED_IDLE);
  {
    IdlePriorityScope idle;
    EXPECT_EQ(idle.lowered(), idle_priority_restorable());
    EXPECT_EQ(own_policy(), idle.lowered() ? SCHED_IDLE : before);
  }
  EXPECT_EQ(own_policy(), before);
}

TEST(IdlePriorityScope, AnotherThreadRestoresItEarlyOnce) {
  if (!idle_priority_restorable()) GTEST_SKIP() << "this process cannot come back from SCHED_IDLE (no CAP_SYS_NICE, RLIMIT_NICE < 20)";
  const int before = own_policy();
  IdlePriorityScope idle;
  ASSERT_TRUE(idle.lowered());
  std::thread receiver([&idle] { idle.restore(); });  // as cplslamd's receive thread does
  receiver.join();
  EXPECT_FALSE(idle.lowered());
  EXPECT_EQ(own_policy(), before);
  idle.restore();  // idempotent
  EXPECT_EQ(own_policy(), before);
}

TEST(IdlePriorityScope, LeavesAThreadThatIsAtIdleAlreadyAsItIs) {
  int inside = -1, after = -1;
  bool lowered = true;
  std::thread t([&] {
    sched_param none{};
    ASSERT_EQ(pthread_setschedparam(pthread_self(), SCHED_IDLE, &none), 0);  // lowering needs no privilege
    {
      IdlePriorityScope idle;
      lowered = idle.lowered();
      inside = own_policy();
    }
    after = own_policy();
  });
  t.join();
  EXPECT_FALSE(lowered);
  EXPECT_EQ(inside, SCHED_IDLE);
  EXPECT_EQ(after, SCHED_IDLE);  // not "restored" to anything else
}
// In a process of its own (gtest re-executes the binary for just this, so
// the probe has not run yet): RLIMIT_NICE set to `nice_limit`, then every
// privilege dropped (user nobody), then the scope. Exits 0 iff it lowered the
// thread exactly when `expect_lowered` and the policy is the old one after.
[[noreturn]] void run_unprivileged_scope(rlim_t nice_limit, bool expect_lowered) {
  const rlimit limit{nice_limit, nice_limit};
  if (setrlimit(RLIMIT_NICE, &limit) != 0 || setuid(65534) != 0) std::_Exit(2);
  const int before = own_policy();
  bool lowered = false, idle_inside = false;
  {
    IdlePriorityScope idle;
    lowered = idle.lowered();
    idle_inside = own_policy() == SCHED_IDLE;
  }
  std::_Exit(lowered == expect_lowered && idle_inside == expect_lowered && own_policy() == before ? 0 : 1);
}

TEST(IdlePriorityScope, AnUnprivilegedProcessComesBackFromIdleThroughRlimitNice) {
  // What the daemon's README offers without root: ulimit -e 20 (systemd
  // LimitNICE=0). Without it the same process must not lower the thread:
  // it could not come back.
  if (geteuid() != 0) GTEST_SKIP() << "needs root to set RLIMIT_NICE and drop privileges";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(run_unprivileged_scope(0, false), ::testing::ExitedWithCode(0), "") << "with RLIMIT_NICE 0";
  const rlimit wanted{20, 20};
  rlimit old{};
  if (getrlimit(RLIMIT_NICE, &old) != 0 || setrlimit(RLIMIT_NICE, &wanted) != 0)
    GTEST_SKIP() << "RLIMIT_NICE cannot be raised to 20 here (no CAP_SYS_RESOURCE): only the case without it ran";
  setrlimit(RLIMIT_NICE, &old);
  EXPECT_EXIT(run_unprivileged_scope(20, true), ::testing::ExitedWithCode(0), "") << "with RLIMIT_NICE 20";
}
#else
TEST(IdlePriorityScope, DoesNothingWithoutAnIdleClass) {
  IdlePriorityScope idle;
  EXPECT_FALSE(idle.lowered());
  EXPECT_FALSE(idle_priority_restorable());
}
#endif

}  // namespace
}  // namespace cplslam::daemon
