// Riemannian trust region (RTR) with truncated, preconditioned conjugate
// gradient (Steihaug-Toint) for min tr(Y^H M Y) over OB(r, n) — the local
// solver of each level of the Riemannian staircase (Section VI).
#pragma once

#include <Eigen/Core>
#include <functional>

#include "data_matrix.h"
#include "preconditioner.h"

namespace cplslam {

struct TrustRegionOptions {
  double grad_tol = 1e-6;       // stop when ||grad F(Y)|| <= grad_tol
  int max_iterations = 500;     // outer iterations
  int max_inner_iterations = 1000;
  int min_inner_iterations = 1;  // before the residual target may stop tCG
  double kappa = 0.1;           // tCG linear convergence target
  double theta = 1.0;           // tCG superlinear exponent (1: quadratic)
  double initial_radius = 0;    // 0: automatic
  // Asked before each inner iteration (one M product and one preconditioner
  // solve apart): once it returns true, SolveInterrupted is thrown
  // (solve_interruption.h). None: never.
  const std::function<bool()>* interrupted = nullptr;
};

struct TrustRegionResult {
  Eigen::MatrixXcd y;   // final iterate
  Eigen::MatrixXcd my;  // M y
  double f = 0;         // tr(y^H M y)
  double grad_norm = 0;
  int iterations = 0;
  int inner_iterations = 0;
  bool converged = false;
  double final_radius = 0;
};

// Minimizes from y0 (on the manifold). `my0` may be passed when known.
TrustRegionResult minimize_trust_region(const DataMatrix& m, const Preconditioner& precon,
                                        const Eigen::MatrixXcd& y0, const TrustRegionOptions& options,
                                        const Eigen::MatrixXcd* my0 = nullptr);

}  // namespace cplslam
