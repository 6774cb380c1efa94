// EliminationForest::partition: every row in exactly one of the two sets or
// the rest; each set closed under descendants (a row's children are in its
// set) and the rest closed under ancestors; the sets balanced where the tree allows;
// nothing split below CholeskySymbolic::kPartitionFlops; bad trees refused.
#include "subtree_partition.h"

#include <gtest/gtest.h>

#include <memory>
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

// own_rows[j]: column j's entries in rows of j's own set, counted from L's
// pattern by columns (each row k lists the columns j with L(k, j) != 0).
void expect_own_rows(const SubtreePartition& split, const CholeskySymbolic& s) {
  std::vector<int> set(s.size(), 2);
  for (int l = 0; l < 2; ++l)
    for (const int k : split.rows[l]) set[k] = l;
  std::vector<int> expected(s.size(), 0);
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (set[k] == 2) continue;
    ++expected[k];
    for (int q = s.row_start[k]; q < s.row_start[k + 1]; ++q) {
      const int j = s.row_columns[q];
      EXPECT_EQ(set[j], set[k]) << "row " << k << " needs column " << j << " of another set";
      ++expected[j];
    }
  }
  EXPECT_EQ(split.own_rows, expected);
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
  const SubtreePartition split = EliminationForest(parent).partition(counts);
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
  const SubtreePartition split = EliminationForest(parent).partition(counts);
  expect_valid(split, parent);
  EXPECT_TRUE(split.rest.empty());
  EXPECT_DOUBLE_EQ(split.work[0] + split.work[1], 5);
  EXPECT_LE(std::abs(split.work[0] - split.work[1]), 1);
}

TEST(SubtreePartition, KeepsTheMovesWhoseDealtSpanIsLeastNotWhoseBoundIs) {
  // Roots 1 and 2 (work 16 each) and 4 (work 1) over leaves 0 and 3 (9
  // each): 51 in all. Unsplit, the deal is 19 | 32 (span 32; its lower
  // bound, half of all, 25.5). Moving root 4 to the rest leaves 16, 16, 9, 9:
  // 25 | 25, span 26 (its lower bound 26: the least lower bound keeps 32).
  const std::vector<long> parent = {4, -1, -1, 4, -1};
  const std::vector<long> counts = {3, 4, 4, 3, 1};
  const SubtreePartition split = EliminationForest(parent).partition(counts);
  expect_valid(split, parent);
  EXPECT_EQ(split.rest, std::vector<int>({4}));
  EXPECT_DOUBLE_EQ(split.work[0], 25);
  EXPECT_DOUBLE_EQ(split.work[1], 25);
  EXPECT_DOUBLE_EQ(split.rest_work, 1);
  EXPECT_NEAR(split.speedup(), 51.0 / 26.0, 1e-12);
}

TEST(SubtreePartition, BalancesTheWorkItIsFor) {
  // Roots only, column counts 4, 2, 2, 2, 2: by flops (count^2) 16 | 4 x 4,
  // by entries (count) 4 + 2 | 2 + 2 + 2.
  const std::vector<long> parent(5, -1);
  const std::vector<long> counts = {4, 2, 2, 2, 2};
  const EliminationForest forest(parent);  // (one forest, both splits)
  const SubtreePartition by_flops = forest.partition(counts, SplitWork::kFactorization);
  expect_valid(by_flops, parent);
  EXPECT_EQ(by_flops.rows[0], std::vector<int>({0}));
  EXPECT_DOUBLE_EQ(by_flops.work[0], 16);
  EXPECT_DOUBLE_EQ(by_flops.work[1], 16);
  const SubtreePartition by_entries = forest.partition(counts, SplitWork::kSolve);
  expect_valid(by_entries, parent);
  EXPECT_EQ(by_entries.rows[0].size() + by_entries.rows[1].size(), 5u);
  EXPECT_EQ(by_entries.rows[0].front() == 0 ? by_entries.rows[0].size() : by_entries.rows[1].size(), 2u);
  EXPECT_DOUBLE_EQ(by_entries.work[0], 6);
  EXPECT_DOUBLE_EQ(by_entries.work[1], 6);
}

TEST(SubtreePartition, RandomFactorsSplitValidly) {
  for (const unsigned seed : {1u, 2u, 3u, 4u}) {
    CholeskySymbolic s;
    extend_symbolic(testing::grown_upper<double>(90, 90, seed), &s);
    SubtreePartition split = EliminationForest(s.parent).partition(s.column_counts);
    expect_valid(split, s.parent);
    count_own_rows(s.row_start, s.row_columns, &split);
    expect_own_rows(split, s);
  }
  const SubtreePartition none = EliminationForest({}).partition({});
  EXPECT_TRUE(none.empty());
  EXPECT_DOUBLE_EQ(none.speedup(), 1.0);
}

TEST(SubtreePartition, KeptAnalysesSplitFromTheirThresholdOnAndKeepTheSplitForFewNewRows) {
  CholeskySymbolic small;
  extend_symbolic(testing::grown_upper<double>(20, 20, 1), &small);
  ASSERT_LT(small.flops, CholeskySymbolic::kPartitionFlops);
  EXPECT_EQ(small.partition, nullptr);
  EXPECT_EQ(small.solve_partition, nullptr);
  CholeskySymbolic s;
  extend_symbolic(testing::grown_upper<double>(96, 96, 1), &s);
  ASSERT_GE(s.flops, CholeskySymbolic::kPartitionFlops);
  ASSERT_NE(s.partition, nullptr);
  EXPECT_EQ(s.partition->covered, 96);
  ASSERT_NE(s.solve_partition, nullptr);
  const std::shared_ptr<const SubtreePartition> first = s.partition, first_solve = s.solve_partition;
  extend_symbolic(testing::grown_upper<double>(96, 100, 1), &s);  // 4 of 100 new: kept
  EXPECT_EQ(s.partition, first);
  EXPECT_EQ(s.solve_partition, first_solve);
  extend_symbolic(testing::grown_upper<double>(96, 110, 1), &s);  // 14 of 110: split again
  EXPECT_EQ(s.partition->covered, 110);
  EXPECT_EQ(s.solve_partition->covered, 110);
  expect_valid(*s.solve_partition, s.parent);
  expect_own_rows(*s.solve_partition, s);
  EXPECT_EQ(first->covered, 96);  // (the old split unchanged, for factors that hold it)
  expect_valid(*s.partition, s.parent);
  expect_own_rows(*s.partition, s);
}

TEST(SubtreePartition, RefusesATreeThatIsNotOne) {
  try {
    const EliminationForest cycle({1, 0});
    FAIL() << "a cycle was split";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "EliminationForest: column 1 has parent 0");
  }
  try {
    EliminationForest({-1, -1}).partition({1});
    FAIL() << "mismatched sizes were split";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "EliminationForest::partition: 1 column counts for 2 columns");
  }
}

}  // namespace
}  // namespace cplslam
