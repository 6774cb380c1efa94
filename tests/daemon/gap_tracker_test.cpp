// Per-source loss detection from sequence numbers.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "daemon/gap_tracker.h"

namespace cplslam::daemon {
namespace {

TEST(GapTracker, NoGapsWhenConsecutive) {
  GapTracker t;
  for (std::int64_t s = 0; s < 100; ++s) t.observe(7, s);
  const GapSnapshot g = t.snapshot();
  ASSERT_EQ(g.sources.size(), 1u);
  EXPECT_EQ(g.sources[0].source, 7);
  EXPECT_EQ(g.sources[0].lowest, 0);
  EXPECT_EQ(g.sources[0].highest, 99);
  EXPECT_EQ(g.sources[0].missing, 0);
  EXPECT_TRUE(g.ranges.empty());
  EXPECT_EQ(g.missing, 0);
}

TEST(GapTracker, ReportsMissingRangesPerSourceAndFillsThem) {
  GapTracker t;
  for (std::int64_t s : {0, 1, 2, 5, 6, 9}) t.observe(1, s);
  for (std::int64_t s : {10, 12}) t.observe(2, s);
  t.observe(1, 6);  // a duplicate changes nothing
  GapSnapshot g = t.snapshot();
  ASSERT_EQ(g.sources.size(), 2u);
  EXPECT_EQ(g.sources[0].missing, 4);  // 3 4 7 8
  EXPECT_EQ(g.sources[1].missing, 1);  // 11
  EXPECT_EQ(g.missing, 5);
  ASSERT_EQ(g.ranges.size(), 3u);
  EXPECT_EQ(g.ranges[0].source, 1);
  EXPECT_EQ(g.ranges[0].first, 3);
  EXPECT_EQ(g.ranges[0].last, 4);
  EXPECT_EQ(g.ranges[1].first, 7);
  EXPECT_EQ(g.ranges[1].last, 8);
  EXPECT_EQ(g.ranges[2].source, 2);
  EXPECT_EQ(g.ranges[2].first, 11);
  EXPECT_EQ(g.ranges[2].last, 11);
  // Resent out of order: every gap closes, intervals merge.
  for (std::int64_t s : {8, 3, 7, 4}) t.observe(1, s);
  t.observe(2, 11);
  g = t.snapshot();
  EXPECT_EQ(g.missing, 0);
  EXPECT_TRUE(g.ranges.empty());
  EXPECT_EQ(g.sources[0].lowest, 0);
  EXPECT_EQ(g.sources[0].highest, 9);
  // Something older than anything seen extends the range down.
  t.observe(2, 5);
  g = t.snapshot();
  EXPECT_EQ(g.sources[1].lowest, 5);
  EXPECT_EQ(g.sources[1].missing, 4);  // 6..9
}

TEST(GapTracker, RangesAreCappedAndExtremesSaturate) {
  GapTracker t;
  for (std::int64_t s = 0; s < 40; s += 2) t.observe(3, s);
  GapSnapshot g = t.snapshot(5);
  EXPECT_EQ(g.ranges.size(), 5u);
  EXPECT_TRUE(g.truncated);
  EXPECT_EQ(g.sources[0].missing, 19);
  GapTracker e;
  e.observe(4, std::numeric_limits<std::int64_t>::min());
  e.observe(4, std::numeric_limits<std::int64_t>::max());
  e.observe(4, std::numeric_limits<std::int64_t>::max());
  g = e.snapshot();
  EXPECT_EQ(g.sources[0].missing, std::numeric_limits<std::int64_t>::max());
  ASSERT_EQ(g.ranges.size(), 1u);
  EXPECT_EQ(g.ranges[0].first, std::numeric_limits<std::int64_t>::min() + 1);
  EXPECT_EQ(g.ranges[0].last, std::numeric_limits<std::int64_t>::max() - 1);
}

}  // namespace
}  // namespace cplslam::daemon
