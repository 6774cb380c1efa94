// Preconditioners for the truncated CG inside the trust region (Appendix C).
// Both approximate M^-1; the caller projects the result onto the tangent space.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "problem_matrices.h"
#include "sparse_cholesky.h"

namespace cplslam {

class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  // Approximates M^-1 G, column by column.
  virtual Eigen::MatrixXcd apply(const Eigen::MatrixXcd& g) const = 0;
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
// gives a = M^-1 b exactly, through one sparse factorization of the augmented
// matrix (a small delta on the rotation diagonal keeps it definite).
class AugmentedPreconditioner : public Preconditioner {
 public:
  explicit AugmentedPreconditioner(const ProblemMatrices& problem);
  Eigen::MatrixXcd apply(const Eigen::MatrixXcd& g) const override;

 private:
  std::size_t num_beta_;
  SparseCholesky<std::complex<double>> factor_;
};

enum class PreconditionerKind { kAuto, kRotationBlock, kAugmented };
std::unique_ptr<Preconditioner> make_preconditioner(const ProblemMatrices& problem,
                                                    PreconditionerKind kind);

}  // namespace cplslam
