// Internal entry point shared by the batch and the incremental solver.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "cplslam/solver.h"

namespace cplslam {

// What the incremental solver keeps from a solve besides the Solution.
struct SolveInternals {
  Eigen::MatrixXcd y;       // the staircase's final Y (n x rank)
  double gap_resolution = 0;  // floor of the relative gap's denominator
};

// Relative gap as reported everywhere: (F - bound) / max(F, resolution).
inline double relative_gap(double objective, double lower_bound, double resolution) {
  return (objective - lower_bound) / std::max(std::abs(objective), resolution);
}

// solve(), optionally warm-started from Y (n x r, rows on the unit sphere,
// indexed like the graph's poses) instead of the chosen initialization.
Solution solve_from(const MeasurementGraph& graph, const SolverOptions& options,
                    const Eigen::MatrixXcd* warm_start, SolveInternals* internals);

}  // namespace cplslam
