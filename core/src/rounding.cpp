#include "rounding.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace cplslam {

Eigen::VectorXcd round_solution(const Eigen::MatrixXcd& y) {
  // Leading right singular vector v of Y from the small r x r matrix Y^H Y;
  // Y v is then the leading left singular vector (scaled).
  const Eigen::MatrixXcd gram = y.adjoint() * y;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> eig(gram);
  const Eigen::VectorXcd v = eig.eigenvectors().col(gram.cols() - 1);
  Eigen::VectorXcd z = y * v;
  for (Eigen::Index k = 0; k < z.size(); ++k) {
    // |z_k| without hypot's overflow guard: entries of Y v are at most ||v|| = 1.
    const double a = std::sqrt(std::norm(z(k)));
    z(k) = a > 0 ? z(k) / a : std::complex<double>(1.0);
  }
  // Global phase: F is invariant under z -> z e^{i phi}; fix heading 0 at pose 0.
  const std::complex<double> phase = std::conj(z(0));
  z *= phase;
  return z;
}

}  // namespace cplslam
