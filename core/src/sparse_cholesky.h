// RAII wrapper of CHOLMOD's sparse Cholesky (cholmod_l_* API), for real
// symmetric or complex Hermitian matrices given by their lower triangle.
//
// Why not Eigen's CholmodSupport: Eigen 3.4 maps a solve's result with the
// factor's scalar type, so a real factor applied to a complex right-hand side
// silently returns wrong numbers. Here a real factor solves complex right-hand
// sides by stacking real and imaginary parts as 2r real columns.
#pragma once

#include <cholmod.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <complex>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "cholesky_symbolic.h"
#include "sparse_assembly.h"
#include "up_looking_cholesky.h"

namespace cplslam {

template <typename Scalar>
class SparseCholesky {
 public:
  using Index = SuiteSparse_long;
  using SparseMatrix = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, Index>;
  using DenseMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  // Fill-reducing ordering and symbolic factorization of the pattern of
  // `lower` (compressed, lower triangle only). Needed once per pattern.
  void analyze(const SparseMatrix& lower);
  // Symbolic factorization of a matrix that is already permuted by its
  // fill-reducing ordering and given by its UPPER triangle (compressed, rows
  // sorted; see permute_symmetric). CHOLMOD then takes it as is (natural
  // ordering, no postorder): neither this analysis nor any factorize() or
  // solve() permutes or transposes it (CHOLMOD's ptranspose was 6% of a
  // streamed solve's instructions). factorize() then expects such a matrix.
  void analyze_prepermuted(const SparseMatrix& upper);
  // The same from a symbolic analysis computed elsewhere (cholesky_symbolic.h,
  // kept across the incremental solver's updates) instead of CHOLMOD's: no
  // work beyond laying out L. factorize() then runs UpLookingCholesky on that
  // pattern, not CHOLMOD (`symbolic` must outlive the factorizations). From
  // kSupernodalFlopsPerNonzero flops per nonzero of L on, it analyzes as
  // above (CHOLMOD then factors supernodally).
  void analyze_prepermuted(const SparseMatrix& upper, const CholeskySymbolic& symbolic);
  // Where a kept analysis hands a factor over to CHOLMOD's supernodal
  // factorization: flops per nonzero of L (CholeskySymbolic's flops over its
  // nonzeros). CHOLMOD's own switch is at 40, but below ~120 its supernodal
  // factorization did not beat UpLookingCholesky here, and the incremental
  // solver loses more with it: a fresh analysis per solve and no updated
  // preconditioner (updated_preconditioner.h needs a simplicial factor).
  // Measured, 2026-12-15: batch city10000 (its augmented factor at ~55)
  // 0.46-0.51 s at 40 against 0.32-0.40 s here, peak memory 54.4 -> 49.6
  // MB; streamed city10000 from 7000 poses on 68-106 ms per solve against
  // 39 ms; a 100 x 100 grid (~120) equal; a 200 x 200 grid (~200) 2.49 s
  // supernodally against 4.30 s.
  static constexpr double kSupernodalFlopsPerNonzero = 120;
  bool is_simplicial() const { return up_looking_ != nullptr || (factor_ != nullptr && !factor_->is_super); }
  // Numeric factorization of `lower` (same pattern as analyzed). Returns true
  // iff the matrix is numerically positive definite (CHOLMOD reached the last
  // column). Analyzes first if needed. With `diagonal_shift`, of `lower` +
  // diag(shift): only where takes_diagonal_shift() (else std::logic_error).
  bool factorize(const SparseMatrix& lower, const Eigen::VectorXd* diagonal_shift = nullptr);
  // Whether factorize() takes a diagonal shift: a factor laid out from a kept
  // analysis (analyze_prepermuted with a CholeskySymbolic), factored by
  // UpLookingCholesky, which must outlive that analysis's factorizations.
  bool takes_diagonal_shift() const { return up_looking_ != nullptr; }
  bool is_factorized() const { return factorized_; }
  Index rows() const;

  // X = A^-1 B for a right-hand side of this factor's scalar type.
  DenseMatrix solve(const DenseMatrix& rhs) const;
  // X = A^-1 B for a complex right-hand side (real factors only split it).
  Eigen::MatrixXcd solve_complex(const Eigen::MatrixXcd& rhs) const;

  // The halves of solve() for a factor of a pre-permuted matrix
  // (analyze_prepermuted: A = L L^H with no permutation): X = L^-1 B and
  // X = L^-H B. And x = L^-1 b for a sparse b, both given as (row, value)
  // pairs (x by increasing row): x's pattern is the union of the
  // elimination-tree paths from b's rows to the root, and only those columns
  // of L are visited.
  using SparseVector = std::vector<std::pair<Index, Scalar>>;
  DenseMatrix solve_lower(const DenseMatrix& rhs) const;
  DenseMatrix solve_lower_adjoint(const DenseMatrix& rhs) const;
  void solve_lower_sparse(const SparseVector& b, SparseVector* x) const;
  // solve_lower / solve_lower_adjoint in place for a simplicial factor, on k
  // complex right-hand sides stored row by row (entry (i, c) at x[i * k + c];
  // a real factor needs no splitting into real and imaginary parts): one
  // pass over L serves all k, where CHOLMOD's complex solve makes one per
  // column (measured, streaming intel: UpdatedPreconditioner::apply, k = 2,
  // -20% instructions). A forward column whose entries of x are all zero is
  // skipped (right-hand sides zero on many rows, as [0; g]).
  void solve_lower_rows(std::complex<double>* x, Index k) const;
  void solve_lower_adjoint_rows(std::complex<double>* x, Index k) const;
  // Both halves: A^-1 X in place, X row by row as above.
  void solve_rows(std::complex<double>* x, Index k) const {
    solve_lower_rows(x, k);
    solve_lower_adjoint_rows(x, k);
  }

  // Non-zeros of the factor (for statistics and memory estimates).
  double factor_nonzeros() const;
  double factor_flops() const;  // of the numeric factorization, from the analysis
  std::vector<Index> column_counts() const;  // of L, from the analysis (diagonal included)

 private:
  mutable cholmod_common common_;
  cholmod_factor* factor_ = nullptr;
  std::unique_ptr<UpLookingCholesky<Scalar>> up_looking_;  // instead of factor_ (analyze_prepermuted with a symbolic)
  int stype_ = -1;  // CHOLMOD's stype of the matrices analyzed: -1 lower, +1 upper (prepermuted)
  double flops_ = 0, nonzeros_ = 0;  // of the last analysis (for factor_flops / factor_nonzeros)
  bool factorized_ = false;
  // cholmod_l_solve2 workspaces, reused across solves (no allocation per solve).
  mutable cholmod_dense* x_ = nullptr;
  mutable cholmod_dense* y_work_ = nullptr;
  mutable cholmod_dense* e_work_ = nullptr;
  // solve_lower_sparse's workspaces: zero / false between calls.
  mutable std::vector<Scalar> sparse_work_;
  mutable std::vector<char> on_path_;
  DenseMatrix solve_system(int system, const DenseMatrix& rhs) const;  // cholmod_l_solve2(system, ...)
  void clear();  // no factor, no analysis
  // The simplicial LL' factor's arrays (column j at p[j], nz[j] entries,
  // diagonal first); throws std::logic_error naming `caller` for another kind.
  struct Simplicial {
    Index n;
    const Index *p, *nz, *i;
    const Scalar* x;
    const SubtreePartition* split;  // the rows' split for solves the factor was made with, or null
  };
  Simplicial simplicial(const char* caller) const;
};

// Where entry (pr, pc) of a symmetric / Hermitian matrix is stored in its
// upper triangle: at (min, max), conjugated if that swaps it across the diagonal.
struct UpperEntry {
  SuiteSparse_long row, col;
  bool conjugate;
};
inline UpperEntry upper_entry(SuiteSparse_long pr, SuiteSparse_long pc) {
  return pr <= pc ? UpperEntry{pr, pc, false} : UpperEntry{pc, pr, true};
}

// The upper triangle of a symmetric / Hermitian matrix with its variables
// moved: *out (size x size, size >= A's) holds at (pinv[r], pinv[c]) the entry
// A(r, c), A given by either of its triangles (`triangle`), conjugated where
// it crosses the diagonal, rows sorted in each column; rows and columns no
// variable lands on stay empty. With size = A's and pinv a permutation it is
// the upper triangle of P A P^T, pinv = inverse_permutation(P's order); with a
// larger size, how kept matrices move to a new elimination order.
template <typename Scalar>
void permute_symmetric(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SuiteSparse_long>& triangle,
                       const std::vector<SuiteSparse_long>& pinv, SuiteSparse_long size,
                       Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SuiteSparse_long>* out);

// pinv[perm[k]] = k.
std::vector<SuiteSparse_long> inverse_permutation(const std::vector<SuiteSparse_long>& perm);

// AMD ordering of the symmetric pattern whose lower triangle is `lower`
// (values ignored): perm[k] = the variable to eliminate k-th.
std::vector<SuiteSparse_long> amd_ordering(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>& lower);
// The same by CHOLMOD's nested dissection (METIS's node bisector applied
// recursively, then constrained COLAMD): less fill than AMD's on large
// grid-like graphs, at several times AMD's cost (fill_ordering.h).
std::vector<SuiteSparse_long> nested_dissection_ordering(
    const Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>& lower);

extern template class SparseCholesky<double>;
extern template class SparseCholesky<std::complex<double>>;

}  // namespace cplslam
