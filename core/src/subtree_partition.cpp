#include "subtree_partition.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace cplslam {

double SubtreePartition::speedup() const {
  const double span = rest_work + std::max(work[0], work[1]);
  return span > 0 ? (rest_work + work[0] + work[1]) / span : 1.0;
}

EliminationForest::EliminationForest(std::vector<long> parent) : parent_(std::move(parent)) {
  const long n = size();
  const auto at = [](long k) { return static_cast<std::size_t>(k); };
  first_child_.assign(at(n), -1);
  next_sibling_.assign(at(n), -1);
  for (long k = 0; k < n; ++k) {
    const long p = parent_[at(k)];
    if (p < 0) {
      roots_.push_back(k);
      continue;
    }
    if (p <= k || p >= n)
      throw std::invalid_argument("EliminationForest: column " + std::to_string(k) + " has parent " + std::to_string(p));
    next_sibling_[at(k)] = first_child_[at(p)];
    first_child_[at(p)] = k;
  }
}

SubtreePartition EliminationForest::partition(const std::vector<long>& column_counts, SplitWork split_work) const {
  const long n = size();
  if (static_cast<long>(column_counts.size()) != n)
    throw std::invalid_argument("EliminationForest::partition: " + std::to_string(column_counts.size()) +
                                " column counts for " + std::to_string(n) + " columns");
  const auto at = [](long k) { return static_cast<std::size_t>(k); };
  std::vector<double> work(at(n)), subtree(at(n), 0.0);
  for (long k = 0; k < n; ++k) {
    const double c = static_cast<double>(column_counts[at(k)]);
    work[at(k)] = split_work == SplitWork::kFactorization ? c * c : c;
    subtree[at(k)] += work[at(k)];  // its children (all below k) are in already
    if (parent_[at(k)] >= 0) subtree[at(parent_[at(k)])] += subtree[at(k)];
  }
  double total = 0;
  for (const long r : roots_) total += subtree[at(r)];

  // Move the heaviest subtree's root into the rest, one at a time (the
  // subtrees left a max-heap by work). For each number of moves, a lower
  // bound on the span (rest + the larger of the heaviest subtree and half of
  // all left) and, where that could beat the best so far, an upper bound:
  // the kDealt heaviest dealt out exactly, each later one at most the next
  // heaviest. Stop once the rest alone exceeds the best upper bound.
  constexpr int kDealt = 16;
  const auto lighter = [&](long a, long b) { return subtree[at(a)] < subtree[at(b)]; };
  std::vector<long> heap(roots_);
  std::make_heap(heap.begin(), heap.end(), lighter);
  std::vector<std::size_t> frontier;  // heap positions whose parents were dealt
  const auto at_heap = [&](std::size_t h) { return subtree[at(heap[h])]; };
  const auto heavier_at = [&](std::size_t a, std::size_t b) { return at_heap(a) < at_heap(b); };
  const auto dealt_bound = [&](double left) {
    double set[2] = {0, 0}, dealt = 0, next = 0;
    frontier.assign(1, 0);
    for (int i = 0; !frontier.empty(); ++i) {
      std::pop_heap(frontier.begin(), frontier.end(), heavier_at);
      const std::size_t h = frontier.back();
      frontier.pop_back();
      if (i == kDealt) {
        next = at_heap(h);
        break;
      }
      set[set[0] <= set[1] ? 0 : 1] += at_heap(h);
      dealt += at_heap(h);
      for (std::size_t c = 2 * h + 1; c <= 2 * h + 2 && c < heap.size(); ++c) {
        frontier.push_back(c);
        std::push_heap(frontier.begin(), frontier.end(), heavier_at);
      }
    }
    // Dealing each later subtree (at most `next`) to the lighter set keeps
    // the sets within `next` of each other once they cross.
    const double heavier = std::max(set[0], set[1]);
    return left - dealt <= 0 ? heavier : std::max(heavier, 0.5 * (left + next));
  };
  std::vector<long> moved;
  double rest = 0, best_lower = std::numeric_limits<double>::infinity(), best_upper = best_lower;
  std::size_t lower_moves = 0, upper_moves = 0;
  while (!heap.empty()) {
    const long top = heap.front();
    const double lower = rest + std::max(subtree[at(top)], 0.5 * (total - rest));
    if (lower < best_lower) {
      best_lower = lower;
      lower_moves = moved.size();
    }
    if (lower < best_upper) {
      const double upper = rest + dealt_bound(total - rest);
      if (upper < best_upper) {
        best_upper = upper;
        upper_moves = moved.size();
      }
    }
    if (rest >= best_upper) break;
    std::pop_heap(heap.begin(), heap.end(), lighter);
    heap.pop_back();
    moved.push_back(top);
    rest += work[at(top)];
    for (long c = first_child_[at(top)]; c >= 0; c = next_sibling_[at(c)]) {
      heap.push_back(c);
      std::push_heap(heap.begin(), heap.end(), lighter);
    }
  }

  // Replay a number of moves; deal the subtrees under them out, largest
  // first, to the lighter set; label every row by its subtree's set.
  const auto replay = [&](std::size_t moves) {
    constexpr int kRest = 2, kUnset = -1;
    std::vector<int> label(at(n), kUnset);
    for (std::size_t m = 0; m < moves; ++m) label[at(moved[m])] = kRest;
    std::vector<long> subtrees;
    for (const long r : roots_)
      if (label[at(r)] == kUnset) subtrees.push_back(r);
    for (std::size_t m = 0; m < moves; ++m)
      for (long c = first_child_[at(moved[m])]; c >= 0; c = next_sibling_[at(c)])
        if (label[at(c)] == kUnset) subtrees.push_back(c);
    std::sort(subtrees.begin(), subtrees.end(), [&](long a, long b) { return subtree[at(a)] > subtree[at(b)]; });
    SubtreePartition out;
    out.covered = n;
    for (const long r : subtrees) {
      const int set = out.work[0] <= out.work[1] ? 0 : 1;
      label[at(r)] = set;
      out.work[set] += subtree[at(r)];
    }
    for (long k = n; k-- > 0;)  // a parent's label is set before its children's
      if (label[at(k)] == kUnset) label[at(k)] = label[at(parent_[at(k)])];
    out.set_of.resize(at(n));
    for (long k = 0; k < n; ++k) {
      const int l = label[at(k)];
      out.set_of[at(k)] = static_cast<signed char>(l);
      (l == kRest ? out.rest : out.rows[l]).push_back(static_cast<int>(k));
      if (l == kRest) out.rest_work += work[at(k)];
    }
    return out;
  };
  SubtreePartition by_lower = replay(lower_moves);
  if (upper_moves == lower_moves) return by_lower;
  SubtreePartition by_upper = replay(upper_moves);
  return by_upper.speedup() > by_lower.speedup() ? std::move(by_upper) : std::move(by_lower);
}

void count_own_rows(const std::vector<int>& row_start, const std::vector<int>& row_columns, SubtreePartition* split) {
  const long n = split->covered;
  if (static_cast<long>(row_start.size()) < n + 1)
    throw std::invalid_argument("count_own_rows: a row pattern of " + std::to_string(row_start.size() - 1) +
                                " rows for a split of " + std::to_string(n));
  split->own_rows.assign(static_cast<std::size_t>(n), 0);
  for (const std::vector<int>& set : split->rows)
    for (const int k : set) {
      ++split->own_rows[static_cast<std::size_t>(k)];  // the diagonal
      // Row k's columns are its descendants: in k's own set.
      for (int q = row_start[static_cast<std::size_t>(k)]; q < row_start[static_cast<std::size_t>(k) + 1]; ++q)
        ++split->own_rows[static_cast<std::size_t>(row_columns[static_cast<std::size_t>(q)])];
    }
}

}  // namespace cplslam
