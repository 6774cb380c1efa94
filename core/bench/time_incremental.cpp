// time_incremental: streams a g2o file pose by pose through IncrementalSolver
// (no transport) and prints per-update solve latency percentiles, the share
// of trivial extensions, certification rate and the final F against batch.
// Usage: time_incremental FILE [FILE...]   (CPLSLAM_DUMP=FILE for per-solve lines,
//        CPLSLAM_R0=r for the staircase's starting rank, CPLSLAM_ROTATION_BLOCK=1
//        for the rotation-block preconditioner, CPLSLAM_GRAD_TOL=x for grad_tol_rel,
//        CPLSLAM_STREAM_TOL=x for streaming_grad_tol_rel, CPLSLAM_REORDER=x for
//        reorder_fill_growth, CPLSLAM_DISSECTION=x for dissection_flops_per_node,
//        CPLSLAM_SHIFTED_PRECON=0|1, CPLSLAM_UPDATE_RATIO=x, CPLSLAM_SLEEP_US=us idle
//        before each step, as between lock-step updates, CPLSLAM_SPIN_US=us polling
//        before each step, as cplslamd --spin-us, CPLSLAM_ETA_REL=x, CPLSLAM_STREAM_POLISH_TOL=x,
//        CPLSLAM_STREAM_KAPPA=x, CPLSLAM_STREAM_MIN_TCG=k,
//        CPLSLAM_PREPARE=0 not to call prepare() after each step as cplslamd does when
//        idle, CPLSLAM_PREPARE=bg to call prepare_in_background() instead (cplslamd
//        --prepare background; the next step then overlaps it), CPLSLAM_PROFILE_FROM=k to
//        call the solves from step k on through late_solve() (for a profiler's
//        --toggle-collect), CPLSLAM_CHECK_UNCERTIFIED=1 to solve the graph of every
//        map that is not certified again in batch (check_relaxation_exactness, outside
//        the timings) and report whether the batch solver certifies it and whether its
//        relaxation is exact, CPLSLAM_REFINE_UNCERTIFIED=1 to refine() every map that is
//        not certified and check_exactness() it, as cplslamd does at a pause (outside the
//        timings, but the stream goes on from the refined map), and compare its F with a
//        batch solve's; final F is after refine())
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "cplslam/graph_reader.h"
#include "cplslam/incremental_solver.h"
#include "cplslam/relaxation_exactness.h"
#include "online_steps.h"
#include "percentile.h"

namespace {

using cplslam::bench::percentile;

// The solves from step CPLSLAM_PROFILE_FROM on go through this function, so
// that a profiler can collect only them (valgrind --tool=callgrind
// --toggle-collect=late_solve): the late loop closures that make the p99.
__attribute__((noinline)) const cplslam::Solution& late_solve(cplslam::IncrementalSolver& inc) { return inc.solve(); }

// |f - batch| relative to batch; an optimum below 1e-9 (kitti_08: odometry
// only, F ~ 1e-21) counts as 1e-9, so two zeros to rounding do not read 100 %.
double relative_to_batch(double f, double batch) { return std::abs(f - batch) / std::max(std::abs(batch), 1e-9); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: time_incremental FILE [FILE...]\n");
    return 2;
  }
  std::printf("%-16s %6s %6s %9s %8s %8s %8s %8s %7s %6s %14s %14s %8s\n", "dataset", "n", "n'", "total s",
              "p50 ms", "p90 ms", "p99 ms", "max ms", "trivial", "cert", "final F", "batch F", "rel dF");
  // CPLSLAM_DUMP=FILE: one line per non-trivial solve (step, ms, RTR and tCG
  // iterations, escalations, build/optimize/certify/recover ms, rank, AMD
  // reordered, preconditioner updated, certificate attempts, M products
  // including polishing).
  FILE* dump = std::getenv("CPLSLAM_DUMP") != nullptr ? std::fopen(std::getenv("CPLSLAM_DUMP"), "w") : nullptr;
  for (int a = 1; a < argc; ++a) {
    const cplslam::MeasurementGraph g = cplslam::read_graph_file(argv[a]);
    const std::vector<cplslam::bench::OnlineStep> steps = cplslam::bench::online_steps(g);
    cplslam::SolverOptions options;
    if (const char* r0 = std::getenv("CPLSLAM_R0")) options.r0 = std::atoi(r0);
    if (std::getenv("CPLSLAM_ROTATION_BLOCK") != nullptr) options.rotation_block_preconditioner = true;
    if (const char* g = std::getenv("CPLSLAM_GRAD_TOL")) options.grad_tol_rel = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_STREAM_TOL")) options.streaming_grad_tol_rel = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_REORDER")) options.reorder_fill_growth = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_DISSECTION")) options.dissection_flops_per_node = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_SHIFTED_PRECON")) options.shifted_preconditioner = std::atoi(g) != 0;
    if (const char* g = std::getenv("CPLSLAM_UPDATE_RATIO")) options.preconditioner_update_ratio = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_ETA_REL")) options.eta_rel = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_STREAM_ETA_REL")) options.streaming_eta_rel = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_STREAM_POLISH_TOL")) options.streaming_polish_grad_tol_rel = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_STREAM_KAPPA")) options.streaming_tcg_kappa = std::atof(g);
    if (const char* g = std::getenv("CPLSLAM_STREAM_MIN_TCG")) options.streaming_min_tcg_iterations = std::atoi(g);
    cplslam::IncrementalSolver inc(options);
    std::vector<double> ms;
    int trivial = 0, certified = 0, shifted = 0, reordered = 0, updated = 0, dissected = 0;
    double t_build = 0, t_opt = 0, t_cert = 0, t_rec = 0, rtr = 0;
    const auto t_start = std::chrono::steady_clock::now();
    const int spin_us = std::getenv("CPLSLAM_SPIN_US") != nullptr ? std::atoi(std::getenv("CPLSLAM_SPIN_US")) : 0;
    const bool background = std::getenv("CPLSLAM_PREPARE") != nullptr && std::string(std::getenv("CPLSLAM_PREPARE")) == "bg";
    const bool prepare = std::getenv("CPLSLAM_PREPARE") == nullptr || background || std::atoi(std::getenv("CPLSLAM_PREPARE")) != 0;
    // CPLSLAM_CHECK_UNCERTIFIED: each uncertified map's graph solved again in
    // batch: a stream may only leave uncertified what the batch solver cannot
    // certify either (a relaxation that is not tight), which the exactness
    // check then shows.
    const bool check_uncertified = std::getenv("CPLSLAM_CHECK_UNCERTIFIED") != nullptr;
    // CPLSLAM_REFINE_UNCERTIFIED: what a refined map that is not certified
    // says of itself in cplslamd, and whether its F is the batch solver's.
    const bool refine_uncertified = std::getenv("CPLSLAM_REFINE_UNCERTIFIED") != nullptr;
    int refined_uncertified = 0, refined_above_batch = 0;
    int streamed_verdicts[3] = {0, 0, 0};
    std::vector<double> refine_ms_each, check_ms_each, refined_excess;
    int uncertified = 0, batch_certifies = 0;
    int verdicts[3] = {0, 0, 0};  // of the exactness check, by cplslam::Exactness
    std::vector<double> batch_gaps, streamed_excess;
    int prepared = 0;
    double t_prepare = 0;
    const int sleep_us = std::getenv("CPLSLAM_SLEEP_US") != nullptr ? std::atoi(std::getenv("CPLSLAM_SLEEP_US")) : 0;
    const std::size_t profile_from = std::getenv("CPLSLAM_PROFILE_FROM") != nullptr
                                         ? static_cast<std::size_t>(std::atol(std::getenv("CPLSLAM_PROFILE_FROM")))
                                         : g.num_poses();
    for (std::size_t k = 0; k < g.num_poses(); ++k) {
      if (sleep_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
      if (spin_us > 0) {  // as cplslamd --spin-us does between updates
        const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(spin_us);
        while (std::chrono::steady_clock::now() < until) {}
      }
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto* m : steps[k].poses) inc.add(*m);
      for (const auto* m : steps[k].landmarks) inc.add(*m);
      if (inc.num_unsolved() == 0) continue;
      const cplslam::Solution& s = k >= profile_from ? late_solve(inc) : inc.solve();
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (check_uncertified && !s.certificate.certified) {
        const cplslam::ExactnessReport e = cplslam::check_relaxation_exactness(inc.graph());
        const cplslam::Solution& b = e.solution;  // the batch solve
        ++uncertified;
        ++verdicts[static_cast<int>(e.verdict)];
        if (e.verdict != cplslam::Exactness::kNotExact)
          std::fprintf(stderr, "step %zu: relaxation %s: %s\n", k, cplslam::to_string(e.verdict), e.reason.c_str());
        if (b.certificate.certified) {
          ++batch_certifies;
          std::fprintf(stderr, "step %zu: streamed map not certified (gap %.3e), batch certifies (gap %.3e)\n", k,
                       s.certificate.relative_gap, b.certificate.relative_gap);
        }
        if (s.certificate.objective > (1 + 1e-5) * b.certificate.objective)
          std::fprintf(stderr, "step %zu: streamed F %.10g (gap %.3e) above batch F %.10g (gap %.3e)\n", k,
                       s.certificate.objective, s.certificate.relative_gap, b.certificate.objective,
                       b.certificate.relative_gap);
        batch_gaps.push_back(b.certificate.relative_gap);
        streamed_excess.push_back((s.certificate.objective - b.certificate.objective) / b.certificate.objective);
      }
      if (const std::string e = inc.take_prepare_error(); !e.empty()) std::fprintf(stderr, "prepare error: %s\n", e.c_str());
      if (prepare) {  // as cplslamd does once its queue is empty: timed apart from the step
        const auto tp = std::chrono::steady_clock::now();
        if (background ? inc.prepare_in_background() : inc.prepare()) {
          ++prepared;
          t_prepare += std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
        }
      }
      if (dump != nullptr && !s.stats.trivial_extension)
        std::fprintf(dump, "%zu %.3f %d %d %d %.3f %.3f %.3f %.3f %d %d %d %d %d\n", k, ms.back(), s.stats.rtr_iterations,
                     s.stats.tcg_iterations, s.stats.rank_escalations, 1e3 * s.stats.time_build,
                     1e3 * s.stats.time_optimize, 1e3 * s.stats.time_certify, 1e3 * s.stats.time_recover,
                     s.certificate.rank, s.stats.reordered ? 1 : 0, s.stats.updated_preconditioner ? 1 : 0, s.stats.certificate_attempts, s.stats.data_matrix_products);
      trivial += s.stats.trivial_extension ? 1 : 0;
      t_build += s.stats.time_build;
      t_opt += s.stats.time_optimize;
      t_cert += s.stats.time_certify;
      t_rec += s.stats.time_recover;
      rtr += s.stats.rtr_iterations;
      shifted += s.stats.shifted_preconditioner ? 1 : 0;
      reordered += s.stats.reordered ? 1 : 0;
      dissected += s.stats.dissection_order ? 1 : 0;
      updated += s.stats.updated_preconditioner ? 1 : 0;
      certified += s.certificate.certified ? 1 : 0;
      // (Last: refine() replaces the solution `s` refers to.)
      if (refine_uncertified && !s.certificate.certified) {
        const auto tr = std::chrono::steady_clock::now();
        const cplslam::Solution& r = inc.refine();
        const auto tc = std::chrono::steady_clock::now();
        if (!r.certificate.certified) {
          const double refined_f = r.certificate.objective;  // (check_exactness does not solve again here)
          const cplslam::ExactnessReport e = inc.check_exactness();
          const auto te = std::chrono::steady_clock::now();
          ++refined_uncertified;
          ++streamed_verdicts[static_cast<int>(e.verdict)];
          refine_ms_each.push_back(std::chrono::duration<double, std::milli>(tc - tr).count());
          check_ms_each.push_back(std::chrono::duration<double, std::milli>(te - tc).count());
          const double batch_f = cplslam::solve(inc.graph()).certificate.objective;
          refined_excess.push_back((refined_f - batch_f) / batch_f);
          if (refined_f > (1 + 1e-9) * batch_f) {
            ++refined_above_batch;
            std::fprintf(stderr, "step %zu: refined F %.10g above batch F %.10g\n", k, refined_f, batch_f);
          }
        }
      }
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const double batch = cplslam::solve(g).certificate.objective;
    std::string name = argv[a];
    name = name.substr(name.find_last_of('/') + 1);
    const double streamed_f = inc.solution().certificate.objective;
    // What the daemon does once the stream pauses: one refinement at the batch
    // tolerance (timed apart from the stream).
    const auto t_refine = std::chrono::steady_clock::now();
    const double final_f = inc.refine().certificate.objective;
    const double refine_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_refine).count();
    std::printf("%-16s %6zu %6zu %9.2f %8.3f %8.3f %8.2f %8.1f %6.1f%% %5.1f%% %14.8g %14.8g %8.1e\n",
                name.c_str(), g.num_poses(), g.num_landmarks(), total, percentile(ms, 0.5),
                percentile(ms, 0.9), percentile(ms, 0.99), percentile(ms, 1.0),
                100.0 * trivial / static_cast<double>(ms.size()),
                100.0 * certified / static_cast<double>(ms.size()), final_f, batch,
                relative_to_batch(final_f, batch));
    const double solves = static_cast<double>(ms.size() - static_cast<std::size_t>(trivial));
    std::printf("    per non-trivial solve: build %.2f ms, optimize %.2f ms (%.1f RTR it), certify %.2f ms, "
                "recover %.2f ms; AMD %.0f%%, shifted preconditioner %.0f%% (updated %.0f%%); last streamed F rel %.1e from "
                "batch, refine() %.1f ms\n",
                1e3 * t_build / solves, 1e3 * t_opt / solves, rtr / solves, 1e3 * t_cert / solves,
                1e3 * t_rec / solves, 100.0 * reordered / solves, 100.0 * shifted / solves, 100.0 * updated / solves, relative_to_batch(streamed_f, batch),
                refine_ms);
    if (check_uncertified)
      std::printf("    uncertified maps: %d, of which the batch solver certifies %d; relaxation not exact %d, exact %d, "
                  "undecided %d; batch relative gaps of their graphs "
                  "min %.2e median %.2e max %.2e; streamed F over batch F (relative) min %.2e median %.2e max %.2e\n",
                  uncertified, batch_certifies, verdicts[static_cast<int>(cplslam::Exactness::kNotExact)],
                  verdicts[static_cast<int>(cplslam::Exactness::kExact)],
                  verdicts[static_cast<int>(cplslam::Exactness::kUndecided)], percentile(batch_gaps, 0), percentile(batch_gaps, 0.5),
                  percentile(batch_gaps, 1), percentile(streamed_excess, 0), percentile(streamed_excess, 0.5),
                  percentile(streamed_excess, 1));
    if (refine_uncertified)
      std::printf("    refined maps not certified: %d; from the stream's own Y relaxation not exact %d, exact %d, "
                  "undecided %d; refine() ms median %.1f max %.1f, check_exactness() ms median %.1f max %.1f; "
                  "refined F over batch F (relative) min %.2e median %.2e max %.2e, above it by 1e-9: %d\n",
                  refined_uncertified, streamed_verdicts[static_cast<int>(cplslam::Exactness::kNotExact)],
                  streamed_verdicts[static_cast<int>(cplslam::Exactness::kExact)],
                  streamed_verdicts[static_cast<int>(cplslam::Exactness::kUndecided)], percentile(refine_ms_each, 0.5),
                  percentile(refine_ms_each, 1), percentile(check_ms_each, 0.5), percentile(check_ms_each, 1),
                  percentile(refined_excess, 0), percentile(refined_excess, 0.5), percentile(refined_excess, 1),
                  refined_above_batch);
    if (prepared > 0)
      std::printf("    prepare() between steps (not in the step times): %d times, %.2f ms each; nested dissection "
                  "tried %zu times, kept %zu (%d solves in its orders)\n",
                  prepared, 1e3 * t_prepare / prepared, inc.dissections_tried(), inc.dissection_orders(), dissected);
    std::fflush(stdout);
  }
  return 0;
}
