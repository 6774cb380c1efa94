// Preconditioners for the truncated CG inside the trust region (Appendix C).
// Both approximate M^-1; the caller projects the result onto the tangent space.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "augmented_system.h"
#include "problem_matrices.h"
#include "sparse_cholesky.h"

namespace cplslam {

// The definite shift delta of the rotation block: Q and Gamma~ are only
// semidefinite for noiseless data.
double preconditioner_regularization(const ProblemMatrices& problem);

class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  // Approximates M^-1 G, column by column.
  virtual Eigen::MatrixXcd apply(const Eigen::MatrixXcd& g) const = 0;
  // True if the rotation block carries a certified solve's shift eta - lambda
  // (see AugmentedPreconditioner) rather than delta.
  virtual bool shifted() const { return false; }
};

// Pose graphs: (L(G~z) + Sigma~z + delta I)^-1, the rotation block of Gamma~
// (Appendix C's "immediate choice"; n x n, cheap to factor).
class RotationBlockPreconditioner : public Preconditioner {
 public:
  explicit RotationBlockPreconditioner(const ProblemMatrices& problem);
  Eigen::MatrixXcd apply(const Eigen::MatrixXcd& g) const override;

 private:
  SparseCholesky<std::complex<double>> factor_;
};

// Graphs with landmarks: solve Gamma~ [a'; a] = [0; b] (Eqs. 42-43), which
// gives a = M^-1 b exactly, through the sparse factorization of the augmented
// matrix (a small delta on the rotation diagonal keeps it definite). The
// factorization is shared with the certificate (AugmentedSystem) and redone
// here when the certificate has used it in between.
//
// With `leading_shift` (eta - lambda of a certified solve of the graph's first
// poses: incremental solving), those poses' rotation rows are shifted by it
// instead of delta, so that the Schur complement is that solve's S + eta I
// plus the measurements added since: a model of the trust region's Hessian
// near the previous optimum (measured on M3500's stream: 2.2 instead of 2.4
// trust-region iterations per update, -13% time). It is positive definite
// (S + eta I > 0 was proved, the new terms are PSD); should round-off say
// otherwise, delta is used.
class AugmentedPreconditioner : public Preconditioner {
 public:
  AugmentedPreconditioner(const ProblemMatrices& problem, AugmentedSystem& system,
                          const Eigen::VectorXd* leading_shift = nullptr);
  Eigen::MatrixXcd apply(const Eigen::MatrixXcd& g) const override;
  bool shifted() const override { return shifted_; }

 private:
  void refactor() const;
  AugmentedSystem& system_;
  Eigen::VectorXd shift_;
  bool shifted_ = false;  // the leading shift was definite and is in use
};

enum class PreconditionerKind { kAuto, kRotationBlock, kAugmented };
// `system` is needed for the augmented kind (kAuto picks it with landmarks),
// which alone uses `leading_shift`.
std::unique_ptr<Preconditioner> make_preconditioner(const ProblemMatrices& problem,
                                                    PreconditionerKind kind,
                                                    AugmentedSystem* system,
                                                    const Eigen::VectorXd* leading_shift = nullptr);

}  // namespace cplslam
