// Writes any MeasurementGraph (a parsed file, a rawlog, a simulation) as a g2o
// file the core parser reads back to the same weights: EDGE_SE2 and LANDMARK2
// lines with the isotropic information that the core's reduction inverts
// (see pose_information / landmark_information in simulator.h).
#pragma once

#include <ostream>

#include "cplslam/measurement_graph.h"

namespace cplslam::replay {

void write_graph_g2o(std::ostream& out, const MeasurementGraph& graph);

}  // namespace cplslam::replay
