#include "second_thread.h"

#include <atomic>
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

class Helper {
 public:
  Helper() : thread_([this] { loop(); }) {}
  ~Helper() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  // Takes the helper for one job, or returns false if another caller has it.
  bool try_acquire() { return !busy_.exchange(true, std::memory_order_acquire); }

  void start(const std::function<void()>* job) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = job;
      error_ = nullptr;
      done_.store(false, std::memory_order_relaxed);
    }
    wake_.notify_one();
  }

  // Waits for the started job (spinning: the two halves take about as long)
  // and releases the helper; returns the job's exception, if any.
  std::exception_ptr finish() {
    while (!done_.load(std::memory_order_acquire)) std::this_thread::yield();
    std::exception_ptr e = error_;
    busy_.store(false, std::memory_order_release);
    return e;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return quit_ || job_ != nullptr; });
      if (quit_) return;
      const std::function<void()>* job = job_;
      job_ = nullptr;
      lock.unlock();
      try {
        (*job)();
      } catch (...) {
        error_ = std::current_exception();
      }
      done_.store(true, std::memory_order_release);
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  const std::function<void()>* job_ = nullptr;
  bool quit_ = false;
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
  std::exception_ptr own_error;
  try {
    own();
  } catch (...) {
    own_error = std::current_exception();
  }
  const std::exception_ptr other_error = h.finish();
  if (own_error) std::rethrow_exception(own_error);
  if (other_error) std::rethrow_exception(other_error);
}

}  // namespace cplslam
