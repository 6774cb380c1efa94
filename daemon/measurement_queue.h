// The hand-over from the receive thread to the solver thread. push() only
// takes a short lock, so the receiver never waits on the solver; take_all()
// returns everything queued at once, which is how updates are coalesced.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <vector>

#include "daemon/measurement_record.h"

namespace cplslam::daemon {

class MeasurementQueue {
 public:
  // Appends in order. Records pushed after close() are still queued (the
  // solver's final drain takes them), so nothing accepted is lost.
  void push(std::vector<MeasurementRecord> records);
  void push(MeasurementRecord record);

  // Waits until something is queued, close() is called or `timeout` passes,
  // then returns all queued records in arrival order (possibly none). For the
  // first `spin` of the wait it polls instead of sleeping: a core that goes
  // idle comes back slow (measured on this 2-vCPU VM: a solve right after
  // 50 us asleep takes 20-36% longer than one after 300 us of polling).
  std::vector<MeasurementRecord> take_all(std::chrono::milliseconds timeout,
                                          std::chrono::microseconds spin = std::chrono::microseconds(0));

  // Wakes every waiter; afterwards take_all() no longer waits.
  void close();
  bool closed() const;
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<MeasurementRecord> records_;
  bool closed_ = false;
  std::atomic<bool> ready_hint_{false};  // records_ non-empty or closed_, for polling without the lock
};

}  // namespace cplslam::daemon
