// The rows of a sparse Cholesky factor split for two threads: two sets of
// whole elimination subtrees of about equal work, and the rest (the
// ancestors of those subtrees: the top separators). Row k of L depends only
// on the rows of its own subtree (its row pattern holds descendants of k), so
// the two sets can be factored at the same time, each in increasing order.
// A column of a set has entries only in its own set's rows and the rest's,
// so its whole work, the rest's entries in it included, is its set's thread's;
// the rest's own columns come after both (UpLookingCholesky).
//
// The split is greedy: starting from the roots, the heaviest subtree moves
// its root into the rest, and the split keeps the number of moves for which
// the rest's work plus the heavier set's (the subtrees left dealt out
// largest first) is least, estimated from above by dealing only the 16
// heaviest exactly; the number whose lower bound on that span is least is
// dealt too and kept if it does better. Each number of moves costs O(log n),
// the two deals O(n log n) (measured: 0.7 ms for city10000's augmented
// matrix, 20000 rows; 19 ms for a caterpillar tree of 40000). Work per
// column is what the split is for (SplitWork): a factorization's flops,
// count^2, or a triangular solve's entries, count.
#pragma once

#include <array>
#include <vector>

namespace cplslam {

struct SubtreePartition {
  // (Not an aggregate: GCC 12 fails on value-initializing one in a template.)
  SubtreePartition() noexcept {}
  long covered = 0;          // rows 0 .. covered - 1 are split; later ones count as rest
  std::array<std::vector<int>, 2> rows;  // each set's rows, increasing
  std::vector<int> rest;  // the other rows below `covered` (ancestors of both sets), increasing
  std::vector<signed char> set_of;  // each row's set (0, 1) or 2 for the rest, below `covered`
  // For a column of either set, its entries in rows of its own set (the
  // diagonal included): they come first, the rest's rows after them (the
  // path to the root leaves a set once, into the rest). 0 for the rest's.
  std::vector<int> own_rows;
  std::array<double, 2> work{};           // SplitWork summed over each set's rows
  double rest_work = 0;
  bool empty() const { return covered == 0; }
  // Work of the sequential factorization over the span of the split one:
  // what a second thread can gain at most.
  double speedup() const;
};

// What a column costs the work that is split: its factorization's flops
// (count^2, CHOLMOD's count: whichever rows its entries are in) or its
// entries (count: one multiply-add per right-hand side in either
// triangular solve). A solve's work per column is not its factorization's,
// so one split cannot balance both (M3500's augmented matrix split by flops:
// 7.30e5 / 7.31e5 flops but 45636 / 29326 entries).
enum class SplitWork { kFactorization, kSolve };

// An elimination tree (`parent`, -1 at roots; every parent above its
// child), its lists of children built once for any number of splits: a
// factorization's and its solves' split the same tree by different work.
class EliminationForest {
 public:
  explicit EliminationForest(std::vector<long> parent);  // throws std::invalid_argument if not a forest
  long size() const { return static_cast<long>(parent_.size()); }
  // The split of the rows of the factor with this tree and `column_counts`
  // (nonzeros per column of L, diagonal included). own_rows is left empty:
  // count_own_rows fills it from L's row pattern.
  SubtreePartition partition(const std::vector<long>& column_counts,
                             SplitWork work = SplitWork::kFactorization) const;

 private:
  std::vector<long> parent_, first_child_, next_sibling_, roots_;
};

// own_rows from the row pattern of L (CholeskySymbolic: row k's columns at
// row_columns[row_start[k] .. row_start[k + 1] - 1]).
void count_own_rows(const std::vector<int>& row_start, const std::vector<int>& row_columns, SubtreePartition* split);

}  // namespace cplslam
