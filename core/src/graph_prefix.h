// The sizes of the graph a kept record (assembled matrices, a certified
// factorization) was made for. A MeasurementGraph only grows: compact pose and
// landmark indices are given in order of appearance and measurements are
// appended, so a record whose sizes a graph covers was made for a prefix of it.
#pragma once

#include <cstddef>

#include "cplslam/measurement_graph.h"

namespace cplslam {

struct GraphPrefix {
  std::size_t num_poses = 0;      // n
  std::size_t num_landmarks = 0;  // n'
  // The graph's measurements included: the first so many of each kind.
  std::size_t num_pose_measurements = 0, num_landmark_measurements = 0;

  static GraphPrefix of(const MeasurementGraph& graph) {
    return {graph.num_poses(), graph.num_landmarks(), graph.pose_measurements().size(),
            graph.landmark_measurements().size()};
  }
  // Poses + landmarks + measurements: what the incremental solver measures
  // fill per (IncrementalSolver's re-ordering rule).
  std::size_t entries() const { return num_poses + num_landmarks + num_pose_measurements + num_landmark_measurements; }
  // Whether this is a non-empty prefix of `graph`, as far as sizes tell.
  bool is_prefix_of(const MeasurementGraph& graph) const {
    return num_poses >= 1 && num_poses <= graph.num_poses() && num_landmarks <= graph.num_landmarks() &&
           num_pose_measurements <= graph.pose_measurements().size() &&
           num_landmark_measurements <= graph.landmark_measurements().size();
  }
};

}  // namespace cplslam
