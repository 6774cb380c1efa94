// Writing solutions: g2o vertices (VERTEX_SE2 / VERTEX_XY, the input's ids)
// and TUM trajectories (timestamp = pose id) for evo.
#pragma once

#include <ostream>
#include <string>

#include "cplslam/relaxation_exactness.h"
#include "cplslam/solver.h"

namespace cplslam {

void write_g2o_vertices(std::ostream& out, const Solution& solution);
void write_tum_trajectory(std::ostream& out, const Solution& solution);
// JSON object with the certificate, sizes, iterations and times; with
// `exactness`, also an "exactness" object (the report's fields, and the
// check's seconds).
void write_json_summary(std::ostream& out, const MeasurementGraph& graph, const Solution& solution,
                        double time_parse, double time_total, const ExactnessReport* exactness = nullptr,
                        double time_exactness = 0);

}  // namespace cplslam
