// Why a map is not certified: whether the SDP relaxation of its graph is
// exact, decided at the staircase's optimum. Offline: a batch solve, then
// the 8 smallest eigenpairs of S by block subspace iteration through the
// certificate's sparse factorization (a few solves per iteration; 0.2 s
// beyond the solve for M3500c's 3500 poses, 1.0 s for ais2klinik's 15115).
// Online, from an incremental solve's own Y: IncrementalSolver::check_exactness.
//
// Lemma 2 of the paper (the KKT conditions of (SDP)): if S = M - Lambda,
// Lambda = Re ddiag(M Y Y^H), is positive semidefinite, then Y Y^H solves
// (SDP) and every optimum X satisfies S X = 0, so X = U W U^H with U an
// orthonormal basis of null(S) (k columns) and W >= 0 a Hermitian k x k
// matrix with diag(U W U^H) = 1: n real linear equations in k^2 unknowns.
// When they determine W (the map W -> diag(U W U^H) is injective), the
// optimum of (SDP) is unique, and the relaxation is exact if and only if W
// has rank one (for k = 1 this is the paper's rank(S) = n - 1 condition).
// A unique optimum of rank two or more shows that no solution of (QP)
// reaches the bound: the relaxation is not exact, and no rounding can
// certify that graph. Shown numerically, not formally: double-precision
// eigenpairs of S (residuals at most 1e-3 max(|value|, eta)), with the thresholds of
// relaxation_exactness.cpp (null(S) at most 100 eta and 100 times below the
// next eigenvalue; W's map conditioned at least 1e-6).
#pragma once

#include <string>
#include <vector>

#include "cplslam/measurement_graph.h"
#include "cplslam/solver.h"

namespace cplslam {

enum class Exactness {
  // Certified (rounding came within the certified gap of the bound: the
  // reason says if the optimum of (SDP) still has rank two or more), or a
  // unique optimum of rank one.
  kExact,
  kNotExact,   // the optimum of (SDP) is unique and of rank two or more
  kUndecided,  // S not proved PSD, null(S) not separated, or the optimum not unique
};

const char* to_string(Exactness e);

struct ExactnessReport {
  Exactness verdict = Exactness::kUndecided;
  std::string reason;         // one sentence: what decided the verdict
  Solution solution;          // the batch solve examined (its certificate, poses, stats)
  std::vector<double> y_singular_values;  // of the staircase's final Y, largest first
  // The smallest eigenvalues of S (up to 8, increasing), in units of
  // tr(Lambda) / n (the certificate's eta is 1e-6 of that unit), or of eta
  // where that is larger (F ~ 0: a tree, or a graph without noise).
  std::vector<double> s_eigenvalues;
  int s_iterations = 0;       // of the block iteration that found them
  int null_dimension = 0;     // k: eigenvalues of S at most 100 eta below a gap
  double null_gap = 0;        // the next eigenvalue over max(|eigenvalues in null(S)|, eta)
  // sigma_min / sigma_max of W -> diag(U W U^H) on Hermitian k x k matrices
  // (0 when k = 0): far from 0, the optimum is unique.
  double uniqueness_conditioning = 0;
  // The optimum's W (unique, when decided), eigenvalues largest first: they
  // sum to n; its rank is the optimum's.
  std::vector<double> optimum_eigenvalues;
  int optimum_rank = 0;
  // ||W - U^H Y Y^H U|| / ||W||: how close the staircase's Y is to that optimum.
  double distance_to_optimum = 0;
  // IncrementalSolver::check_exactness only: stopped by its `interrupted`
  // before S's eigenpairs converged (verdict undecided, even when certified).
  bool interrupted = false;
};

// Solves `graph` in batch (solve(), same options; the report carries that
// Solution) and examines the result as above. Throws what solve() throws.
ExactnessReport check_relaxation_exactness(const MeasurementGraph& graph, const SolverOptions& options = {});

}  // namespace cplslam
