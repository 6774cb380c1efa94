// F of (MLE) from the complex representation the solver works in, so that no
// pose angle goes through trigonometry (the public evaluate_objective of
// cplslam/solver.h converts poses and calls this).
#pragma once

#include <complex>
#include <vector>

#include "cplslam/measurement_graph.h"

namespace cplslam {

// c[k], z[k]: translation and unit rotation of pose k (compact indices);
// s[l]: position of landmark l.
double evaluate_objective(const MeasurementGraph& graph, const std::vector<std::complex<double>>& c,
                          const std::vector<std::complex<double>>& z, const std::vector<std::complex<double>>& s);

}  // namespace cplslam
