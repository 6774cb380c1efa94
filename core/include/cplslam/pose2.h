// Planar poses and points in the complex representation of Section III:
// a pose is rho = (c, z) with c = x + i y and z = exp(i theta), |z| = 1.
#pragma once

#include <cmath>
#include <complex>

namespace cplslam {

using Complex = std::complex<double>;

struct Point2 {
  double x = 0, y = 0;
};

struct Pose2 {
  double x = 0, y = 0, theta = 0;

  Complex c() const { return {x, y}; }
  Complex z() const { return std::polar(1.0, theta); }
  static Pose2 from_complex(Complex c, Complex z) { return {c.real(), c.imag(), std::arg(z)}; }

  // Group product of Eq. (7): rho (.) rho' = (z c' + c, z z').
  Pose2 compose(const Pose2& other) const {
    return from_complex(z() * other.c() + c(), z() * other.z());
  }
  // Inverse of Eq. (8): rho^-1 = (-conj(z) c, conj(z)).
  Pose2 inverse() const { return from_complex(-std::conj(z()) * c(), std::conj(z())); }
  // Transforms a point in this pose's frame to the world: s' = z s + c.
  Point2 transform(const Point2& p) const {
    const Complex s = z() * Complex(p.x, p.y) + c();
    return {s.real(), s.imag()};
  }
};

}  // namespace cplslam
