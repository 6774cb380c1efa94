#include "staircase.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "oblique_manifold.h"

namespace cplslam {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Number of leading columns that are not identically zero. Zero columns stay
// zero under RTR (their gradient, preconditioned steps and retraction vanish),
// so they are not carried through products.
Eigen::Index active_columns(const Eigen::MatrixXcd& y) {
  Eigen::Index r = y.cols();
  while (r > 1 && y.col(r - 1).isZero(0)) --r;
  return r;
}

// Escape from the saddle [Y 0] along [0 v]: a backtracking search on the step
// length until F decreases (the second-order decrease is |alpha|^2 lambda_min).
bool escape_saddle(const DataMatrix& m, const Eigen::MatrixXcd& y, double f, const Eigen::VectorXcd& v,
                   Eigen::MatrixXcd* y_out, Eigen::MatrixXcd* my_out) {
  const Eigen::Index n = y.rows(), r = y.cols();
  Eigen::MatrixXcd base = Eigen::MatrixXcd::Zero(n, r + 1);
  base.leftCols(r) = y;
  Eigen::MatrixXcd dir = Eigen::MatrixXcd::Zero(n, r + 1);
  dir.col(r) = v * std::sqrt(static_cast<double>(n));  // unit entries on average
  for (double alpha = 1.0; alpha > 1e-8; alpha /= 2) {
    Eigen::MatrixXcd cand = oblique::retract(base, alpha * dir);
    Eigen::MatrixXcd mc = m.apply(cand);
    if (oblique::inner(cand, mc) < f) {
      *y_out = std::move(cand);
      *my_out = std::move(mc);
      return true;
    }
  }
  return false;
}

}  // namespace

double certificate_eta(double relaxed_objective, std::size_t n, double problem_scale, double eta_rel) {
  return std::max(eta_rel * std::abs(relaxed_objective) / static_cast<double>(n),
                  certificate_eta_floor(problem_scale));
}

double certificate_eta_floor(double problem_scale) { return 1e-15 * problem_scale; }

StaircaseResult riemannian_staircase(const DataMatrix& m, const Preconditioner& precon,
                                     CertificateChecker& checker, const Eigen::MatrixXcd& y0,
                                     const StaircaseOptions& options) {
  StaircaseResult res;
  const std::size_t n = m.dimension();
  const int r0 = static_cast<int>(y0.cols());
  res.rank = r0;
  Eigen::MatrixXcd y = y0.leftCols(active_columns(y0));
  Eigen::MatrixXcd my = m.apply(y);
  TrustRegionOptions tr = options.trust_region;
  // Gradient tolerance relative to the size of the multipliers (~ F / n per row).
  const auto grad_tolerance = [&](double f) {
    // Floor: the round-off of MY - Lambda Y.
    return std::max(options.grad_tol_rel * std::abs(f) / std::sqrt(static_cast<double>(n)),
                    s_product_roundoff(m.problem().scale, n));
  };
  int refinements = 0;
  bool escaped = false;
  while (true) {
    auto t0 = std::chrono::steady_clock::now();
    tr.grad_tol = grad_tolerance(oblique::inner(y, my)) * std::pow(1e-2, refinements);
    TrustRegionResult opt = minimize_trust_region(m, precon, y, tr, &my);
    res.rtr_iterations += opt.iterations;
    res.tcg_iterations += opt.inner_iterations;
    y = std::move(opt.y);
    my = std::move(opt.my);
    res.time_optimize += seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    res.lambda = oblique::multipliers(y, my);
    res.relaxed_objective = res.lambda.sum();
    res.eta = certificate_eta(res.relaxed_objective, n, m.problem().scale, options.eta_rel);
    ++res.certificate_attempts;
    if (checker.is_positive_definite(res.lambda, res.eta)) {
      res.certified = true;
      res.time_certify += seconds_since(t0);
      break;
    }
    // The first failure after a converged run is most often Y not being
    // accurate enough for multipliers this precise: refine once before paying
    // for the Lanczos eigenpair (a saddle is still found after the refinement).
    // Only before the first escape: past a saddle, the eigenpair is the news.
    if (refinements == 0 && opt.converged && !escaped) {
      res.time_certify += seconds_since(t0);
      ++refinements;
      continue;
    }
    const MinEigenpair eig = checker.min_eigenpair(res.lambda, res.eta, tr.interrupted);
    res.time_certify += seconds_since(t0);
    res.lambda_min = eig.value;
    if (!eig.converged) break;
    // A barely negative eigenvalue means Y is not accurate enough yet: refine.
    if (eig.value > -100 * res.eta && refinements < 2 && opt.converged) {
      ++refinements;
      continue;
    }
    // Escaping into a column that is still zero stays at this level; otherwise
    // the rank is escalated.
    const bool escalate = y.cols() >= res.rank;
    if (escalate && res.rank >= options.max_rank) break;
    Eigen::MatrixXcd y_next, my_next;
    if (!escape_saddle(m, y, oblique::inner(y, my), eig.vector, &y_next, &my_next)) break;
    y = std::move(y_next);
    my = std::move(my_next);
    escaped = true;
    if (escalate) {
      ++res.rank;
      ++res.escalations;
    }
    refinements = 0;
  }
  if (res.certified) {
    res.lower_bound = std::max(0.0, res.relaxed_objective - static_cast<double>(n) * res.eta);
    // lambda_min(S) lies in (-eta, z^H S z / n] for any unit-modulus z; report
    // the Rayleigh quotient of the leading column direction as the estimate.
    const auto z = y.col(0);
    const auto mz = my.col(0);
    res.lambda_min = (z.dot(mz) - z.dot(res.lambda.asDiagonal() * z)).real() / z.squaredNorm();
  }
  // Padded back to the staircase level's rank.
  if (y.cols() == res.rank) {
    res.y = std::move(y);
    res.my = std::move(my);
    return res;
  }
  res.y = Eigen::MatrixXcd::Zero(y.rows(), res.rank);
  res.y.leftCols(y.cols()) = y;
  res.my = Eigen::MatrixXcd::Zero(y.rows(), res.rank);
  res.my.leftCols(y.cols()) = my;
  return res;
}

}  // namespace cplslam
