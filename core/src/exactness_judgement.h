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
ExactnessReport judge_relaxation_exactness(Solution solution, const Eigen::MatrixXcd& y,
                                           const ProblemMatrices& problem,
                                           const std::function<bool()>& interrupted = {});

}  // namespace cplslam
