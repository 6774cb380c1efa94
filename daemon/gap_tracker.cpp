#include "daemon/gap_tracker.h"

#include <iterator>
#include <limits>

namespace cplslam::daemon {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

// Number of integers strictly between a and b (a < b), saturating.
std::int64_t between(std::int64_t a, std::int64_t b) {
  const std::uint64_t d = static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a) - 1;
  return d > static_cast<std::uint64_t>(kMax) ? kMax : static_cast<std::int64_t>(d);
}

std::int64_t add_saturating(std::int64_t a, std::int64_t b) {
  return a > kMax - b ? kMax : a + b;
}

}  // namespace

void GapTracker::observe(std::int64_t source, std::int64_t sequence) {
  std::lock_guard<std::mutex> lock(mutex_);
  Intervals& iv = received_[source];
  // The interval starting at or before `sequence`, if any.
  auto next = iv.upper_bound(sequence);
  if (next != iv.begin()) {
    auto prev = std::prev(next);
    if (sequence <= prev->second) return;  // already received
    if (prev->second != kMax && prev->second + 1 == sequence) {
      prev->second = sequence;
      // Joins the next interval?
      if (next != iv.end() && sequence != kMax && next->first == sequence + 1) {
        prev->second = next->second;
        iv.erase(next);
      }
      return;
    }
  }
  if (next != iv.end() && sequence != kMax && next->first == sequence + 1) {
    const std::int64_t last = next->second;
    iv.erase(next);
    iv.emplace(sequence, last);
    return;
  }
  iv.emplace(sequence, sequence);
}

GapSnapshot GapTracker::snapshot(std::size_t max_ranges) const {
  std::lock_guard<std::mutex> lock(mutex_);
  GapSnapshot s;
  s.sources.reserve(received_.size());
  for (const auto& [source, iv] : received_) {
    if (iv.empty()) continue;
    SourceGaps g;
    g.source = source;
    g.lowest = iv.begin()->first;
    g.highest = iv.rbegin()->second;
    for (auto it = iv.begin(), nx = std::next(it); nx != iv.end(); it = nx, ++nx) {
      g.missing = add_saturating(g.missing, between(it->second, nx->first));
      if (s.ranges.size() < max_ranges) {
        s.ranges.push_back({source, it->second + 1, nx->first - 1});
      } else {
        s.truncated = true;
      }
    }
    s.missing = add_saturating(s.missing, g.missing);
    s.sources.push_back(g);
  }
  return s;
}

std::size_t GapTracker::num_sources() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_.size();
}

}  // namespace cplslam::daemon
