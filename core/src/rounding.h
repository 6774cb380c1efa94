// Algorithm 2 (rounding) and the closed-form recovery of Eq. (13).
#pragma once

#include <Eigen/Core>

namespace cplslam {

// The left singular vector of Y for its largest singular value, each entry
// normalized to the unit circle, then rotated so that z_0 = 1 (gauge).
Eigen::VectorXcd round_solution(const Eigen::MatrixXcd& y);

}  // namespace cplslam
