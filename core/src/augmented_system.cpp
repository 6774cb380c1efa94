#include "augmented_system.h"

namespace cplslam {

AugmentedSystem::AugmentedSystem(const ProblemMatrices& problem)
    : num_beta_(problem.num_beta), num_poses_(problem.num_poses), matrix_(problem) {
  factor_.analyze(matrix_.lower());
}

bool AugmentedSystem::factorize(const Eigen::VectorXd& d, const void* owner) {
  matrix_.set_shift(d);
  ++factorizations_;
  owner_ = owner;
  ok_ = factor_.factorize(matrix_.lower());
  return ok_;
}

Eigen::MatrixXcd AugmentedSystem::solve_rotation_block(const Eigen::MatrixXcd& b) const {
  const Eigen::Index nb = static_cast<Eigen::Index>(num_beta_);
  Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(nb + b.rows(), b.cols());
  rhs.bottomRows(b.rows()) = b;
  return factor_.solve(rhs).bottomRows(b.rows());
}

}  // namespace cplslam
