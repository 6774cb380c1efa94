// The solver's pieces against their definitions: manifold geometry, the
// implicit data matrix, the certificate, the staircase and the full solve.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include <Eigen/Dense>

#include "certificate.h"
#include "cplslam/errors.h"
#include "cplslam/incremental_solver.h"
#include "cplslam/solver.h"
#include "data_matrix.h"
#include "oblique_manifold.h"
#include "preconditioner.h"
#include "problem_matrices.h"
#include "rounding.h"
#include "second_thread.h"
#include "solve_interruption.h"
#include "solve_pipeline.h"
#include "staircase.h"
#include "test_graphs.h"
#include "trust_region.h"

namespace cplslam {
namespace {

using testing::square_loops;

Eigen::MatrixXcd random_point(Eigen::Index n, Eigen::Index r, unsigned seed) {
  std::srand(seed);
  Eigen::MatrixXcd y = Eigen::MatrixXcd::Random(n, r);
  y.rowwise().normalize();
  return y;
}

double f_of(const DataMatrix& m, const Eigen::MatrixXcd& y) { return oblique::inner(y, m.apply(y)); }

TEST(ObliqueManifold, RetractionStaysOnManifoldAndProjectionIsTangent) {
  const Eigen::MatrixXcd y = random_point(30, 3, 1);
  const Eigen::MatrixXcd u = 5.0 * Eigen::MatrixXcd::Random(30, 3);
  const Eigen::MatrixXcd r = oblique::retract(y, u);
  for (Eigen::Index i = 0; i < r.rows(); ++i) EXPECT_NEAR(r.row(i).norm(), 1.0, 1e-14);
  const Eigen::MatrixXcd t = oblique::project(y, u);
  EXPECT_LT(oblique::row_inner(t, y).cwiseAbs().maxCoeff(), 1e-13);
  // Projecting twice changes nothing.
  EXPECT_LT((oblique::project(y, t) - t).norm(), 1e-12);
}

TEST(DataMatrix, IsHermitianPsdAndMatchesGammaSchurComplement) {
  const auto s = square_loops(12, 2, 0.05, 0.02, true);
  const ProblemMatrices p = build_problem_matrices(s.graph);
  const DataMatrix m(p);
  const Eigen::MatrixXcd md = m.dense();
  EXPECT_LT((md - md.adjoint()).norm(), 1e-9 * md.norm());
  // lambda_min(M) > -1e-9 |M|: M + 1e-9 |M| I has a Cholesky factor (cheaper
  // to compile than a dense Hermitian eigensolver).
  const Eigen::MatrixXcd shifted =
      md + 1e-9 * md.norm() * Eigen::MatrixXcd::Identity(md.rows(), md.cols());
  EXPECT_EQ(shifted.llt().info(), Eigen::Success);
  // Direct Schur complement with dense matrices: Q - Theta^H Lambda^-1 Theta
  // (both stored with Lambda's rows permuted, which leaves M unchanged).
  const Eigen::MatrixXd lambda = Eigen::MatrixXd(p.lambda_upper).selfadjointView<Eigen::Upper>();
  const Eigen::MatrixXcd theta = Eigen::MatrixXcd(p.theta);
  const Eigen::MatrixXcd direct =
      Eigen::MatrixXcd(Eigen::MatrixXcd(p.q).selfadjointView<Eigen::Upper>()) - theta.adjoint() * lambda.cast<Complex>().inverse() * theta;
  EXPECT_LT((md - direct).norm(), 1e-9 * md.norm());
}

TEST(ObliqueManifold, GradientAndHessianMatchFiniteDifferences) {
  const auto s = square_loops(10, 2, 0.05, 0.02, true);
  const ProblemMatrices p = build_problem_matrices(s.graph);
  const DataMatrix m(p);
  const Eigen::Index n = static_cast<Eigen::Index>(p.num_poses);
  const Eigen::MatrixXcd y = random_point(n, 3, 2);
  const Eigen::MatrixXcd my = m.apply(y);
  const Eigen::VectorXd lambda = oblique::multipliers(y, my);
  const Eigen::MatrixXcd grad = oblique::gradient(y, my, lambda);
  const Eigen::MatrixXcd v = oblique::project(y, random_point(n, 3, 3));
  // Directional derivative along the retraction curve: (f(R(tv)) - f(R(-tv))) / 2t.
  const double t = 1e-6;
  const double fd = (f_of(m, oblique::retract(y, t * v)) - f_of(m, oblique::retract(y, -t * v))) / (2 * t);
  EXPECT_NEAR(fd, oblique::inner(grad, v), 1e-6 * std::abs(fd) + 1e-8);
  // Gradient is tangent.
  EXPECT_LT(oblique::row_inner(grad, y).cwiseAbs().maxCoeff(), 1e-9 * grad.norm());
  // Second derivative along the retraction (a second-order retraction, so the
  // Hessian's quadratic form is the curve's second derivative).
  const double h = 1e-4;
  const double f0 = f_of(m, y);
  const double fd2 = (f_of(m, oblique::retract(y, h * v)) - 2 * f0 + f_of(m, oblique::retract(y, -h * v))) / (h * h);
  const Eigen::MatrixXcd hv = oblique::hessian(y, m.apply(v), v, lambda);
  EXPECT_NEAR(fd2, oblique::inner(v, hv), 1e-4 * std::abs(fd2) + 1e-6);
  // Hessian operator: derivative of the projected gradient along v, projected.
  const Eigen::MatrixXcd y_plus = oblique::retract(y, t * v), y_minus = oblique::retract(y, -t * v);
  const Eigen::MatrixXcd my_p = m.apply(y_plus), my_m = m.apply(y_minus);
  const Eigen::MatrixXcd dgrad = (oblique::gradient(y_plus, my_p, oblique::multipliers(y_plus, my_p)) -
                                  oblique::gradient(y_minus, my_m, oblique::multipliers(y_minus, my_m))) /
                                 (2 * t);
  EXPECT_LT((oblique::project(y, dgrad) - hv).norm(), 1e-5 * hv.norm());
}

TEST(TrustRegion, TruncatedCgTakesAtLeastTheMinimumInnerIterations) {
  const auto s = square_loops(12, 2, 0.05, 0.02, true);
  const ProblemMatrices p = build_problem_matrices(s.graph);
  const DataMatrix m(p);
  AugmentedSystem system(p);
  const auto precon = make_preconditioner(p, PreconditionerKind::kAugmented, &system);
  // From the true rotations: near the optimum, where the Hessian is positive
  // definite (at a random point tCG may stop at negative curvature).
  Eigen::MatrixXcd y0(static_cast<Eigen::Index>(p.num_poses), 1);
  for (Eigen::Index k = 0; k < y0.rows(); ++k) y0(k, 0) = std::polar(1.0, s.truth[static_cast<std::size_t>(k)].theta);
  TrustRegionOptions opt;
  opt.max_iterations = 1;
  opt.kappa = 0.9;  // residual target 0.9 ||grad||: one preconditioned step meets it
  opt.theta = 0;
  opt.initial_radius = 1e6;  // no boundary in the way
  const TrustRegionResult one = minimize_trust_region(m, *precon, y0, opt);
  ASSERT_EQ(one.iterations, 1);
  ASSERT_EQ(one.inner_iterations, 1);  // the premise: the target alone stops it at once
  opt.min_inner_iterations = 3;
  const TrustRegionResult three = minimize_trust_region(m, *precon, y0, opt);
  EXPECT_EQ(three.iterations, 1);
  EXPECT_EQ(three.inner_iterations, 3);
  EXPECT_LT(three.f, one.f);  // the longer inner solve models the step better
}

TEST(Solver, ObjectiveEqualsDirectSumAndQuadraticForm) {
  const auto s = square_loops(15, 3, 0.05, 0.02, true);
  const Solution sol = solve(s.graph);
  ASSERT_TRUE(sol.certificate.certified);
  EXPECT_NEAR(sol.certificate.objective, evaluate_objective(s.graph, sol.poses, sol.landmarks), 1e-12);
  // z^H M z of the rounded rotations is the same F (translations eliminated).
  const ProblemMatrices p = build_problem_matrices(s.graph);
  const DataMatrix m(p);
  Eigen::VectorXcd z(static_cast<Eigen::Index>(sol.poses.size()));
  for (std::size_t k = 0; k < sol.poses.size(); ++k) z(static_cast<Eigen::Index>(k)) = sol.poses[k].z();
  EXPECT_NEAR(z.dot(m.apply(z).col(0)).real(), sol.certificate.objective, 1e-8 * sol.certificate.objective);
  // Gauge: the first pose is the origin with heading 0.
  EXPECT_NEAR(sol.poses[0].x, 0, 1e-12);
  EXPECT_NEAR(sol.poses[0].y, 0, 1e-12);
  EXPECT_NEAR(sol.poses[0].theta, 0, 1e-12);
  // Users' ids are reported: poses from 1000, landmarks 0..4 (same numbers as some poses are not).
  EXPECT_EQ(sol.pose_ids.front(), 1000);
  EXPECT_EQ(sol.landmark_ids.size(), 5u);
  EXPECT_LE(sol.certificate.lower_bound, sol.certificate.objective);
  EXPECT_LE(sol.certificate.relative_gap, 1e-5);
}

TEST(Solver, RecoversNoiselessGroundTruthAndCertifies) {
  const auto s = square_loops(12, 2, 0.0, 0.0, true);
  const Solution sol = solve(s.graph);
  EXPECT_TRUE(sol.certificate.certified);
  EXPECT_NEAR(sol.certificate.objective, 0, 1e-12);
  // Relative to pose 0: the true poses expressed in pose 0's frame.
  const Pose2 origin_inv = s.truth[0].inverse();
  for (std::size_t k = 0; k < sol.poses.size(); ++k) {
    const Pose2 expected = origin_inv.compose(s.truth[k]);
    EXPECT_NEAR(sol.poses[k].x, expected.x, 1e-8);
    EXPECT_NEAR(sol.poses[k].y, expected.y, 1e-8);
    EXPECT_NEAR(std::abs(std::arg(sol.poses[k].z() * std::conj(expected.z()))), 0, 1e-8);
  }
  for (std::size_t l = 0; l < sol.landmarks.size(); ++l) {
    const Point2 e = origin_inv.transform(s.landmarks[static_cast<std::size_t>(sol.landmark_ids[l])]);
    EXPECT_NEAR(sol.landmarks[l].x, e.x, 1e-8);
    EXPECT_NEAR(sol.landmarks[l].y, e.y, 1e-8);
  }
}

TEST(Solver, OdometryInitializationReachesTheSameOptimum) {
  const auto s = square_loops(20, 3, 0.1, 0.05, false);
  SolverOptions odo;
  odo.init = Initialization::kOdometry;
  const Solution a = solve(s.graph), b = solve(s.graph, odo);
  ASSERT_TRUE(a.certificate.certified);
  ASSERT_TRUE(b.certificate.certified);
  EXPECT_NEAR(a.certificate.objective, b.certificate.objective, 1e-8 * a.certificate.objective);
}

// A ring of n poses with identity relative rotations and zero translations:
// F(z) = sum kappa |z_{k+1} - z_k|^2. The "twisted" state z_k = exp(2 pi i k/n)
// is a first-order critical point (an eigenvector of the cycle's Laplacian)
// that is not optimal: S = L - lambda I has the eigenvalue -lambda < 0.
MeasurementGraph twisted_ring_graph(int n) {
  MeasurementGraph g;
  for (int k = 0; k < n; ++k) {
    PoseMeasurement m;
    m.from = k;
    m.to = (k + 1) % n;
    m.kappa = 10;
    m.tau = 1;
    g.add_pose_measurement(m);
  }
  return g;
}

// That critical point: z_k = exp(2 pi i k / n), one turn around the ring.
Eigen::MatrixXcd twisted_ring_saddle(int n) {
  Eigen::MatrixXcd y(n, 1);
  for (int k = 0; k < n; ++k) y(k, 0) = std::polar(1.0, 2 * M_PI * k / n);
  return y;
}

TEST(Certificate, FailsAtANonOptimalCriticalPointAndGivesTheEscapeDirection) {
  const int n = 16;
  const MeasurementGraph g = twisted_ring_graph(n);
  const ProblemMatrices p = build_problem_matrices(g);
  const DataMatrix m(p);
  const Eigen::MatrixXcd y = twisted_ring_saddle(n);
  const Eigen::MatrixXcd my = m.apply(y);
  const Eigen::VectorXd lambda = oblique::multipliers(y, my);
  EXPECT_LT(oblique::gradient(y, my, lambda).norm(), 1e-10);  // critical
  AugmentedSystem system(p);
  CertificateChecker checker(p, system);
  const double eta = certificate_eta(lambda.sum(), n, p.scale, 1e-6);
  EXPECT_FALSE(checker.is_positive_definite(lambda, eta));
  const MinEigenpair eig = checker.min_eigenpair(lambda, eta);
  ASSERT_TRUE(eig.converged);
  const double expected = -2 * 10 * (1 - std::cos(2 * M_PI / n));  // -lambda
  EXPECT_NEAR(eig.value, expected, 1e-6 * std::abs(expected));
  // The eigenvector is (a phase of) the constant vector: the global optimum.
  EXPECT_NEAR(std::abs(eig.vector.sum()) / std::sqrt(double(n)), 1.0, 1e-6);
}

// A refine gives way to an arriving measurement also during a saddle's
// eigenpair: asked before each shift's factorization and each Lanczos
// product, it stops at any of them with SolveInterrupted, and the checker's
// next eigenpair is the same as an uninterrupted one.
TEST(Certificate, ASaddlesEigenpairStopsAtAnyOfItsLanczosProducts) {
  const int n = 16;
  const ProblemMatrices p = build_problem_matrices(twisted_ring_graph(n));
  const Eigen::MatrixXcd y = twisted_ring_saddle(n);
  const Eigen::VectorXd lambda = oblique::multipliers(y, DataMatrix(p).apply(y));
  const double eta = certificate_eta(lambda.sum(), n, p.scale, 1e-6);
  AugmentedSystem system(p);
  CertificateChecker checker(p, system);
  int questions = 0;
  const std::function<bool()> count = [&] { return ++questions < 0; };
  const MinEigenpair expected = checker.min_eigenpair(lambda, eta, &count);
  ASSERT_TRUE(expected.converged);
  ASSERT_GT(questions, 20);  // the Lanczos products (20 basis vectors), not only the factorizations
  for (const int stop_at : {1, 2, questions / 2, questions}) {
    SCOPED_TRACE("stopped at question " + std::to_string(stop_at) + " of " + std::to_string(questions));
    int asked = 0;
    const std::function<bool()> stop = [&] { return ++asked >= stop_at; };
    EXPECT_THROW(checker.min_eigenpair(lambda, eta, &stop), SolveInterrupted);
    EXPECT_EQ(asked, stop_at);
    const MinEigenpair again = checker.min_eigenpair(lambda, eta);
    ASSERT_TRUE(again.converged);
    EXPECT_NEAR(again.value, expected.value, 1e-9 * std::abs(expected.value));
  }
}

// A staircase held at rank one on the twisted saddle cannot escape it; its
// tr(Lambda) (24.4) lies far above the optimum (0), so it is no bound: the
// solution reports only what it proved.
TEST(Solver, AStaircaseStoppedAtItsMaximumRankReportsOnlyAProvedBound) {
  const int n = 16;
  const MeasurementGraph g = twisted_ring_graph(n);
  const Eigen::MatrixXcd saddle = twisted_ring_saddle(n);
  SolverOptions capped;
  capped.r0 = 1;
  capped.max_rank = 1;
  SolveHints hints;
  hints.warm_start = &saddle;
  const Solution stuck = solve_from(g, capped, hints, nullptr);
  const Solution optimum = solve(g);
  ASSERT_TRUE(optimum.certificate.certified);
  EXPECT_NEAR(optimum.certificate.objective, 0, 1e-9);
  EXPECT_FALSE(stuck.certificate.certified);
  EXPECT_GT(stuck.certificate.relaxed_objective, 1);  // the saddle's tr(Lambda)
  EXPECT_LT(stuck.certificate.lambda_min, -1);
  EXPECT_LE(stuck.certificate.lower_bound, optimum.certificate.objective + 1e-9);
  EXPECT_GT(stuck.certificate.relative_gap, 0.5);
  EXPECT_GE(stuck.certificate.objective, stuck.certificate.lower_bound);
}

// The staircase run directly on `g` from y0, as solve_from sets it up.
StaircaseResult run_staircase(const MeasurementGraph& g, const Eigen::MatrixXcd& y0,
                              int max_rank = StaircaseOptions{}.max_rank,
                              const std::function<bool()>* interrupted = nullptr) {
  const ProblemMatrices p = build_problem_matrices(g);
  const DataMatrix m(p);
  AugmentedSystem system(p);
  const auto precon = make_preconditioner(p, PreconditionerKind::kAugmented, &system);
  CertificateChecker checker(p, system);
  StaircaseOptions options;
  options.max_rank = max_rank;
  options.trust_region.interrupted = interrupted;
  return riemannian_staircase(m, *precon, checker, y0, options);
}

// The staircase asks the same question during its saddle's eigenpair: from
// the twisted saddle, most of its questions come from the Lanczos run.
TEST(Staircase, AsksWhetherItIsInterruptedDuringTheSaddlesLanczosRunToo) {
  int questions = 0;
  const std::function<bool()> count = [&] { return ++questions < 0; };
  // At most rank one: one saddle eigenpair, no escape.
  const StaircaseResult st = run_staircase(twisted_ring_graph(16), twisted_ring_saddle(16), 1, &count);
  ASSERT_FALSE(st.certified);
  ASSERT_LT(st.lambda_min, -1);  // the eigenpair was computed
  EXPECT_GT(questions, 20);      // its Lanczos products asked too
}

TEST(Staircase, EscapesTheTwistedSaddleAndCertifiesTheGlobalOptimum) {
  const int n = 16;
  const MeasurementGraph g = twisted_ring_graph(n);
  const StaircaseResult st = run_staircase(g, twisted_ring_saddle(n));  // r0 = 1: must escalate
  EXPECT_TRUE(st.certified);
  EXPECT_GE(st.escalations, 1);
  EXPECT_GE(st.rank, 2);
  EXPECT_NEAR(st.relaxed_objective, 0, 1e-9);
  const Eigen::VectorXcd z = round_solution(st.y);
  const ProblemMatrices p = build_problem_matrices(g);
  EXPECT_NEAR(z.dot(DataMatrix(p).apply(z).col(0)).real(), 0, 1e-9);
}

TEST(Staircase, ReportsABoundOnlyWhereItProvedOne) {
  // Held at rank one on the twisted ring's saddle: tr(Lambda) > 1 lies above
  // the optimum, 0, and is not reported.
  const StaircaseResult stuck = run_staircase(twisted_ring_graph(16), twisted_ring_saddle(16), 1);
  EXPECT_FALSE(stuck.certified);
  EXPECT_GT(stuck.relaxed_objective, 1);
  EXPECT_EQ(stuck.lower_bound, 0);
  // Proved: tr(Lambda) - n eta.
  const auto s = square_loops(12, 3, 0.05, 0.02, true);
  const auto nodes = static_cast<Eigen::Index>(s.graph.num_poses());
  const StaircaseResult proved = run_staircase(s.graph, Eigen::MatrixXcd::Ones(nodes, 2) / std::sqrt(2.0), 4);
  ASSERT_TRUE(proved.certified);
  EXPECT_GT(proved.lower_bound, 0);
  EXPECT_DOUBLE_EQ(proved.lower_bound, proved.relaxed_objective - static_cast<double>(nodes) * proved.eta);
}

TEST(Solver, RankOneStartEscalatesOnHardNoiseAndStillCertifies) {
  // r0 = 1 with odometry init on a noisy multi-lap graph: whatever path the
  // staircase takes, the answer equals the r0 = 2 chordal one.
  const auto s = square_loops(25, 4, 0.3, 0.2, false, 11);
  SolverOptions r1;
  r1.r0 = 1;
  r1.init = Initialization::kOdometry;
  const Solution a = solve(s.graph, r1), b = solve(s.graph);
  ASSERT_TRUE(b.certificate.certified);
  EXPECT_TRUE(a.certificate.certified);
  EXPECT_NEAR(a.certificate.objective, b.certificate.objective, 1e-6 * b.certificate.objective);
}

TEST(Solver, OneHeavyMeasurementDoesNotMakeAVacuousBoundLookCertified) {
  // A single measurement 1e12 times heavier than the rest (a front-end's
  // "fixed" constraint): the certificate's round-off floor grows with the
  // largest weight, and so the bound may prove little. Whatever the solver
  // reaches, "certified" must mean a bound within max_relative_gap of F,
  // not a gap measured against a resolution set by that one weight.
  for (const double heavy : {1e8, 1e10, 1e12}) {
    auto s = square_loops(20, 3, 0.05, 0.02, false, 5);
    MeasurementGraph g;
    std::size_t e = 0;
    for (PoseMeasurement m : s.graph.pose_measurements()) {
      if (e++ == 45) m.kappa = m.tau = heavy;  // a loop closure of the second lap
      g.add_pose_measurement(m);
    }
    const SolverOptions options;
    const Solution sol = solve(g, options);
    const Certificate& c = sol.certificate;
    EXPECT_GT(c.objective, 1e-3) << heavy;  // a noisy graph: F is not round-off
    if (c.certified) {
      EXPECT_GE(c.lower_bound, c.objective * (1 - options.max_relative_gap)) << heavy;
    }
    EXPECT_NEAR(c.relative_gap, (c.objective - c.lower_bound) / c.objective, 1e-12) << heavy;
  }
}

TEST(Solver, WeightsTooFarApartAreATypedErrorNotADisconnectedGraph) {
  // The extremes MeasurementGraph accepts, 1e12 against 1e-9: Lambda is
  // singular in double precision although the graph is connected; the error
  // says so and gives the diagonal's range.
  auto s = square_loops(20, 3, 0.05, 0.02, false, 5);
  MeasurementGraph g;
  std::size_t e = 0;
  for (PoseMeasurement m : s.graph.pose_measurements()) {
    m.kappa = m.tau = e++ == 45 ? kMaxWeight : kMinWeight;
    g.add_pose_measurement(m);
  }
  try {
    solve(g);
    FAIL() << "expected IllConditionedGraphError";
  } catch (const IllConditionedGraphError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("numerically singular"), std::string::npos) << what;
    EXPECT_NE(what.find("e+12, median "), std::string::npos) << what;  // heavy vs typical
    EXPECT_EQ(what.find("not connected"), std::string::npos) << what;
  }
}

TEST(Solver, DisconnectedGraphIsATypedErrorNamingComponentSizes) {
  MeasurementGraph g;
  PoseMeasurement m;
  m.kappa = m.tau = 1;
  m.from = 0, m.to = 1;
  g.add_pose_measurement(m);
  m.from = 1, m.to = 2;
  g.add_pose_measurement(m);
  m.from = 10, m.to = 11;
  g.add_pose_measurement(m);
  try {
    solve(g);
    FAIL() << "expected DisconnectedGraphError";
  } catch (const DisconnectedGraphError& e) {
    EXPECT_EQ(e.component_sizes(), (std::vector<std::size_t>{3, 2}));
    EXPECT_NE(std::string(e.what()).find("3, 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(solve(MeasurementGraph{}), EmptyGraphError);
}

// The message of the InvalidOptionsError `options` gets ("" if none).
std::string options_error(const SolverOptions& options) {
  try {
    check_options(options);
  } catch (const InvalidOptionsError& e) {
    return e.what();
  }
  return "";
}

TEST(SolverOptions, OutOfRangeFieldsAreATypedErrorNamingFieldValueAndRange) {
  EXPECT_EQ(options_error(SolverOptions{}), "");
  SolverOptions o;
  o.eta_rel = 2e-5;  // above max_relative_gap: no map could be certified
  EXPECT_EQ(options_error(o).rfind("SolverOptions::eta_rel = 2e-05: must be >= 0 and below max_relative_gap = 1e-05", 0), 0u)
      << options_error(o);
  o = SolverOptions{};
  o.streaming_eta_rel = 1e-5;  // equal is not below
  EXPECT_NE(options_error(o).find("streaming_eta_rel = 1e-05"), std::string::npos) << options_error(o);
  o = SolverOptions{};
  o.grad_tol_rel = std::nan("");
  EXPECT_EQ(options_error(o), "SolverOptions::grad_tol_rel = nan: must be positive and finite");
  o = SolverOptions{};
  o.streaming_tcg_kappa = 0;
  EXPECT_EQ(options_error(o), "SolverOptions::streaming_tcg_kappa = 0: must be positive and finite");
  o = SolverOptions{};
  o.r0 = 0;
  EXPECT_EQ(options_error(o), "SolverOptions::r0 = 0: must be at least 1");
  o = SolverOptions{};
  o.reorder_fill_growth = -0.1;
  EXPECT_EQ(options_error(o), "SolverOptions::reorder_fill_growth = -0.1: must be at least 0");
  o.reorder_fill_growth = std::numeric_limits<double>::infinity();
  EXPECT_EQ(options_error(o), "SolverOptions::reorder_fill_growth = inf: must be finite");
  o = SolverOptions{};
  o.max_relative_gap = 0;
  EXPECT_EQ(options_error(o), "SolverOptions::max_relative_gap = 0: must be in (0, 1)");
  // Both entry points refuse them before any work.
  const auto s = square_loops(4, 1, 0.05, 0.02, false);
  o = SolverOptions{};
  o.max_tcg_iterations = 0;
  EXPECT_THROW(solve(s.graph, o), InvalidOptionsError);
  EXPECT_THROW(IncrementalSolver{o}, InvalidOptionsError);
}

// Two threads split the large factors' rows (SubtreePartition); the map and
// its certificate are the same numbers with one thread.
TEST(SolverThreads, OneOrTwoGiveTheSameSolutionBitForBitAndOtherCountsAreRefused) {
  const int was = solver_threads();
  const auto s = square_loops(100, 12, 0.05, 0.02, true);
  ASSERT_NE(build_problem_matrices(s.graph).augmented_symbolic.partition, nullptr) << "no split to test";
  set_solver_threads(1);
  EXPECT_EQ(solver_threads(), 1);
  const Solution one = solve(s.graph);
  set_solver_threads(2);
  EXPECT_EQ(solver_threads(), 2);
  const Solution two = solve(s.graph);
  ASSERT_TRUE(two.certificate.certified);
  EXPECT_EQ(one.certificate.objective, two.certificate.objective);
  EXPECT_EQ(one.certificate.lower_bound, two.certificate.lower_bound);
  EXPECT_EQ(one.stats.tcg_iterations, two.stats.tcg_iterations);
  ASSERT_EQ(one.poses.size(), two.poses.size());
  for (std::size_t k = 0; k < one.poses.size(); ++k) {
    EXPECT_EQ(one.poses[k].x, two.poses[k].x) << k;
    EXPECT_EQ(one.poses[k].theta, two.poses[k].theta) << k;
  }
  for (const int bad : {0, 3, -1}) {
    try {
      set_solver_threads(bad);
      FAIL() << bad << " threads accepted";
    } catch (const InvalidOptionsError& e) {
      EXPECT_EQ(std::string(e.what()), "solver threads = " + std::to_string(bad) + ": must be 1 or 2");
    }
  }
  EXPECT_EQ(solver_threads(), 2);
  set_solver_threads(was);
}

// The helper keeps watching for the next half through a whole solve
// (HelperWatch: its factorizations' and solves' halves come up to ~2 ms
// apart), one watch per solve; whether it then sleeps is second_thread_test's.
TEST(SolverThreads, ASolveKeepsTheHelperWatchingThroughout) {
  const auto s = square_loops(12, 2, 0.05, 0.02, true);
  const std::size_t before = helper_watches_begun();
  ASSERT_TRUE(solve(s.graph).certificate.certified);
  EXPECT_EQ(helper_watches_begun(), before + 1);
  IncrementalSolver incremental;
  for (const PoseMeasurement& m : s.graph.pose_measurements()) incremental.add(m);
  for (const LandmarkMeasurement& m : s.graph.landmark_measurements()) incremental.add(m);
  const std::size_t before_incremental = helper_watches_begun();
  ASSERT_TRUE(incremental.solve().certificate.certified);
  EXPECT_EQ(helper_watches_begun(), before_incremental + 1);
}

TEST(Solver, RotationBlockPreconditionerGivesTheSameAnswer) {
  const auto s = square_loops(20, 3, 0.05, 0.03, false);
  SolverOptions o;
  o.rotation_block_preconditioner = true;
  const Solution a = solve(s.graph, o), b = solve(s.graph);
  ASSERT_TRUE(a.certificate.certified);
  EXPECT_NEAR(a.certificate.objective, b.certificate.objective, 1e-8 * b.certificate.objective);
}

}  // namespace
}  // namespace cplslam
