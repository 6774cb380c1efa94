// check_options: SolverOptions' ranges, so that a misconfigured solver says
// which field is wrong instead of never certifying or never stopping; and
// set_solver_threads, the one process-wide setting.
#include <cmath>
#include <cstdio>
#include <string>

#include "cplslam/errors.h"
#include "cplslam/solver.h"
#include "second_thread.h"

namespace cplslam {
namespace {

[[noreturn]] void reject(const char* field, double value, const std::string& range) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g", value);
  throw InvalidOptionsError(std::string("SolverOptions::") + field + " = " + text + ": " + range);
}

void require_positive(const char* field, double value) {
  if (!(value > 0) || !std::isfinite(value)) reject(field, value, "must be positive and finite");
}

void require_at_least(const char* field, double value, int least) {
  if (!std::isfinite(value)) reject(field, value, "must be finite");
  if (!(value >= least)) reject(field, value, "must be at least " + std::to_string(least));
}

// The bound S + eta I > 0 proves is n eta = eta_rel tr(Lambda) below F, so a
// certified gap needs eta_rel below max_relative_gap.
void require_eta(const char* field, double value, double max_relative_gap) {
  if (!(value >= 0) || !(value < max_relative_gap)) {
    char range[160];
    std::snprintf(range, sizeof range,
                  "must be >= 0 and below max_relative_gap = %.6g (the bound it proves is eta_rel F below F: "
                  "nothing could be certified)",
                  max_relative_gap);
    reject(field, value, range);
  }
}

}  // namespace

void check_options(const SolverOptions& o) {
  require_at_least("r0", o.r0, 1);
  require_at_least("max_rank", o.max_rank, 1);
  if (!(o.max_relative_gap > 0) || !(o.max_relative_gap < 1)) reject("max_relative_gap", o.max_relative_gap, "must be in (0, 1)");
  require_eta("eta_rel", o.eta_rel, o.max_relative_gap);
  require_eta("streaming_eta_rel", o.streaming_eta_rel, o.max_relative_gap);
  require_positive("grad_tol_rel", o.grad_tol_rel);
  require_positive("streaming_grad_tol_rel", o.streaming_grad_tol_rel);
  require_positive("polish_grad_tol_rel", o.polish_grad_tol_rel);
  require_positive("streaming_polish_grad_tol_rel", o.streaming_polish_grad_tol_rel);
  require_positive("tcg_kappa", o.tcg_kappa);
  require_positive("streaming_tcg_kappa", o.streaming_tcg_kappa);
  require_at_least("min_tcg_iterations", o.min_tcg_iterations, 0);
  require_at_least("streaming_min_tcg_iterations", o.streaming_min_tcg_iterations, 0);
  require_at_least("max_rtr_iterations", o.max_rtr_iterations, 1);
  require_at_least("max_tcg_iterations", o.max_tcg_iterations, 1);
  require_at_least("reorder_fill_growth", o.reorder_fill_growth, 0);
  require_at_least("busy_reorder_fill_growth", o.busy_reorder_fill_growth, 0);
  require_at_least("max_extended_fill_growth", o.max_extended_fill_growth, 0);
  require_at_least("dissection_flops_per_node", o.dissection_flops_per_node, 0);
  require_at_least("preconditioner_update_ratio", o.preconditioner_update_ratio, 0);
}

void set_solver_threads(int threads) {
  if (threads != 1 && threads != 2)
    throw InvalidOptionsError("solver threads = " + std::to_string(threads) + ": must be 1 or 2");
  set_second_thread(threads == 2);
}

int solver_threads() { return second_thread_enabled() ? 2 : 1; }

}  // namespace cplslam
