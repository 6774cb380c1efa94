// The complex oblique manifold OB(r, n) = {Y in C^{n x r} : ddiag(Y Y^H) = I}
// (Appendix D): each row of Y is a unit vector of C^r. Real inner product
// <A, B> = Re tr(A^H B) throughout.
#pragma once

#include <Eigen/Core>

namespace cplslam::oblique {

// Re <A, B> = Re tr(A^H B).
inline double inner(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b) {
  return (a.conjugate().cwiseProduct(b)).sum().real();
}
inline double norm(const Eigen::MatrixXcd& a) { return a.norm(); }

// Re ddiag(U Y^H) as a vector: the real part of each row's inner product.
inline Eigen::VectorXd row_inner(const Eigen::MatrixXcd& u, const Eigen::MatrixXcd& y) {
  return (u.cwiseProduct(y.conjugate())).rowwise().sum().real();
}

// proj_Y U = U - Re ddiag(U Y^H) Y: orthogonal projection onto T_Y OB(r, n).
inline Eigen::MatrixXcd project(const Eigen::MatrixXcd& y, const Eigen::MatrixXcd& u) {
  return u - row_inner(u, y).asDiagonal() * y;
}

// Retraction: normalize each row of Y + U.
inline Eigen::MatrixXcd retract(const Eigen::MatrixXcd& y, const Eigen::MatrixXcd& u) {
  Eigen::MatrixXcd out = y + u;
  out.rowwise().normalize();
  return out;
}

// Lagrange multipliers lambda = Re ddiag(M Y Y^H) given MY (Lemma 1).
inline Eigen::VectorXd multipliers(const Eigen::MatrixXcd& y, const Eigen::MatrixXcd& my) {
  return row_inner(my, y);
}

// Riemannian gradient of F(Y) = tr(Y^H M Y): 2 (MY - diag(lambda) Y).
inline Eigen::MatrixXcd gradient(const Eigen::MatrixXcd& y, const Eigen::MatrixXcd& my,
                                 const Eigen::VectorXd& lambda) {
  return 2.0 * (my - lambda.asDiagonal() * y);
}

// Riemannian Hessian along a tangent vector V: 2 proj_Y(M V - diag(lambda) V),
// given MV (the derivative of diag(lambda) Y is normal and projects away).
inline Eigen::MatrixXcd hessian(const Eigen::MatrixXcd& y, const Eigen::MatrixXcd& mv,
                                const Eigen::MatrixXcd& v, const Eigen::VectorXd& lambda) {
  return 2.0 * project(y, mv - lambda.asDiagonal() * v);
}

}  // namespace cplslam::oblique
