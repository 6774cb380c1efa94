// The certified batch CPL-SLAM solver (Algorithm 3 of the paper).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cplslam/measurement_graph.h"
#include "cplslam/pose2.h"

namespace cplslam {

// kChordal: chordal relaxation of the pose-pose rotations; with landmarks it
// is refined by one inverse-iteration step with M (see solver.cpp).
// kOdometry: relative rotations composed along a spanning tree.
enum class Initialization { kChordal, kOdometry };

struct SolverOptions {
  Initialization init = Initialization::kChordal;
  int r0 = 2;          // initial rank of the Riemannian staircase
  int max_rank = 10;   // give up (uncertified) above this rank
  // Certificate: S + eta I must be positive definite, with
  // eta = eta_rel * tr(Lambda) / n, so the lower bound is (1 - eta_rel) tr(Lambda).
  // (A floor of 1e-15 * the largest diagonal entry of Gamma~ keeps the test
  // above Cholesky's round-off for noiseless graphs.)
  double eta_rel = 1e-6;
  // Certified only when (F(rounded) - lower bound) / F(rounded) <= this.
  double max_relative_gap = 1e-5;
  // IncrementalSolver::solve() proves S + eta I > 0 with this larger eta_rel
  // after a certified map: the bound it proves is still within
  // max_relative_gap (half of it, the other half left for rounding), and
  // S + eta I > 0 needs F(Y) - F* <= eta n (staircase.cpp), so the loosely
  // converged warm starts fail their first certificate less often (measured,
  // with streaming_min_tcg_iterations 1 instead of 2: failed first
  // certificates on city10000 149 -> 3, on M3500 13 -> 0, intel 1 -> 0;
  // streamed instructions intel -1.8%, M3500 -2.1%; city10000 in process
  // p99 58.4 -> 54.8 ms, max 129 -> 72 ms). refine() proves eta_rel's bound.
  double streaming_eta_rel = 5e-6;
  // Trust region stops at ||grad F(Y)|| <= grad_tol_rel * F / sqrt(n), i.e. a
  // relative accuracy of the multipliers (each ~ F / n); floored at round-off.
  // Loose on purpose: the certificate decides, and if S + eta I is not proved
  // positive definite because Y is not accurate enough, the staircase tightens
  // the tolerance 100x (twice) before it escalates. F near a minimum is off by
  // O(||grad||^2), so 1e-4 still gives F to ~1e-8 (measured: every benchmark at
  // the reference optimum to 1e-6, streams equal to batch to 1e-8).
  double grad_tol_rel = 1e-4;
  // IncrementalSolver::solve() stops the trust region at this looser
  // tolerance when the previous solution was certified (a warm start near a
  // proved optimum): the certificate alone decides whether a map is proved optimal
  // (relative gap <= max_relative_gap), and it still passes at 5e-2 on every
  // benchmark stream while the trust region needs far fewer iterations
  // (2e-2 against 1e-2, with streaming_tcg_kappa: intel -3.9% streamed
  // instructions; 5e-2 against 2e-2: intel -3.2%, and in time_incremental
  // M3500 -8%, manhattan -11%, M3500c -9% total with p99 37.0 against 43.8
  // ms; 1e-1 gains nothing more on intel and leaves F 1.5e-7 above batch).
  // IncrementalSolver::refine() re-solves at grad_tol_rel (call it when idle).
  // The tolerance streamed solves use adapts below this one where first
  // certificates fail (IncrementalSolver::streaming_grad_tol_rel()).
  double streaming_grad_tol_rel = 5e-2;
  // Where rounding Y does not reach the lower bound (a relaxation that is not
  // tight), the rounded map is polished locally on (QP) until ||grad F(z)|| <=
  // polish_grad_tol_rel * F / sqrt(n). IncrementalSolver::solve() polishes
  // to streaming_polish_grad_tol_rel instead, starting from the previous
  // map's rotations when they are better than the rounded Y (measured on
  // M3500c's first 1500 poses, mostly not tight: 24% fewer streamed
  // instructions, 1e-6 saves 17%); refine() to the former. Measured on
  // M3500c's non-tight maps against 1e-4: 1e-2 leaves F 1.3e-7 higher at the
  // median (at most 1.8e-6; their gaps are 1.2e-5 to 1.8e-3) for 20% fewer
  // M products; 5e-2 left it up to 3.9e-5 higher.
  double polish_grad_tol_rel = 1e-9;
  // Truncated CG stops at residual ||r0|| min(||r0||, tcg_kappa) (or at half
  // the trust region's tolerance). IncrementalSolver::solve() uses
  // streaming_tcg_kappa after a certified map: warm-started there, the
  // preconditioner is nearly the Hessian's inverse, so solving the model
  // accurately costs a few inner iterations and saves outer ones (measured,
  // streamed instructions: intel -4.3%, M3500 -0.6%, M3500c +1.3%, CSAIL
  // +0.4%, FR079 +0.2%; 1e-9 instead: intel -3.1%, CSAIL +3%). After an
  // uncertified map it does not pay: on every solve of M3500c's first 1500
  // poses, +57%.
  double tcg_kappa = 0.1;
  double streaming_tcg_kappa = 1e-3;
  // Inner iterations truncated CG takes before its residual target may stop
  // it (and its streaming value after a certified map). Warm-started next to
  // a certified optimum, one preconditioned step often meets the loose
  // streaming gradient tolerance but leaves multipliers too inexact for
  // S + eta I > 0 at eta_rel 1e-6: on intel, 13 of the 72 one-step solves
  // failed their first certificate (a factorization and a refining RTR
  // iteration wasted); with at least two steps 1 of 788 did. At
  // streaming_eta_rel 5e-6 one step suffices (none fails, intel's inner
  // iterations -3.8%).
  int min_tcg_iterations = 1;
  int streaming_min_tcg_iterations = 1;
  double streaming_polish_grad_tol_rel = 1e-2;
  // IncrementalSolver: keep the previous solve's fill-reducing elimination
  // order, with the nodes added since eliminated last (the old part of the
  // factor keeps its pattern), until the factorization's flops per graph
  // entry have grown by this fraction over those right after the last
  // ordering (AMD's, or nested dissection's below); then the next solve
  // orders afresh. 0 orders every solve.
  // (Measured: 0.1 saves 4% of intel's streamed instructions; 0.5 lets the
  // certificate's factorization grow 2x on M3500.)
  double reorder_fill_growth = 0.1;
  // ... and the growth awaited instead after a re-ordering that
  // IncrementalSolver::prepare() had to stop between its steps because a
  // measurement arrived (idle time is scarce then: each step delays one).
  // Measured, cplslamd lock-step (every map's round trip is all the idle
  // time there is), 8 interleaved runs: intel p50 0.322 -> 0.260 ms with a
  // fixed 0.5, p99 3.25 -> 3.11; M3500 p50 0.403 -> 0.306, waits 326 -> 109 ms.
  double busy_reorder_fill_growth = 0.5;
  // ... and, whatever is under way, the growth beyond which a solve does not
  // extend the kept order at all but orders afresh itself (a re-ordering
  // under way then is of an older graph and is dropped). Only a burst of
  // measurements gets there: cplslamd fed intel at 3000 poses/s, its
  // re-orderings interrupted by every arrival, grew the fill 6000x and its
  // solves to 0.6 s. Streamed pose by pose the growth stays below 5.2x on
  // the benchmarks in process; in cplslamd's lock-step it reached 9.9x on
  // intel, but at 272 poses, where the factor's 2.5e4 flops are below the
  // 1e5 that the limit needs to apply (incremental_solver.cpp). The
  // extended order's analysis stops once its flops pass the limit, so the
  // order given up costs about that much (core/bench/time_burst).
  double max_extended_fill_growth = 7;
  // ... and from which augmented factorization flops per node of the current
  // order (right after it was computed) a re-ordering also tries nested
  // dissection on another thread, at idle priority, keeping it only if it
  // needs fewer flops than AMD's order of the same graph (fill_ordering.h).
  // AMD's flops per node: city10000 ~2600 (nested dissection 0.82x), every
  // other benchmark at most ~550 (M3500 549, cityTrees10000 157,
  // victoriaPark 101, kitti_00 64), where dissection loses. 0: never.
  double dissection_flops_per_node = 1000;
  // IncrementalSolver: after a certified solve, precondition the next with
  // its S + eta I plus the new measurements (the previous multipliers shift
  // the rotation block) rather than M + delta I; see preconditioner.h.
  bool shifted_preconditioner = true;
  // ... and apply that preconditioner by updating the certified solve's own
  // factorization with the measurements added since (Woodbury identity, see
  // updated_preconditioner.h) instead of factoring, when that is cheaper:
  // (residuals touching old variables) x nnz(L) < this x the factorization's
  // flops (measured against 0.5, streamed instructions: CSAIL -9.4%, FR079
  // -5.3%, M3500 -0.7%, intel -0.5%, MITb +2.5%). 0 never updates.
  double preconditioner_update_ratio = 2;
  int max_rtr_iterations = 500;
  int max_tcg_iterations = 1000;
  // tCG preconditioner: false uses the exact M^-1 through the sparse
  // augmented matrix (Appendix C), measured fastest on every benchmark, with
  // or without landmarks; true uses the cheaper rotation block of Gamma~.
  bool rotation_block_preconditioner = false;
};

struct Certificate {
  bool certified = false;
  double objective = 0;      // F of the rounded solution (the paper's objective)
  double relaxed_objective = 0;  // tr(M Y Y^H) = tr(Lambda) at the final Y
  // No feasible point has smaller F (always proved): tr(Lambda) - n eta once
  // S + eta I > 0 was proved; else 0 (F >= 0), e.g. for a staircase stopped
  // at max_rank on a saddle, whose tr(Lambda) may lie above the optimum.
  double lower_bound = 0;
  double relative_gap = 0;   // (objective - lower_bound) / max(objective, 1e-10 n d), d the median diagonal of Gamma~
  double eta = 0;
  double lambda_min = 0;     // estimate of lambda_min(S); >= -eta when certified
  int rank = 0;              // rank r of the final staircase level
};

struct SolveStatistics {
  int rtr_iterations = 0;     // outer trust-region iterations, all levels
  int tcg_iterations = 0;     // inner CG iterations, all levels
  int rank_escalations = 0;
  int data_matrix_products = 0;
  // Attempts to prove S + eta I > 0 (one per pass of the staircase; a pass
  // that fails is refined or escapes a saddle and tries again).
  int certificate_attempts = 0;
  // Incremental only: the update added just leaf poses and first landmark
  // sightings, so the previous certificate extends to the new graph without
  // a solve (see IncrementalSolver).
  bool trivial_extension = false;
  // Incremental only: preconditioned with the previous certified solve's shift.
  bool shifted_preconditioner = false;
  // ... applied by updating that solve's factorization (no factorization of its own).
  bool updated_preconditioner = false;
  // The factorizations used a fresh AMD order (always in batch; incrementally
  // only when the reused order's fill grew, see reorder_fill_growth).
  bool reordered = false;
  // Rounding Y did not reach the lower bound, so the map was polished
  // locally on (QP) (to polish_grad_tol_rel, or its streaming value).
  bool polished = false;
  // Incremental only: what the re-ordering this solve started from took
  // (IncrementalSolver::prepare or prepare_in_background, on its own time
  // before this solve, not in time_build); 0 if none.
  double time_prepare = 0;
  // Incremental only: the order this solve extended came from nested
  // dissection (SolverOptions::dissection_flops_per_node).
  bool dissection_order = false;
  double time_build = 0, time_init = 0, time_optimize = 0, time_certify = 0,
         time_recover = 0;  // seconds
};

struct Solution {
  // Indexed like MeasurementGraph::pose_ids() / landmark_ids().
  std::vector<PoseId> pose_ids;
  std::vector<Pose2> poses;
  std::vector<LandmarkId> landmark_ids;
  std::vector<Point2> landmarks;
  Certificate certificate;
  SolveStatistics stats;
};

// Throws InvalidOptionsError naming the first field out of its range (see
// solver_options.cpp). solve() and IncrementalSolver's constructor call it.
void check_options(const SolverOptions& options);

// Threads for the sparse factorizations and substitutions of large factors
// (from 1e5 flops; intel's certificate at ~1000 poses on): with 2 (the
// default, unless the environment says CPLSLAM_THREADS=1) one helper thread
// per process takes half of their rows (two sets of elimination subtrees)
// while the calling thread does the other half; with 1 the calling thread
// does both. The numbers are the same either way. Process-wide; throws
// InvalidOptionsError for anything but 1 or 2.
void set_solver_threads(int threads);
int solver_threads();

// Solves the graph to global optimality and certifies the result.
// Throws EmptyGraphError / DisconnectedGraphError on an unsolvable graph,
// InvalidOptionsError on options check_options() rejects.
Solution solve(const MeasurementGraph& graph, const SolverOptions& options = {});

// The paper's objective F (MLE) evaluated by a direct sum over measurements,
// for any poses/landmarks indexed like the graph.
double evaluate_objective(const MeasurementGraph& graph, const std::vector<Pose2>& poses,
                          const std::vector<Point2>& landmarks);

}  // namespace cplslam
