#include "daemon/idle_priority.h"

#include <gtest/gtest.h>

#include <thread>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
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
#else
TEST(IdlePriorityScope, DoesNothingWithoutAnIdleClass) {
  IdlePriorityScope idle;
  EXPECT_FALSE(idle.lowered());
  EXPECT_FALSE(idle_priority_restorable());
}
#endif

}  // namespace
}  // namespace cplslam::daemon
