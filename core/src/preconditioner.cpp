#include "preconditioner.h"

#include <stdexcept>

namespace cplslam {
namespace {

// Relative regularization of the rotation diagonal: Q and Gamma~ are only
// semidefinite for noiseless data.
constexpr double kRegularization = 1e-9;

ComplexSparse lower_triangle(const ComplexSparse& full) {
  ComplexSparse lower = full.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  return lower;
}

}  // namespace

RotationBlockPreconditioner::RotationBlockPreconditioner(const ProblemMatrices& problem) {
  ComplexSparse q = problem.q;
  for (SpIndex k = 0; k < q.outerSize(); ++k) q.coeffRef(k, k) += kRegularization * problem.scale;
  if (!factor_.factorize(lower_triangle(q)))
    throw std::runtime_error("rotation-block preconditioner is not positive definite");
}

Eigen::MatrixXcd RotationBlockPreconditioner::apply(const Eigen::MatrixXcd& g) const {
  return factor_.solve(g);
}

AugmentedPreconditioner::AugmentedPreconditioner(const ProblemMatrices& problem)
    : num_beta_(problem.num_beta) {
  AugmentedMatrix augmented(problem);
  augmented.set_shift(Eigen::VectorXd::Constant(static_cast<Eigen::Index>(problem.num_poses),
                                                kRegularization * problem.scale));
  if (!factor_.factorize(augmented.lower()))
    throw std::runtime_error("augmented preconditioner is not positive definite");
}

Eigen::MatrixXcd AugmentedPreconditioner::apply(const Eigen::MatrixXcd& g) const {
  const Eigen::Index nb = static_cast<Eigen::Index>(num_beta_);
  Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(nb + g.rows(), g.cols());
  rhs.bottomRows(g.rows()) = g;
  return factor_.solve(rhs).bottomRows(g.rows());
}

std::unique_ptr<Preconditioner> make_preconditioner(const ProblemMatrices& problem,
                                                    PreconditionerKind kind) {
  if (kind == PreconditionerKind::kAuto)
    kind = problem.num_landmarks > 0 ? PreconditionerKind::kAugmented
                                     : PreconditionerKind::kRotationBlock;
  if (kind == PreconditionerKind::kAugmented) return std::make_unique<AugmentedPreconditioner>(problem);
  return std::make_unique<RotationBlockPreconditioner>(problem);
}

}  // namespace cplslam
