// Initial rotations z0 in C_1^n for the staircase.
#pragma once

#include <Eigen/Core>

#include "cplslam/measurement_graph.h"
#include "problem_matrices.h"

namespace cplslam {

// Chordal initialization: minimize sum kappa |z_j - z_i z~_ij|^2 = z^H L(G~z) z
// over z in C^n with the first pose of every rotation component fixed to 1,
// then project each z_i onto the unit circle.
Eigen::VectorXcd chordal_initialization(const MeasurementGraph& graph);

// Odometry initialization: compose relative rotations along a breadth-first
// spanning tree of the pose-pose graph from each component's first pose.
Eigen::VectorXcd odometry_initialization(const MeasurementGraph& graph);

}  // namespace cplslam
