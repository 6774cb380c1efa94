// Lemma 2 of the paper at the staircase's optimum: see cplslam/relaxation_exactness.h.
#include "cplslam/relaxation_exactness.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>

#include "cplslam/errors.h"
#include "augmented_system.h"
#include "certificate.h"
#include "data_matrix.h"
#include "exactness_judgement.h"
#include "oblique_manifold.h"
#include "solve_pipeline.h"
#include "staircase.h"

namespace cplslam {
namespace {

constexpr Eigen::Index kEigenvaluesShown = 8;
// Eigenvalues of S up to this many eta count as zero (the staircase stops at
// a gradient tolerance, not at an exact optimum) ...
constexpr double kNullEtas = 100;
// ... if the next one is this many times larger than all of them.
constexpr double kMinNullGap = 100;
// W -> diag(U W U^H) counts as injective from this sigma_min / sigma_max on.
constexpr double kMinUniquenessConditioning = 1e-6;

template <typename... Values>
std::string format(const char* pattern, Values... values) {
  const int size = std::snprintf(nullptr, 0, pattern, values...);
  std::string out(static_cast<std::size_t>(std::max(size, 0)), '\0');
  std::snprintf(out.data(), out.size() + 1, pattern, values...);
  return out;
}

// The real linear map W -> diag(U W U^H) on Hermitian W, in k^2 real
// parameters: W_aa, then Re and Im of W_ab for a < b.
Eigen::MatrixXd diagonal_map(const Eigen::MatrixXcd& u) {
  const Eigen::Index n = u.rows(), k = u.cols();
  Eigen::MatrixXd a(n, k * k);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Index c = 0;
    for (Eigen::Index p = 0; p < k; ++p)
      for (Eigen::Index q = p; q < k; ++q) {
        const std::complex<double> t = u(i, p) * std::conj(u(i, q));
        if (p == q) {
          a(i, c++) = t.real();
        } else {  // W_pq u_ip conj(u_iq) + its conjugate
          a(i, c++) = 2 * t.real();
          a(i, c++) = -2 * t.imag();
        }
      }
  }
  return a;
}

Eigen::MatrixXcd hermitian_from(const Eigen::VectorXd& w, Eigen::Index k) {
  Eigen::MatrixXcd h(k, k);
  Eigen::Index c = 0;
  for (Eigen::Index p = 0; p < k; ++p)
    for (Eigen::Index q = p; q < k; ++q) {
      if (p == q) {
        h(p, p) = w(c++);
      } else {
        h(p, q) = std::complex<double>(w(c), w(c + 1));
        h(q, p) = std::conj(h(p, q));
        c += 2;
      }
    }
  return h;
}

// Fills `report`'s evidence at the staircase's final Y, as far as it goes.
// Returns why it stopped short of a unique, positive semidefinite W, or ""
// when it did not.
std::string examine(const Eigen::MatrixXcd& y, const ProblemMatrices& problem, double eta,
                    const std::function<bool()>& interrupted, const Eigen::MatrixXcd* start,
                    Eigen::MatrixXcd* basis, ExactnessReport* report) {
  const Eigen::Index n = y.rows();
  const DataMatrix data(problem);
  AugmentedSystem system(problem);
  CertificateChecker checker(problem, system);
  const Eigen::VectorXd lambda = oblique::multipliers(y, data.apply(y));  // Re ddiag(M Y Y^H)
  // The unit of S's eigenvalues: tr(Lambda) / n, or eta where that is larger
  // (F ~ 0, a tree: tr(Lambda) is round-off of either sign, eta its floor).
  const double unit = std::max(std::abs(lambda.sum()) / static_cast<double>(n), eta);
  const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXcd>(y).singularValues();
  report->y_singular_values.assign(sigma.data(), sigma.data() + sigma.size());
  if (!checker.is_positive_definite(lambda, eta)) {
    const MinEigenpair eig = checker.min_eigenpair(lambda, eta);
    if (eig.converged) report->s_eigenvalues.push_back(eig.value / unit);
    return format("S has an eigenvalue of %.3g (units of tr(Lambda)/n or eta), below -eta: (SDP) is not solved",
                  eig.value / unit);
  }
  SmallestEigenpairs spectrum = checker.smallest_eigenpairs(data, lambda, eta, kEigenvaluesShown, interrupted, start);
  report->s_iterations = spectrum.iterations;
  if (basis != nullptr && spectrum.converged) *basis = spectrum.basis;  // (vectors() are its columns: copied)
  if (spectrum.interrupted) {
    report->interrupted = true;
    return format("interrupted after %d iterations of the smallest eigenvalues of S", spectrum.iterations);
  }
  if (!spectrum.converged)
    return format("the smallest eigenvalues of S did not converge in %d iterations", spectrum.iterations);
  const Eigen::VectorXd ev = spectrum.values / unit;
  report->s_eigenvalues.assign(ev.data(), ev.data() + ev.size());
  eta /= unit;

  Eigen::Index k = 0;
  while (k < ev.size() && ev(k) <= kNullEtas * eta) ++k;
  double largest_null = eta;
  for (Eigen::Index i = 0; i < k; ++i) largest_null = std::max(largest_null, std::abs(ev(i)));
  report->null_dimension = static_cast<int>(k);
  if (k == ev.size())
    return format("null(S) has more than %d dimensions", static_cast<int>(ev.size() - 1));
  report->null_gap = ev(k) / largest_null;
  if (k == 0 || report->null_gap < kMinNullGap)
    return format("null(S) is not separated from the rest of the spectrum (gap %.3g)", report->null_gap);

  const Eigen::MatrixXcd u = spectrum.vectors().leftCols(k);
  const Eigen::MatrixXd a = diagonal_map(u);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  report->uniqueness_conditioning = sv(sv.size() - 1) / sv(0);
  if (report->uniqueness_conditioning < kMinUniquenessConditioning)
    return format("the optimum of (SDP) is not unique (conditioning %.3g): one of rank one may exist",
                  report->uniqueness_conditioning);

  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(n);
  const Eigen::VectorXd w = svd.solve(ones);
  const Eigen::MatrixXcd optimum = hermitian_from(w, k);
  const Eigen::MatrixXcd yu = u.adjoint() * y;
  report->distance_to_optimum = (optimum - yu * yu.adjoint()).norm() / optimum.norm();
  const Eigen::VectorXd wev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(optimum).eigenvalues().reverse();
  report->optimum_eigenvalues.assign(wev.data(), wev.data() + wev.size());
  // How far W is from the exact null space's: its residual through the
  // smallest singular value, and at least round-off of its trace, n.
  const double error = std::max((a * w - ones).norm() / sv(sv.size() - 1), 1e-12 * static_cast<double>(n));
  for (Eigen::Index i = 0; i < wev.size(); ++i)
    if (wev(i) > 10 * error) ++report->optimum_rank;
  if (wev(wev.size() - 1) < -10 * error)
    return format("the optimum's W has an eigenvalue of %.3g: not positive semidefinite", wev(wev.size() - 1));
  return "";
}

}  // namespace

const char* to_string(Exactness e) {
  switch (e) {
    case Exactness::kExact: return "exact";
    case Exactness::kNotExact: return "not exact";
    case Exactness::kUndecided: return "undecided";
  }
  return "?";
}

ExactnessReport check_relaxation_exactness(const MeasurementGraph& graph, const SolverOptions& options) {
  check_options(options);
  SolveInternals internals;
  Solution solution = solve_from(graph, options, SolveHints{}, &internals);
  return judge_relaxation_exactness(std::move(solution), internals.y, *internals.problem);
}

ExactnessReport judge_relaxation_exactness(Solution solution, const Eigen::MatrixXcd& y,
                                           const ProblemMatrices& problem,
                                           const std::function<bool()>& interrupted,
                                           const Eigen::MatrixXcd* start, Eigen::MatrixXcd* basis) {
  ExactnessReport report;
  report.solution = std::move(solution);
  const Certificate& c = report.solution.certificate;
  const std::string stopped = examine(y, problem, c.eta, interrupted, start, basis, &report);

  if (report.interrupted) {
    report.reason = stopped;  // undecided, whether certified or not
  } else if (c.certified) {
    report.verdict = Exactness::kExact;
    report.reason = format("certified: the rounded solution is within a relative gap of %.2g of the bound",
                           c.relative_gap);
    if (report.optimum_rank >= 2)  // (M3500c's first 1912 poses: W's eigenvalues 1909 and 2.8)
      report.reason += format("; the optimum of (SDP) has rank %d, so exact only to within that gap",
                              report.optimum_rank);
  } else if (!stopped.empty()) {
    report.reason = stopped;  // undecided
  } else if (report.optimum_rank >= 2) {
    report.verdict = Exactness::kNotExact;
    report.reason = format("the optimum of (SDP) is unique and has rank %d (its second eigenvalue %.3g of n)",
                           report.optimum_rank, report.optimum_eigenvalues[1] / static_cast<double>(y.rows()));
  } else {
    report.verdict = Exactness::kExact;
    // F - bound = (F - tr(Lambda)) + n eta. Where n eta makes up most of it,
    // the certificate's resolution is what stopped it, not the staircase.
    const double n = static_cast<double>(y.rows());
    const double n_eta = n * c.eta, slack = c.objective - c.lower_bound;
    const bool eta_at_floor = c.eta <= (1 + 1e-9) * certificate_eta_floor(problem.scale);
    if (n_eta >= 0.5 * slack) {
      report.reason = format("the optimum of (SDP) is unique and of rank one, but n eta (%.3g of F) is %.0f%% of "
                             "F - bound: %s",
                             n_eta / c.objective, 100 * std::min(1.0, n_eta / slack),
                             eta_at_floor ? "eta is at its floor (1e-15 of the heaviest weight), so F is too small "
                                            "next to the weights to be certified in double precision"
                                          : "eta_rel is too large for the gap asked");
    } else {
      report.reason = "the optimum of (SDP) is unique and of rank one: rounding should reach it (the staircase "
                      "stopped short of it)";
    }
  }
  return report;
}

}  // namespace cplslam
