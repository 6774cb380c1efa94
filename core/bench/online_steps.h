// The order in which the timeX benchmarks stream a graph: by first appearance
// (the graph's compact pose indices), step k carrying the measurements whose
// newest pose is k (replay/online_order.h is the replayer's, by pose id).
#pragma once

#include <algorithm>
#include <vector>

#include "cplslam/measurement_graph.h"

namespace cplslam::bench {

struct OnlineStep {
  std::vector<const PoseMeasurement*> poses;
  std::vector<const LandmarkMeasurement*> landmarks;
};

// Points into `g`, which must outlive the steps.
inline std::vector<OnlineStep> online_steps(const MeasurementGraph& g) {
  std::vector<OnlineStep> steps(g.num_poses());
  for (const auto& m : g.pose_measurements())
    steps[std::max(*g.pose_index(m.from), *g.pose_index(m.to))].poses.push_back(&m);
  for (const auto& m : g.landmark_measurements()) steps[*g.pose_index(m.pose)].landmarks.push_back(&m);
  return steps;
}

}  // namespace cplslam::bench
