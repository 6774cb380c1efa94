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

double preconditioner_regularization(const ProblemMatrices& problem) { return kRegularization * problem.scale; }

RotationBlockPreconditioner::RotationBlockPreconditioner(const ProblemMatrices& problem) {
  ComplexSparse q = problem.q.selfadjointView<Eigen::Upper>();
  for (SpIndex k = 0; k < q.outerSize(); ++k) q.coeffRef(k, k) += kRegularization * problem.scale;
  if (!factor_.factorize(lower_triangle(q)))
    throw std::runtime_error("rotation-block preconditioner is not positive definite");
}

Eigen::MatrixXcd RotationBlockPreconditioner::apply(const Eigen::MatrixXcd& g) const {
  return factor_.solve(g);
}

AugmentedPreconditioner::AugmentedPreconditioner(const ProblemMatrices& problem, AugmentedSystem& system,
                                                 const Eigen::VectorXd* leading_shift)
    : system_(system),
      shift_(Eigen::VectorXd::Constant(static_cast<Eigen::Index>(problem.num_poses),
                                       preconditioner_regularization(problem))) {
  if (leading_shift != nullptr && leading_shift->size() <= shift_.size()) {
    Eigen::VectorXd shifted = shift_;
    shifted.head(leading_shift->size()) = *leading_shift;
    if (system_.factorize(shifted, this)) {
      shift_ = std::move(shifted);
      shifted_ = true;
      return;
    }
  }
  refactor();
}

void AugmentedPreconditioner::refactor() const {
  if (!system_.factorize(shift_, this))
    throw std::runtime_error("augmented preconditioner is not positive definite");
}

Eigen::MatrixXcd AugmentedPreconditioner::apply(const Eigen::MatrixXcd& g) const {
  if (!system_.owned_by(this)) refactor();
  return system_.solve_rotation_block(g);
}

std::unique_ptr<Preconditioner> make_preconditioner(const ProblemMatrices& problem,
                                                    PreconditionerKind kind,
                                                    AugmentedSystem* system,
                                                    const Eigen::VectorXd* leading_shift) {
  if (kind == PreconditionerKind::kAuto)
    kind = problem.num_landmarks > 0 ? PreconditionerKind::kAugmented
                                     : PreconditionerKind::kRotationBlock;
  if (kind == PreconditionerKind::kAugmented) {
    if (system == nullptr) throw std::invalid_argument("augmented preconditioner needs an AugmentedSystem");
    return std::make_unique<AugmentedPreconditioner>(problem, *system, leading_shift);
  }
  return std::make_unique<RotationBlockPreconditioner>(problem);
}

}  // namespace cplslam
