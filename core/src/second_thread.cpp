#include "second_thread.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

namespace cplslam {
namespace {

std::atomic<bool>& enabled_flag() {
  static std::atomic<bool> flag{[] {
    const char* threads = std::getenv("CPLSLAM_THREADS");
    return threads == nullptr || std::strcmp(threads, "1") != 0;
  }()};
  return flag;
}

// Outside the helper, so that a HelperWatch does not start its thread.
std::atomic<int>& watches() {  // HelperWatch objects alive
  static std::atomic<int> count{0};
  return count;
}

std::atomic<std::size_t>& sleeps() {
  static std::atomic<std::size_t> count{0};
  return count;
}

std::atomic<std::size_t>& watches_begun() {
  static std::atomic<std::size_t> count{0};
  return count;
}

class Helper {
 public:
  Helper() : thread_([this] { loop(); }) {}
  ~Helper() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_.store(true);
    }
    wake_.notify_one();
    thread_.join();
  }

  // Takes the helper for one job, or returns false if another caller has it.
  bool try_acquire() { return !busy_.exchange(true, std::memory_order_acquire); }

  void start(const std::function<void()>* job) {
    error_ = nullptr;
    done_.store(false, std::memory_order_relaxed);
    job_.store(job);  // (sequentially consistent with sleeping_, below)
    if (sleeping_.load()) {
      std::lock_guard<std::mutex> lock(mutex_);
      wake_.notify_one();
    }
  }

  // Takes the started job back if the helper has not begun it (it had no
  // core: the caller then runs it rather than wait for one).
  bool reclaim() { return job_.exchange(nullptr) != nullptr; }

  // Waits for the started job (spinning: the two halves take about as long)
  // unless it was reclaimed, and releases the helper; returns the job's
  // exception, if any.
  std::exception_ptr finish(bool reclaimed) {
    std::exception_ptr e;
    if (!reclaimed) {
      while (!done_.load(std::memory_order_acquire)) std::this_thread::yield();
      e = error_;
    }
    busy_.store(false, std::memory_order_release);
    return e;
  }

 private:
  // After a job the helper watches for the next one for kWatch before it
  // sleeps: a solve's substitutions come tens of microseconds apart, and a
  // sleeping thread takes ~10 us to wake (measured on the 2-vCPU VM).
  static constexpr std::chrono::microseconds kWatch{200};

  void loop() {
    while (true) {
      const std::function<void()>* job = nullptr;
      const auto until = std::chrono::steady_clock::now() + kWatch;
      while ((job = job_.exchange(nullptr)) == nullptr && !quit_.load() &&
             (watches().load(std::memory_order_relaxed) > 0 || std::chrono::steady_clock::now() < until))
        std::this_thread::yield();
      if (job == nullptr) {
        std::unique_lock<std::mutex> lock(mutex_);
        sleeping_.store(true);
        const auto woken = [this] { return quit_.load() || job_.load() != nullptr; };
        if (!woken()) {
          sleeps().fetch_add(1, std::memory_order_relaxed);
          wake_.wait(lock, woken);
        }
        sleeping_.store(false);
        if (quit_.load()) return;
        continue;
      }
      try {
        (*job)();
      } catch (...) {
        error_ = std::current_exception();
      }
      done_.store(true, std::memory_order_release);
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  // start() stores the job, then reads sleeping_; the helper stores
  // sleeping_, then reads the job (under the mutex): one of them sees the
  // other's store (both sequentially consistent), so no job is missed.
  std::atomic<const std::function<void()>*> job_{nullptr};
  std::atomic<bool> sleeping_{false};
  std::atomic<bool> quit_{false};
  std::exception_ptr error_;  // written by the helper before done_, read after
  std::atomic<bool> done_{false};
  std::atomic<bool> busy_{false};
  std::thread thread_;  // last: started once the members above exist
};

Helper& helper() {
  static Helper h;
  return h;
}

}  // namespace

HelperWatch::HelperWatch() {
  watches().fetch_add(1, std::memory_order_relaxed);
  watches_begun().fetch_add(1, std::memory_order_relaxed);
}

HelperWatch::~HelperWatch() { watches().fetch_sub(1, std::memory_order_relaxed); }

std::size_t helper_sleeps() { return sleeps().load(std::memory_order_relaxed); }

std::size_t helper_watches_begun() { return watches_begun().load(std::memory_order_relaxed); }

bool second_thread_enabled() { return enabled_flag().load(std::memory_order_relaxed); }

void set_second_thread(bool enabled) { enabled_flag().store(enabled, std::memory_order_relaxed); }

void run_beside(const std::function<void()>& other, const std::function<void()>& own) {
  if (!second_thread_enabled() || !helper().try_acquire()) {
    own();
    other();
    return;
  }
  Helper& h = helper();
  h.start(&other);
  std::exception_ptr own_error, other_error;
  try {
    own();
  } catch (...) {
    own_error = std::current_exception();
  }
  const bool reclaimed = h.reclaim();
  if (reclaimed) {
    try {
      other();
    } catch (...) {
      other_error = std::current_exception();
    }
  }
  if (const std::exception_ptr e = h.finish(reclaimed)) other_error = e;
  if (own_error) std::rethrow_exception(own_error);
  if (other_error) std::rethrow_exception(other_error);
}

}  // namespace cplslam
