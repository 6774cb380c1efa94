#include "trust_region.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "oblique_manifold.h"
#include "solve_interruption.h"

namespace cplslam {
namespace {

struct InnerResult {
  Eigen::MatrixXcd eta;   // step
  Eigen::MatrixXcd heta;  // Hess[eta]
  int iterations = 0;
  bool hit_boundary = false;
};

// Largest t >= 0 with ||eta + t delta|| = radius.
double step_to_boundary(double e_e, double e_d, double d_d, double radius) {
  return (-e_d + std::sqrt(e_d * e_d + d_d * (radius * radius - e_e))) / d_d;
}

// Truncated preconditioned CG on the model m(eta) = <g, eta> + 1/2 <eta, H eta>
// inside the Euclidean ball of the given radius (Steihaug-Toint).
InnerResult truncated_cg(const DataMatrix& m, const Preconditioner& precon, const Eigen::MatrixXcd& y,
                         const Eigen::VectorXd& lambda, const Eigen::MatrixXcd& grad, double radius,
                         const TrustRegionOptions& opt) {
  using namespace oblique;
  InnerResult out;
  out.eta = Eigen::MatrixXcd::Zero(y.rows(), y.cols());
  out.heta = out.eta;
  Eigen::MatrixXcd r = grad;
  const double r0 = norm(r);
  // Superlinear target r0 min(r0^theta, kappa), but no tighter than half the
  // outer tolerance: the gradient after the step is about the CG residual, so
  // solving the model beyond that polishes digits nobody asked for (measured:
  // -19% inner iterations streaming intel, same outer iterations).
  const double target = std::max(r0 * std::min(std::pow(r0, opt.theta), opt.kappa), 0.5 * opt.grad_tol);
  Eigen::MatrixXcd z = project(y, precon.apply(r));
  double z_r = inner(z, r);
  Eigen::MatrixXcd delta = -z;
  double e_e = 0, e_d = 0, d_d = inner(delta, delta);

  for (int j = 0; j < opt.max_inner_iterations; ++j) {
    stop_if_interrupted(opt.interrupted);
    const Eigen::MatrixXcd hdelta = hessian(y, m.apply(delta), delta, lambda);
    const double d_hd = inner(delta, hdelta);
    const double alpha = z_r / d_hd;
    const double e_e_new = e_e + 2 * alpha * e_d + alpha * alpha * d_d;
    out.iterations = j + 1;
    if (d_hd <= 0 || e_e_new >= radius * radius) {
      // Negative curvature or leaving the region: go to the boundary.
      const double t = step_to_boundary(e_e, e_d, d_d, radius);
      out.eta += t * delta;
      out.heta += t * hdelta;
      out.hit_boundary = true;
      return out;
    }
    out.eta += alpha * delta;
    out.heta += alpha * hdelta;
    e_e = e_e_new;
    r += alpha * hdelta;
    r = project(y, r);  // stay tangent despite round-off
    if (norm(r) <= target && out.iterations >= opt.min_inner_iterations) return out;
    z = project(y, precon.apply(r));
    const double z_r_old = z_r;
    z_r = inner(z, r);
    const double beta = z_r / z_r_old;
    delta = -z + beta * delta;
    e_d = inner(out.eta, delta);
    d_d = inner(delta, delta);
  }
  return out;
}

}  // namespace

TrustRegionResult minimize_trust_region(const DataMatrix& m, const Preconditioner& precon,
                                        const Eigen::MatrixXcd& y0, const TrustRegionOptions& opt,
                                        const Eigen::MatrixXcd* my0) {
  using namespace oblique;
  TrustRegionResult res;
  res.y = y0;
  res.my = my0 != nullptr ? *my0 : m.apply(y0);
  res.f = inner(res.y, res.my);
  const double max_radius = M_PI * std::sqrt(static_cast<double>(y0.rows()));
  double radius = opt.initial_radius > 0 ? opt.initial_radius : max_radius / 8;

  Eigen::VectorXd lambda = multipliers(res.y, res.my);
  Eigen::MatrixXcd grad = gradient(res.y, res.my, lambda);
  res.grad_norm = norm(grad);
  int rejected_in_a_row = 0;
  while (res.iterations < opt.max_iterations) {
    stop_if_interrupted(opt.interrupted);
    if (res.grad_norm <= opt.grad_tol) {
      res.converged = true;
      break;
    }
    ++res.iterations;
    InnerResult step = truncated_cg(m, precon, res.y, lambda, grad, radius, opt);
    res.inner_iterations += step.iterations;

    const Eigen::MatrixXcd y_new = retract(res.y, step.eta);
    const Eigen::MatrixXcd my_new = m.apply(y_new);
    // Exact decrease without cancellation: F(Y+) - F(Y) = <Y+ - Y, M (Y+ + Y)>.
    const double actual = -inner(y_new - res.y, my_new + res.my);
    const double model = -(inner(grad, step.eta) + 0.5 * inner(step.eta, step.heta));
    const double reg = 1e3 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(res.f));
    const double rho = (actual + reg) / (model + reg);

    if (rho < 0.25) {
      radius /= 4;
    } else if (rho > 0.75 && step.hit_boundary) {
      radius = std::min(2 * radius, max_radius);
    }
    if (rho > 0.1 && model > 0) {
      res.y = y_new;
      res.my = my_new;
      res.f -= actual;
      lambda = multipliers(res.y, res.my);
      grad = gradient(res.y, res.my, lambda);
      res.grad_norm = norm(grad);
      rejected_in_a_row = 0;
    } else if (++rejected_in_a_row > 40 || radius < 1e-14 * max_radius) {
      break;  // the model can no longer predict any decrease: numerical floor
    }
  }
  res.f = inner(res.y, res.my);
  res.final_radius = radius;
  return res;
}

}  // namespace cplslam
