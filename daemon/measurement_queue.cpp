#include "daemon/measurement_queue.h"

#include <algorithm>
#include <iterator>
#include <thread>
#include <utility>

namespace cplslam::daemon {

void MeasurementQueue::push(std::vector<MeasurementRecord> records) {
  if (records.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (records_.empty()) {
      records_ = std::move(records);
    } else {
      records_.insert(records_.end(), std::make_move_iterator(records.begin()),
                      std::make_move_iterator(records.end()));
    }
    ready_hint_.store(true, std::memory_order_release);
  }
  ready_.notify_one();
}

void MeasurementQueue::push(MeasurementRecord record) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    records_.push_back(std::move(record));
    ready_hint_.store(true, std::memory_order_release);
  }
  ready_.notify_one();
}

std::vector<MeasurementRecord> MeasurementQueue::take_all(std::chrono::milliseconds timeout,
                                                          std::chrono::microseconds spin) {
  const auto start = std::chrono::steady_clock::now();
  const auto spin_until = start + std::min<std::chrono::steady_clock::duration>(spin, timeout);
  while (!ready_hint_.load(std::memory_order_acquire) && std::chrono::steady_clock::now() < spin_until)
    std::this_thread::yield();
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait_until(lock, start + timeout, [this] { return closed_ || !records_.empty(); });
  std::vector<MeasurementRecord> out;
  out.swap(records_);
  ready_hint_.store(closed_, std::memory_order_release);
  return out;
}

void MeasurementQueue::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    ready_hint_.store(true, std::memory_order_release);
  }
  ready_.notify_all();
}

bool MeasurementQueue::closed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return closed_;
}

std::size_t MeasurementQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_.size();
}

}  // namespace cplslam::daemon
