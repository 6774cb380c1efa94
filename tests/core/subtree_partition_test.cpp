// partition_subtrees: every row in exactly one of the two sets or the rest;
// each set closed under descendants (a row's children are in its set) and
// the rest closed under ancestors; the sets balanced where the tree allows;
// nothing split below CholeskySymbolic::kPartitionFlops; bad trees refused.
#include "subtree_partition.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "cholesky_symbolic.h"
#include "random_sparse.h"

namespace cplslam {
namespace {

// The invariants UpLookingCholesky relies on.
void expect_valid(const SubtreePartition& split, const std::vector<long>& parent) {
  const long n = static_cast<long>(parent.size());
  ASSERT_EQ(split.covered, n);
  std::vector<int> where(parent.size(), -1);
  const std::vector<int>* lists[3] = {&split.rows[0], &split.rows[1], &split.rest};
  for (int l = 0; l < 3; ++l)
    for (std::size_t q = 0; q < lists[l]->size(); ++q) {
      const int k = (*lists[l])[q];
      ASSERT_TRUE(k >= 0 && k < n) << k;
      EXPECT_EQ(where[k], -1) << "row " << k << " listed twice";
      where[k] = l;
      if (q > 0) {
        EXPECT_LT((*lists[l])[q - 1], k) << "list " << l << " not increasing";
      }
    }
  for (long k = 0; k < n; ++k) {
    ASSERT_NE(where[k], -1) << "row " << k << " in no list";
    const long p = parent[k];
    if (where[k] == 2) {
      EXPECT_TRUE(p < 0 || where[p] == 2) << "rest row " << k << " has parent " << p << " in set " << where[p];
    } else if (p >= 0) {
      EXPECT_TRUE(where[p] == where[k] || where[p] == 2)
          << "row " << k << " (set " << where[k] << ") has parent " << p << " in set " << where[p];
    }
  }
}

// Two chains of `length` rows under a shared chain of `top` rows.
std::vector<long> two_chains(long length, long top) {
  std::vector<long> parent;
  for (int chain = 0; chain < 2; ++chain)
    for (long k = 0; k < length; ++k) parent.push_back(k + 1 < length ? static_cast<long>(parent.size()) + 1 : 2 * length);
  for (long k = 0; k < top; ++k) parent.push_back(k + 1 < top ? 2 * length + k + 1 : -1);
  return parent;
}

TEST(SubtreePartition, TwoEqualSubtreesGoToTwoSetsAndTheirAncestorsToTheRest) {
  const std::vector<long> parent = two_chains(50, 5);
  const std::vector<long> counts(parent.size(), 10);
  const SubtreePartition split = partition_subtrees(parent, counts);
  expect_valid(split, parent);
  EXPECT_EQ(split.rows[0].size(), 50u);
  EXPECT_EQ(split.rows[1].size(), 50u);
  EXPECT_EQ(split.rest.size(), 5u);
  EXPECT_DOUBLE_EQ(split.work[0], 5000);
  EXPECT_DOUBLE_EQ(split.rest_work, 500);
  EXPECT_NEAR(split.speedup(), 10500.0 / 5500.0, 1e-12);
}

TEST(SubtreePartition, AForestIsDealtOutLargestFirst) {
  // Roots only (a diagonal matrix's tree): 3, 3, 2, 2, 2 work units each.
  const std::vector<long> parent(5, -1);
  const std::vector<long> counts = {1, 1, 1, 1, 1};
  const SubtreePartition split = partition_subtrees(parent, counts);
  expect_valid(split, parent);
  EXPECT_TRUE(split.rest.empty());
  EXPECT_DOUBLE_EQ(split.work[0] + split.work[1], 5);
  EXPECT_LE(std::abs(split.work[0] - split.work[1]), 1);
}

TEST(SubtreePartition, RandomFactorsSplitValidly) {
  for (const unsigned seed : {1u, 2u, 3u, 4u}) {
    CholeskySymbolic s;
    extend_symbolic(testing::grown_upper<double>(90, 90, seed), &s);
    expect_valid(partition_subtrees(s.parent, s.column_counts), s.parent);
  }
  const SubtreePartition none = partition_subtrees({}, {});
  EXPECT_TRUE(none.empty());
  EXPECT_DOUBLE_EQ(none.speedup(), 1.0);
}

TEST(SubtreePartition, KeptAnalysesSplitFromTheirThresholdOnAndKeepTheSplitForFewNewRows) {
  CholeskySymbolic small;
  extend_symbolic(testing::grown_upper<double>(20, 20, 1), &small);
  ASSERT_LT(small.flops, CholeskySymbolic::kPartitionFlops);
  EXPECT_TRUE(small.partition.empty());
  CholeskySymbolic s;
  extend_symbolic(testing::grown_upper<double>(96, 96, 1), &s);
  ASSERT_GE(s.flops, CholeskySymbolic::kPartitionFlops);
  EXPECT_EQ(s.partition.covered, 96);
  extend_symbolic(testing::grown_upper<double>(96, 100, 1), &s);  // 4 of 100 new: kept
  EXPECT_EQ(s.partition.covered, 96);
  extend_symbolic(testing::grown_upper<double>(96, 110, 1), &s);  // 14 of 110: split again
  EXPECT_EQ(s.partition.covered, 110);
  expect_valid(s.partition, s.parent);
}

TEST(SubtreePartition, RefusesATreeThatIsNotOne) {
  try {
    partition_subtrees({1, 0}, {1, 1});
    FAIL() << "a cycle was split";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "partition_subtrees: column 1 has parent 0");
  }
  try {
    partition_subtrees({-1, -1}, {1});
    FAIL() << "mismatched sizes were split";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "partition_subtrees: 1 column counts for 2 columns");
  }
}

}  // namespace
}  // namespace cplslam
