// run_beside: both jobs run, at the same time when the helper is free (each
// waits for the other), one after the other on the caller when it is busy or
// disabled, and the helper's half on the caller if it had not begun it;
// exceptions from either side reach the caller; a HelperWatch keeps the
// helper awake between jobs.
#include "second_thread.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace cplslam {
namespace {

class SecondThread : public ::testing::Test {
 protected:
  void SetUp() override { was_ = second_thread_enabled(); }
  void TearDown() override { set_second_thread(was_); }
  bool was_ = true;
};

// Both sides wait (bounded) for the other to start: they only both finish
// early if they ran at the same time, on two threads.
bool ran_at_once() {
  std::atomic<int> started{0};
  bool met[2] = {false, false};
  const auto side = [&](int i) {
    ++started;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (started.load() < 2 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    met[i] = started.load() == 2;
  };
  std::thread::id other_id, own_id;
  run_beside([&] { other_id = std::this_thread::get_id(); side(0); },
             [&] { own_id = std::this_thread::get_id(); side(1); });
  return met[0] && met[1] && own_id == std::this_thread::get_id() && other_id != own_id;
}

TEST_F(SecondThread, RunsBothJobsAtOnce) {
  set_second_thread(true);
  EXPECT_TRUE(ran_at_once());
}

// A caller done with its own half before the helper began the other takes
// that half back: each job still runs exactly once.
TEST_F(SecondThread, AHalfTheHelperHasNotBegunIsTakenBackAndRunsOnce) {
  set_second_thread(true);
  int other_runs = 0, own_runs = 0;
  for (int i = 0; i < 1000; ++i) run_beside([&] { ++other_runs; }, [&] { ++own_runs; });
  EXPECT_EQ(other_runs, 1000);
  EXPECT_EQ(own_runs, 1000);
  EXPECT_TRUE(ran_at_once());  // and the helper still serves
}

TEST_F(SecondThread, DisabledRunsBothOnTheCaller) {
  set_second_thread(false);
  std::vector<std::string> order;
  std::thread::id other_id;
  run_beside([&] { other_id = std::this_thread::get_id(); order.push_back("other"); },
             [&] { order.push_back("own"); });
  EXPECT_EQ(order, (std::vector<std::string>{"own", "other"}));
  EXPECT_EQ(other_id, std::this_thread::get_id());
}

TEST_F(SecondThread, ExceptionsFromEitherSideReachTheCaller) {
  set_second_thread(true);
  bool own_ran = false;
  try {
    run_beside([] { throw std::runtime_error("other failed"); }, [&] { own_ran = true; });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "other failed");
  }
  EXPECT_TRUE(own_ran);
  bool other_ran = false;
  try {
    run_beside([&] { other_ran = true; }, [] { throw std::runtime_error("own failed"); });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "own failed");
  }
  EXPECT_TRUE(other_ran);  // the helper's job finished before the caller returned
  EXPECT_TRUE(ran_at_once());  // the helper is free again
}

// While a HelperWatch exists the helper does not sleep between jobs (a
// solve's come up to ~2 ms apart); without one it sleeps 200 us after its last.
TEST_F(SecondThread, AWatchKeepsTheHelperAwakeBetweenJobs) {
  set_second_thread(true);
  {
    const HelperWatch watch;
    ASSERT_TRUE(ran_at_once());  // the helper ran a job: it is awake now
    const std::size_t before = helper_sleeps();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(helper_sleeps(), before);
    EXPECT_TRUE(ran_at_once());
  }
  // (Counted from before the job: however late this thread reads the count
  // again, the helper's sleep after that job is in it.)
  const std::size_t before = helper_sleeps();
  ASSERT_TRUE(ran_at_once());
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (helper_sleeps() == before && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_GT(helper_sleeps(), before);
}

// Callers on several threads at once: the helper serves one at a time, the
// others run both jobs themselves; every job runs exactly once.
TEST_F(SecondThread, ConcurrentCallersEachGetBothJobsDone) {
  set_second_thread(true);
  std::atomic<int> other_runs{0}, own_runs{0};
  std::vector<std::thread> callers;
  for (int t = 0; t < 4; ++t)
    callers.emplace_back([&] {
      for (int i = 0; i < 200; ++i) run_beside([&] { ++other_runs; }, [&] { ++own_runs; });
    });
  for (auto& c : callers) c.join();
  EXPECT_EQ(other_runs.load(), 800);
  EXPECT_EQ(own_runs.load(), 800);
}

}  // namespace
}  // namespace cplslam
