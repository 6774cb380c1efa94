// Internal entry point shared by the batch and the incremental solver.
#pragma once

#include <Eigen/Core>

#include "cplslam/solver.h"

namespace cplslam {

// solve(), optionally warm-started from Y (n x r, rows on the unit sphere,
// indexed like the graph's poses) instead of the chosen initialization; the
// staircase's final Y is written to final_y when given.
Solution solve_from(const MeasurementGraph& graph, const SolverOptions& options,
                    const Eigen::MatrixXcd* warm_start, Eigen::MatrixXcd* final_y);

}  // namespace cplslam
