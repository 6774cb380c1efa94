// The verdict of check_relaxation_exactness (cplslam/relaxation_exactness.h)
// for a solve already done: by the batch solver there, by IncrementalSolver::
// check_exactness from its refine().
#pragma once

#include <Eigen/Core>
#include <functional>

#include "cplslam/relaxation_exactness.h"
#include "problem_matrices.h"

namespace cplslam {

// Examines the staircase's final Y (n x rank, not truncated: the multipliers
// are those of this Y) of the solve that gave `solution`, whose matrices are
// `problem` (of the same graph, in any elimination order). The report
// carries `solution`. `interrupted` as in IncrementalSolver::check_exactness.
// `start`, if given, starts the iteration for S's smallest eigenpairs
// (CertificateChecker::smallest_eigenpairs); `basis`, if given, receives
// that iteration's Ritz vectors (empty if it did not run).
ExactnessReport judge_relaxation_exactness(Solution solution, const Eigen::MatrixXcd& y,
                                           const ProblemMatrices& problem,
                                           const std::function<bool()>& interrupted = {},
                                           const Eigen::MatrixXcd* start = nullptr,
                                           Eigen::MatrixXcd* basis = nullptr);

}  // namespace cplslam
