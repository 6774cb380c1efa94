#include "graph_writer.h"

#include <iomanip>
#include <limits>

#include "simulator.h"

namespace cplslam::replay {

void write_graph_g2o(std::ostream& out, const MeasurementGraph& graph) {
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (const PoseMeasurement& m : graph.pose_measurements()) {
    out << "EDGE_SE2 " << m.from << ' ' << m.to << ' ' << m.dx << ' ' << m.dy << ' ' << m.dtheta;
    for (double v : pose_information({m.kappa, m.tau, 0})) out << ' ' << v;
    out << '\n';
  }
  for (const LandmarkMeasurement& m : graph.landmark_measurements()) {
    out << "LANDMARK2 " << m.pose << ' ' << m.landmark << ' ' << m.dx << ' ' << m.dy;
    for (double v : landmark_information({0, 0, m.nu})) out << ' ' << v;
    out << '\n';
  }
}

}  // namespace cplslam::replay
