// Algorithm 1 of the paper: the Riemannian staircase, with the certificate of
// Lemma 3 deciding each step. At rank r, RTR finds a second-order critical Y of
// (r-SDP); if S + eta I > 0 the bound is proved and we stop; otherwise the
// minimum eigenvector v of S (lambda_min < -eta) is a direction of negative
// curvature at [Y 0] in OB(r+1, n), and we escape the saddle along [0 v].
#pragma once

#include <Eigen/Core>

#include "certificate.h"
#include "data_matrix.h"
#include "preconditioner.h"
#include "trust_region.h"

namespace cplslam {

struct StaircaseOptions {
  int max_rank = 10;
  double eta_rel = 1e-6;  // eta = eta_rel * tr(Lambda) / n (+ tiny floor)
  double grad_tol_rel = 1e-4;
  TrustRegionOptions trust_region;
};

struct StaircaseResult {
  Eigen::MatrixXcd y;        // final iterate, n x rank
  Eigen::MatrixXcd my;       // M y
  Eigen::VectorXd lambda;    // Re ddiag(M y y^H)
  double relaxed_objective = 0;  // tr(Lambda)
  double eta = 0;
  bool certified = false;    // S + eta I > 0 was proved
  // What is proved about (SDP)'s optimum, so about F: tr(Lambda) - n eta
  // where S + eta I > 0 was proved (Lemma 2's dual feasibility, shifted),
  // else only 0 (M >= 0: F is a sum of squares). A staircase stopped without
  // that proof (at its maximum rank, or a failed escape) may sit at a saddle
  // whose tr(Lambda) lies above the optimum.
  double lower_bound = 0;
  double lambda_min = 0;     // lambda_min(S) estimate (upper bound when certified)
  int rank = 0;
  int escalations = 0;
  int rtr_iterations = 0;
  int tcg_iterations = 0;
  int certificate_attempts = 0;  // S + eta I > 0 tried (one per pass)
  double time_optimize = 0, time_certify = 0;
};

// eta used for a certificate at a given relaxed objective (documented in
// StaircaseOptions): eta_rel * tr(Lambda) / n, at least certificate_eta_floor.
double certificate_eta(double relaxed_objective, std::size_t n, double problem_scale, double eta_rel);

// The least eta, 1e-15 * scale(Gamma~): below it the positive definiteness
// test of S + eta I would rest on round-off.
double certificate_eta_floor(double problem_scale);

// Runs the staircase from y0 in OB(r0, n) (zero columns allowed).
StaircaseResult riemannian_staircase(const DataMatrix& m, const Preconditioner& precon,
                                     CertificateChecker& checker, const Eigen::MatrixXcd& y0,
                                     const StaircaseOptions& options);

}  // namespace cplslam
