// Algorithm 3 of the paper (CPL-SLAM): build M (Eq. 14, implicitly),
// initialize, run the Riemannian staircase (Algorithm 1, staircase.cpp), round
// (Algorithm 2), recover translations and landmarks (Eq. 13), certify.
#include "cplslam/solver.h"

#include <chrono>
#include <cmath>

#include "augmented_system.h"
#include "certificate.h"
#include "data_matrix.h"
#include "initialization.h"
#include "objective.h"
#include "oblique_manifold.h"
#include "preconditioner.h"
#include "problem_matrices.h"
#include "rounding.h"
#include "second_thread.h"
#include "solve_pipeline.h"
#include "staircase.h"
#include "trust_region.h"
#include "updated_preconditioner.h"

namespace cplslam {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Solution solve(const MeasurementGraph& graph, const SolverOptions& options) {
  check_options(options);
  return solve_from(graph, options, SolveHints{}, nullptr);
}

Solution solve_from(const MeasurementGraph& graph, const SolverOptions& options, const SolveHints& hints,
                    SolveInternals* internals) {
  if (!hints.connected || graph.num_poses() == 0) graph.check_solvable();
  const HelperWatch watch;  // (the two-thread halves of one solve come close together)
  Solution sol;
  auto t0 = std::chrono::steady_clock::now();
  // The hinted matrices are never modified (a re-ordering may be reading
  // them): grown into a new object unless already current, or in place if
  // the caller owns them alone (SolveHints::own_problem).
  std::shared_ptr<const ProblemMatrices> kept =
      hints.own_problem != nullptr ? std::shared_ptr<const ProblemMatrices>(hints.own_problem) : hints.problem;
  // A grow in the hinted order that would fill too much grows in AMD's
  // instead (ProblemMatrices::fell_back_to_amd), telling so early.
  const double max_flops = hints.max_extended_flops_per_entry > 0
                               ? hints.max_extended_flops_per_entry *
                                     static_cast<double>(GraphPrefix::of(graph).entries())
                               : kNoFlopsLimit;
  // (is_up_to_date compares the whole node order: asked once)
  const bool up_to_date = kept != nullptr && is_up_to_date(*kept, graph, hints.node_order);
  const bool grown_in_place =
      !up_to_date && kept != nullptr && hints.own_problem != nullptr &&
      grow_problem_matrices_in_place(hints.own_problem.get(), graph, hints.node_order, max_flops);
  if (!up_to_date && !grown_in_place) {
    auto grown = std::make_shared<ProblemMatrices>();
    const ProblemMatrices none;
    grow_problem_matrices(kept != nullptr ? *kept : none, graph, hints.node_order, grown.get(), max_flops);
    kept = std::move(grown);
  }
  bool reordered = hints.node_order == nullptr || (!up_to_date && kept->fell_back_to_amd);
  if (!reordered && kept->augmented_symbolic.flops > max_flops) {
    // Up to date, but analyzed under a looser limit: the kept entries moved
    // into AMD's order (none assembled again).
    auto fresh = std::make_shared<ProblemMatrices>();
    grow_problem_matrices(*kept, graph, nullptr, fresh.get());
    kept = std::move(fresh);
    reordered = true;
  }
  const ProblemMatrices& problem = *kept;
  const DataMatrix m(problem);
  const auto augmented = std::make_shared<AugmentedSystem>(problem);
  const CertifiedFactor* previous =
      options.shifted_preconditioner && !options.rotation_block_preconditioner ? hints.previous : nullptr;
  std::unique_ptr<Preconditioner> precon;
  if (previous != nullptr && options.preconditioner_update_ratio > 0) {
    UpdateLimits limits;
    limits.max_residual_nonzeros_per_flop = options.preconditioner_update_ratio;
    precon = UpdatedPreconditioner::create(*previous, graph, preconditioner_regularization(problem), limits);
  }
  const bool updated = precon != nullptr;
  if (!updated)
    precon = make_preconditioner(problem, options.rotation_block_preconditioner ? PreconditionerKind::kRotationBlock
                                                                                : PreconditionerKind::kAugmented,
                                 augmented.get(), previous != nullptr ? &previous->shift : nullptr);
  CertificateChecker checker(problem, *augmented);
  sol.stats.time_build = seconds_since(t0);
  sol.stats.reordered = reordered;

  t0 = std::chrono::steady_clock::now();
  const Eigen::Index n = static_cast<Eigen::Index>(graph.num_poses());
  Eigen::MatrixXcd y0;
  if (hints.warm_start != nullptr && hints.warm_start->rows() == n && hints.warm_start->cols() >= 1) {
    y0 = *hints.warm_start;
    if (y0.cols() < options.r0) y0.conservativeResizeLike(Eigen::MatrixXcd::Zero(n, options.r0));
  } else {
    const Eigen::VectorXcd z0 = options.init == Initialization::kChordal
                                    ? chordal_initialization(graph)
                                    : odometry_initialization(graph);
    y0 = Eigen::MatrixXcd::Zero(n, std::max(1, options.r0));
    y0.col(0) = z0;  // Y0 = [z0 0] (Algorithm 1, line 2)
    if (options.init == Initialization::kChordal && graph.num_landmarks() > 0 &&
        !options.rotation_block_preconditioner) {
      // Chordal initialization sees only pose-pose rotations. One step of
      // inverse iteration with M (the exact preconditioner's solve) folds the
      // landmarks' information in; measured: victoriaPark then needs no saddle
      // escape (3.5x fewer instructions), cityTrees10000 needs 1.8x more.
      const Eigen::MatrixXcd w = precon->apply(y0.leftCols(1));
      for (Eigen::Index k = 0; k < n; ++k)
        if (std::abs(w(k, 0)) > 0) y0(k, 0) = w(k, 0) / std::abs(w(k, 0));
    }
  }
  sol.stats.time_init = seconds_since(t0);

  StaircaseOptions so;
  so.max_rank = std::max(options.max_rank, static_cast<int>(y0.cols()));
  so.eta_rel = options.eta_rel;
  so.grad_tol_rel = options.grad_tol_rel;
  so.trust_region.max_iterations = options.max_rtr_iterations;
  so.trust_region.max_inner_iterations = options.max_tcg_iterations;
  so.trust_region.kappa = options.tcg_kappa;
  so.trust_region.min_inner_iterations = options.min_tcg_iterations;
  so.trust_region.interrupted = hints.interrupted;
  const StaircaseResult st = riemannian_staircase(m, *precon, checker, y0, so);
  sol.stats.time_optimize = st.time_optimize;
  sol.stats.time_certify = st.time_certify;
  sol.stats.rtr_iterations = st.rtr_iterations;
  sol.stats.tcg_iterations = st.tcg_iterations;
  sol.stats.rank_escalations = st.escalations;
  sol.stats.certificate_attempts = st.certificate_attempts;

  t0 = std::chrono::steady_clock::now();
  Eigen::VectorXcd z = round_solution(st.y);
  const double lower_bound = st.lower_bound;  // 0 unless S + eta I > 0 was proved
  // Gaps are relative to F; for a (nearly) noiseless graph F ~ 0 is round-off,
  // so the denominator is at least a resolution of 1e-10 n d, d a typical
  // diagonal entry of Gamma~ (n d is the size of F for unit residuals). The
  // median, not the largest: one measurement weighted 1e12 times the others
  // made a real F (3.65, bound 0) look like round-off, "certified".
  // (The median costs O(n): only wanted when F is below the largest entry's
  // resolution, which bounds the median's; else the gap is relative to F.)
  auto resolution_for = [&](double f) {
    const double coarse = 1e-10 * static_cast<double>(n) * problem.scale;
    return coarse <= std::abs(f) ? coarse : 1e-10 * static_cast<double>(n) * typical_diagonal(problem);
  };
  // Poses and landmarks for rotations z (Eq. 13), and F evaluated directly
  // (= z^H M z: beta is optimal for z).
  sol.pose_ids = graph.pose_ids();
  sol.landmark_ids = graph.landmark_ids();
  auto recover = [&](const Eigen::VectorXcd& rotations) {
    const Eigen::VectorXcd beta = m.recover_beta(rotations);
    std::vector<Complex> c(graph.num_poses()), z(graph.num_poses()), s(graph.num_landmarks());
    sol.poses.resize(graph.num_poses());
    sol.landmarks.resize(graph.num_landmarks());
    for (Eigen::Index k = 0; k < n; ++k) {
      c[k] = k == 0 ? Complex(0) : beta(static_cast<Eigen::Index>(problem.pose_row(k)));
      z[k] = rotations(k);
      sol.poses[k] = Pose2::from_complex(c[k], z[k]);
    }
    for (std::size_t l = 0; l < graph.num_landmarks(); ++l) {
      s[l] = beta(static_cast<Eigen::Index>(problem.landmark_row(l)));
      sol.landmarks[l] = {s[l].real(), s[l].imag()};
    }
    return evaluate_objective(graph, c, z, s);  // from (c, z) directly: no trigonometry
  };
  double f_rounded = recover(z);
  Eigen::VectorXcd map_rotations;  // of the poses reported (for SolveInternals)
  if (f_rounded - lower_bound > options.max_relative_gap * std::max(std::abs(f_rounded), resolution_for(f_rounded))) {
    // Rounding did not reach the bound (the relaxation may not be tight, or Y
    // is far from rank one): polish locally on (QP) itself, keep the better.
    // Start from the hinted rotations instead when they are better (the
    // previous map's, extended: already a local minimum of a prefix, where
    // the rounded Y of a relaxation that is not tight is far from one).
    TrustRegionOptions polish = so.trust_region;
    polish.grad_tol = options.polish_grad_tol_rel * std::abs(st.relaxed_objective) / std::sqrt(static_cast<double>(n));
    const bool hinted = hints.rotations != nullptr && hints.rotations->size() == n;
    Eigen::MatrixXcd hint_mz;
    if (hinted) hint_mz = m.apply(*hints.rotations);
    const bool from_hint = hinted && oblique::inner(*hints.rotations, hint_mz) < f_rounded;
    sol.stats.polished = true;
    TrustRegionResult local = from_hint ? minimize_trust_region(m, *precon, *hints.rotations, polish, &hint_mz)
                                        : minimize_trust_region(m, *precon, z, polish);
    if (from_hint && hints.polish_rounded_too) {
      TrustRegionResult rounded = minimize_trust_region(m, *precon, z, polish);
      if (rounded.f < local.f) local = std::move(rounded);
    }
    if (local.f < f_rounded) {
      const Eigen::VectorXcd polished = round_solution(local.y);
      const std::vector<Pose2> poses = sol.poses;
      const std::vector<Point2> landmarks = sol.landmarks;
      const double f_polished = recover(polished);
      if (f_polished < f_rounded) {
        f_rounded = f_polished;
        map_rotations = polished;
      } else {  // rounding the polished iterate lost what polishing gained
        sol.poses = poses;
        sol.landmarks = landmarks;
      }
    }
  }
  Certificate& cert = sol.certificate;
  cert.objective = f_rounded;
  cert.relaxed_objective = st.relaxed_objective;
  cert.eta = st.eta;
  cert.lambda_min = st.lambda_min;
  cert.rank = st.rank;
  cert.lower_bound = lower_bound;
  const double resolution = resolution_for(cert.objective);
  cert.relative_gap = relative_gap(cert.objective, cert.lower_bound, resolution);
  cert.certified = st.certified && cert.relative_gap <= options.max_relative_gap;
  sol.stats.time_recover = seconds_since(t0);
  sol.stats.data_matrix_products = static_cast<int>(m.num_products());
  if (internals != nullptr) {
    internals->y = st.y;
    internals->rotations = map_rotations.size() > 0 ? std::move(map_rotations) : std::move(z);
    internals->gap_resolution = resolution;
    internals->problem = std::move(kept);
    internals->augmented_factor_flops = augmented->factor_flops();
    internals->used_shifted_preconditioner = precon->shifted();
    internals->used_updated_preconditioner = updated;
    internals->certified = CertifiedFactor{};
    if (st.certified) {
      // The staircase stops right after the factorization that proved
      // S + eta I > 0; polishing may have re-factored for the preconditioner.
      internals->certified = CertifiedFactor{GraphPrefix::of(graph), st.eta - st.lambda.array(),
                                             augmented->owned_by(&checker) ? augmented : nullptr};
    }
  }
  return sol;
}

}  // namespace cplslam
