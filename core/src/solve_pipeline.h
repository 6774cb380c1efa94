// Internal entry point shared by the batch and the incremental solver.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "cplslam/solver.h"
#include "fill_ordering.h"
#include "problem_matrices.h"
#include "updated_preconditioner.h"

namespace cplslam {

// What the incremental solver keeps from a solve besides the Solution.
struct SolveInternals {
  Eigen::MatrixXcd y;       // the staircase's final Y (n x rank)
  Eigen::VectorXcd rotations;  // z of the poses in the Solution
  double gap_resolution = 0;  // floor of the relative gap's denominator
  // The matrices it assembled (their node_order is the elimination order
  // used), for SolveHints::problem of the next solve.
  std::shared_ptr<const ProblemMatrices> problem;
  double augmented_factor_flops = 0;  // of the augmented matrix's factorization
  // When S + eta I was proved positive definite (else shift is empty).
  CertifiedFactor certified;
  bool used_shifted_preconditioner = false;  // the previous shift (Preconditioner::shifted)
  bool used_updated_preconditioner = false;
};

// What a solve may start from instead of computing it (each optional).
struct SolveHints {
  const Eigen::MatrixXcd* warm_start = nullptr;  // Y, n x r, rows on the unit sphere
  const NodeOrder* node_order = nullptr;         // instead of AMD's
  // ... unless its augmented factor would need more flops per graph entry
  // than this (> 0): then the solve orders with AMD after all (a burst of
  // measurements appended to an old order, see SolverOptions::
  // max_extended_fill_growth). SolveInternals and Solution::stats say which.
  double max_extended_flops_per_entry = 0;
  // The previous solve's matrices (SolveInternals::problem), if the graph has
  // only grown since: grown into new matrices (grow_problem_matrices; these
  // stay as they are), so that with a node_order that extends theirs only
  // the new measurements are assembled.
  std::shared_ptr<const ProblemMatrices> problem;
  // Instead of `problem`: matrices nobody else reads, which the solve may
  // grow in place (grow_problem_matrices_in_place) rather than into a copy.
  // If the solve throws they may be half grown: the caller drops them.
  std::shared_ptr<ProblemMatrices> own_problem;
  // A certified solve of a prefix of the graph: its eta - lambda shifts the
  // preconditioner's rotation block for those poses, and if the update since
  // is small the preconditioner updates that solve's factorization
  // (UpdatedPreconditioner, the same operator) instead of factoring anew.
  const CertifiedFactor* previous = nullptr;
  // Unit-modulus rotations z for all n poses (e.g. the previous map's,
  // extended): where rounding does not reach the bound, the polish on (QP)
  // starts from them if their F is lower than the rounded solution's.
  const Eigen::VectorXcd* rotations = nullptr;
  // ... and where polishing starts from those, polish from the rounded
  // solution too and keep the lower F (two polishes: for IncrementalSolver::
  // refine(), which is to reach the batch solver's F, and that polishes from
  // the rounded solution alone).
  bool polish_rounded_too = false;
  // The graph is connected by construction (IncrementalSolver applies a
  // measurement only once it touches the graph): skip the O(n + m)
  // component search of MeasurementGraph::check_solvable.
  bool connected = false;
  // Asked between the steps of the staircase's and the polish's trust
  // regions (TrustRegionOptions::interrupted): once it returns true the solve
  // throws SolveInterrupted (solve_interruption.h). Its matrices are then
  // whole: the hinted ones as they were, or own_problem grown in place.
  const std::function<bool()>* interrupted = nullptr;
};

// Relative gap as reported everywhere: (F - bound) / max(F, resolution).
inline double relative_gap(double objective, double lower_bound, double resolution) {
  return (objective - lower_bound) / std::max(std::abs(objective), resolution);
}

// solve(), starting from what `hints` gives (rows of Y indexed like the
// graph's poses); reports what an incremental solver keeps in `internals`.
Solution solve_from(const MeasurementGraph& graph, const SolverOptions& options, const SolveHints& hints,
                    SolveInternals* internals);

}  // namespace cplslam
