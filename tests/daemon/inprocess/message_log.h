// Collects every message of one LCM type that a test subscribes to; the
// callbacks run on the daemon's receive thread, the test waits on them.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace cplslam::daemon::testing {

template <typename Message>
class MessageLog {
 public:
  // lcm.subscribe(channel, &MessageLog<T>::on_message, &log)
  void on_message(const lcm::ReceiveBuffer*, const std::string&, const Message* m) {
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(*m);
    changed_.notify_all();
  }
  // Waits until the newest message satisfies `pred`.
  bool wait(const std::function<bool(const Message&)>& pred, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return !messages_.empty() && pred(messages_.back()); });
  }
  Message last() {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.back();
  }
  std::vector<Message> all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.clear();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Message> messages_;
};

}  // namespace cplslam::daemon::testing
