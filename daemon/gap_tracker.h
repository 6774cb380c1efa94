// Per-source sequence bookkeeping for loss detection. UDP multicast drops
// messages; every measurement carries (source, sequence), and a sender
// numbers its measurements consecutively. The tracker records which
// sequence numbers arrived (accepted, or rejected for a reason other than
// being a duplicate: a bad measurement was received and resending it will not
// help) as merged intervals, and reports per source the lowest and highest
// received and the missing ranges in between. Thread-safe.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <vector>

namespace cplslam::daemon {

struct SourceGaps {
  std::int64_t source = 0;
  std::int64_t lowest = 0;   // lowest sequence received
  std::int64_t highest = 0;  // highest sequence received
  std::int64_t missing = 0;  // in [lowest, highest], not received (saturates at INT64_MAX)
};

struct GapRange {
  std::int64_t source = 0;
  std::int64_t first = 0;  // inclusive
  std::int64_t last = 0;   // inclusive
};

struct GapSnapshot {
  std::vector<SourceGaps> sources;  // by source id
  std::vector<GapRange> ranges;     // by source, then sequence; at most max_ranges
  bool truncated = false;           // more ranges than listed
  std::int64_t missing = 0;         // sum over sources (saturating)
};

class GapTracker {
 public:
  void observe(std::int64_t source, std::int64_t sequence);
  GapSnapshot snapshot(std::size_t max_ranges = 1024) const;
  std::size_t num_sources() const;

 private:
  // Received sequence numbers of one source as disjoint, non-adjacent
  // intervals first -> last (inclusive).
  using Intervals = std::map<std::int64_t, std::int64_t>;
  mutable std::mutex mutex_;
  std::map<std::int64_t, Intervals> received_;
};

}  // namespace cplslam::daemon
