#include "daemon/measurement_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace cplslam::daemon {
namespace {

using namespace std::chrono_literals;

MeasurementRecord record(std::int64_t sequence) {
  MeasurementRecord r;
  r.source = 1;
  r.sequence = sequence;
  r.measurement = PoseMeasurement{sequence, sequence + 1, 1, 0, 0, 1, 1};
  return r;
}

TEST(MeasurementQueue, TakeAllCoalescesEverythingQueuedInOrder) {
  MeasurementQueue q;
  q.push(record(0));
  q.push(std::vector<MeasurementRecord>{record(1), record(2)});
  q.push(std::vector<MeasurementRecord>{});
  q.push(record(3));
  EXPECT_EQ(q.size(), 4u);
  const auto all = q.take_all(0ms);
  ASSERT_EQ(all.size(), 4u);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].sequence, static_cast<int>(i));
  EXPECT_EQ(q.size(), 0u);
  EXPECT_TRUE(q.take_all(0ms).empty());
}

TEST(MeasurementQueue, TakeAllTimesOutWhenEmpty) {
  MeasurementQueue q;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(q.take_all(30ms).empty());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 25ms);
}

// What a waiter (take_all(10 s, spin)) gets when record(sequence) is pushed 20 ms later.
std::vector<MeasurementRecord> take_while_pushing(MeasurementQueue& q, std::chrono::microseconds spin,
                                                  std::int64_t sequence) {
  std::vector<MeasurementRecord> got;
  std::thread consumer([&] { got = q.take_all(10s, spin); });
  std::this_thread::sleep_for(20ms);
  q.push(record(sequence));
  consumer.join();
  return got;
}

TEST(MeasurementQueue, PollingWaiterTakesWhatArrivesDuringItsSpinAndStillTimesOut) {
  MeasurementQueue q;
  const auto got = take_while_pushing(q, 5s, 4);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sequence, 4);
  // The spin never outlasts the timeout, and an empty take does not leave a stale hint.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(q.take_all(30ms, 10s).empty());
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 25ms);
  EXPECT_LT(waited, 5s);
  q.close();
  EXPECT_TRUE(q.take_all(10s, 10s).empty());  // closed: returns at once
}

TEST(MeasurementQueue, WaiterWakesOnPushAndOnClose) {
  MeasurementQueue q;
  std::vector<MeasurementRecord> got = take_while_pushing(q, 0us, 7);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sequence, 7);

  const auto t0 = std::chrono::steady_clock::now();
  std::thread waiter([&] { got = q.take_all(10s); });
  std::this_thread::sleep_for(20ms);
  q.close();
  waiter.join();
  EXPECT_TRUE(got.empty());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_TRUE(q.closed());
  // Records pushed after close are kept for the final drain.
  q.push(record(8));
  EXPECT_EQ(q.take_all(10s).size(), 1u);
}

TEST(MeasurementQueue, ConcurrentProducerLosesAndReordersNothing) {
  MeasurementQueue q;
  constexpr int kN = 20000;
  std::thread producer([&] {
    for (int i = 0; i < kN; ++i) q.push(record(i));
  });
  std::vector<std::int64_t> seen;
  int takes = 0;
  while (static_cast<int>(seen.size()) < kN) {
    for (const auto& r : q.take_all(100ms)) seen.push_back(r.sequence);
    ++takes;
  }
  producer.join();
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(kN));
  for (int i = 0; i < kN; ++i) ASSERT_EQ(seen[i], i);
  EXPECT_GE(takes, 1);
}

}  // namespace
}  // namespace cplslam::daemon
