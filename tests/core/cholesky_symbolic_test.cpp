// extend_symbolic() computes what CHOLMOD's analysis of a pre-permuted matrix
// computes (column counts, flops, nonzeros of L), in one go or extended as the
// matrix grows, with L's row pattern (a factor from it: up_looking_cholesky_test).
#include "cholesky_symbolic.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <complex>
#include <random>
#include <vector>

#include "random_sparse.h"
#include "sparse_cholesky.h"

namespace cplslam {
namespace {

using Complex = std::complex<double>;
using ComplexSparse = Eigen::SparseMatrix<Complex, Eigen::ColMajor, long>;

using testing::grown_upper;

void expect_as_cholmod(const ComplexSparse& upper, const CholeskySymbolic& s) {
  SparseCholesky<Complex> reference;
  reference.analyze_prepermuted(upper);
  EXPECT_EQ(s.column_counts, reference.column_counts());
  EXPECT_DOUBLE_EQ(s.flops, reference.factor_flops());
  EXPECT_DOUBLE_EQ(s.nonzeros, reference.factor_nonzeros());
}

void expect_same_analysis(const CholeskySymbolic& a, const CholeskySymbolic& b) {
  EXPECT_EQ(a.parent, b.parent);
  EXPECT_EQ(a.column_counts, b.column_counts);
  EXPECT_EQ(a.row_start, b.row_start);
  EXPECT_EQ(a.row_columns, b.row_columns);
  EXPECT_EQ(a.row_offsets, b.row_offsets);
  EXPECT_EQ(a.flops, b.flops);
  EXPECT_EQ(a.nonzeros, b.nonzeros);
  EXPECT_EQ(a.partition != nullptr, b.partition != nullptr);
  EXPECT_EQ(a.solve_partition != nullptr, b.solve_partition != nullptr);
}

TEST(CholeskySymbolic, MatchesCholmodsAnalysis) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    const ComplexSparse upper = grown_upper(60, 60, seed);
    CholeskySymbolic s;
    extend_symbolic(upper, &s);
    expect_as_cholmod(upper, s);
  }
}

TEST(CholeskySymbolic, ExtendingToTrailingRowsEqualsAnalyzingTheGrownMatrix) {
  const ComplexSparse small = grown_upper(40, 40, 9);
  const ComplexSparse big = grown_upper(40, 55, 9);
  ASSERT_EQ(Eigen::MatrixXcd(big).topLeftCorner(40, 40), Eigen::MatrixXcd(small));
  CholeskySymbolic s;
  extend_symbolic(small, &s);
  extend_symbolic(big, &s);
  expect_as_cholmod(big, s);
  CholeskySymbolic whole;
  extend_symbolic(big, &whole);
  expect_same_analysis(s, whole);
  EXPECT_THROW(extend_symbolic(small, &s), std::invalid_argument);
}

TEST(CholeskySymbolic, AnalyzingInPiecesEqualsTheWholeAnalysis) {
  // As an idle re-ordering analyzes (StepwiseReordering): a few entries of L
  // per call, from nothing or from the analysis of a leading part.
  const ComplexSparse small = grown_upper(40, 40, 9);
  const ComplexSparse big = grown_upper(40, 55, 9);
  CholeskySymbolic whole;
  extend_symbolic(big, &whole);
  for (const std::size_t entries : {std::size_t{1}, std::size_t{25}, std::size_t{1} << 20}) {
    SCOPED_TRACE(entries);
    CholeskySymbolic from_scratch;
    int calls = 1;
    while (!extend_symbolic_partly(big, &from_scratch, entries)) ++calls;
    expect_same_analysis(from_scratch, whole);
    if (entries == 1) {
      EXPECT_GT(calls, 40);  // a row with entries per call (rows without go along)
      EXPECT_LE(calls, 55);
    } else if (entries == 25) {
      EXPECT_GT(calls, 2);
      EXPECT_LT(calls, 55);
    } else {
      EXPECT_EQ(calls, 1);
    }
    CholeskySymbolic extended;
    extend_symbolic(small, &extended);
    while (!extend_symbolic_partly(big, &extended, entries)) {
    }
    expect_same_analysis(extended, whole);
    EXPECT_TRUE(extend_symbolic_partly(big, &extended, entries));  // done: nothing to add
    expect_same_analysis(extended, whole);
  }
  // An analysis under way continues only on its own matrix.
  CholeskySymbolic under_way;
  ASSERT_FALSE(extend_symbolic_partly(big, &under_way, 1));
  EXPECT_THROW(extend_symbolic_partly(small, &under_way, 1), std::invalid_argument);
}

TEST(CholeskySymbolic, AFlopsLimitStopsTheAnalysisAsSoonAsItIsPassed) {
  // What a solve asks of an extended order (SolverOptions::
  // max_extended_fill_growth): the analysis, or an early "too costly".
  const ComplexSparse small = grown_upper(40, 40, 9);
  const ComplexSparse big = grown_upper(40, 55, 9);
  CholeskySymbolic whole;
  ASSERT_TRUE(extend_symbolic(big, &whole));
  CholeskySymbolic kept;
  ASSERT_TRUE(extend_symbolic(small, &kept));
  ASSERT_LT(kept.flops + 15, whole.flops);
  for (const CholeskySymbolic& from : {CholeskySymbolic{}, kept}) {
    SCOPED_TRACE(from.size());
    CholeskySymbolic at_limit = from;
    EXPECT_TRUE(extend_symbolic(big, &at_limit, whole.flops));
    expect_same_analysis(at_limit, whole);
    CholeskySymbolic over = from;
    EXPECT_FALSE(extend_symbolic(big, &over, whole.flops - 1));
    // A limit passed by the first new rows: the rest is not traced.
    CholeskySymbolic early = from;
    EXPECT_FALSE(extend_symbolic(big, &early, from.flops + 15));
    EXPECT_FALSE(early.complete());
    EXPECT_LT(early.row_start.size(), 55u);
    EXPECT_GT(early.row_start.size(), from.size() + 1);  // (at least one row)
    EXPECT_THROW(extend_symbolic(big, &early), std::invalid_argument);  // not to be continued
  }
}

TEST(CholeskySymbolic, RowPatternIsLsRowsInTopologicalOrder) {
  // Row k lists exactly the columns j < k with L(k, j) != 0 (by elimination
  // on the pattern: eliminating j joins all its later neighbours), each
  // before its ancestors, at its place in column j (rows in increasing order).
  const ComplexSparse upper = grown_upper(45, 45, 11);
  CholeskySymbolic s;
  extend_symbolic(upper, &s);
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> l = Eigen::MatrixXcd(upper).array() != Complex(0);
  l = l.transpose().eval();  // lower triangle
  for (int j = 0; j < 45; ++j)
    for (int i = j + 1; i < 45; ++i)
      for (int k = j + 1; k < i; ++k)
        if (l(i, j) && l(k, j)) l(i, k) = true;
  std::vector<int> filled(45, 1);
  for (int k = 0; k < 45; ++k) {
    std::vector<int> expected, listed;
    for (int j = 0; j < k; ++j)
      if (l(k, j)) expected.push_back(j);
    for (int q = s.row_start[k]; q < s.row_start[k + 1]; ++q) {
      const int j = s.row_columns[q];
      listed.push_back(j);
      EXPECT_EQ(s.row_offsets[q], filled[j]++) << "row " << k << " column " << j;
      for (int later = s.row_start[k]; later < q; ++later)  // no ancestor of j before it
        for (long up = s.parent[j]; up >= 0 && up < k; up = s.parent[up]) EXPECT_NE(s.row_columns[later], up);
    }
    std::sort(listed.begin(), listed.end());
    EXPECT_EQ(listed, expected) << "row " << k;
  }
  for (int j = 0; j < 45; ++j) EXPECT_EQ(filled[j], s.column_counts[j]);
}

}  // namespace
}  // namespace cplslam
