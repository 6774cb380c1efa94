// IncrementalSolver: grows the graph measurement by measurement and re-solves
// it warm-started from the previous staircase iterate Y. New poses get rows of
// Y by composing the measurement that introduced them with a known pose (each
// row of Y rotated by z~), so an update that only adds a leaf pose starts at
// the optimum and needs no trust-region iteration; the certificate is still
// checked on every solve.
#include "cplslam/incremental_solver.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "background_reordering.h"
#include "cplslam/errors.h"
#include "exactness_judgement.h"
#include "solve_interruption.h"
#include "solve_pipeline.h"

namespace cplslam {
namespace {

// The least factorization flops at which SolverOptions::max_extended_fill_growth
// applies (intel's whole augmented factor takes 3.4e5 flops, M3500's 2e6).
constexpr double kMinExtendedFlopsLimit = 1e5;

}  // namespace

struct IncrementalSolver::WarmStart {
  Eigen::MatrixXcd y;  // rows for poses 0 .. y.rows()-1 (compact indices)
  Eigen::VectorXcd rotations;  // z of the last map's poses (all of them)
  // For every pose: the pose it was introduced from and the rotation taking
  // that pose's frame to its own (z_k = z_parent * rel). Pose 0 has none.
  std::vector<std::size_t> parent;
  std::vector<Complex> rel;
  std::vector<Pose2> rel_pose;  // the full relative pose parent -> this one
  // Graph size at the last solve.
  GraphPrefix solved;
  // Scales streaming_grad_tol_rel (see streaming_grad_tol_rel()).
  double grad_scale = 1;
  double gap_resolution = 0;
  // The matrices of the last solve (of its first problem->num_poses poses and
  // num_landmarks landmarks: compact indices grow by appearance), in its
  // elimination order problem->node_order.
  std::shared_ptr<const ProblemMatrices> problem;
  // The current order's augmented factorization flops per graph entry right
  // after it was computed, and per node; the entries of the graph it ordered;
  // its method.
  double fill_at_order = 0;
  double flops_per_node_at_order = 0;
  std::size_t ordered_entries = 0;
  NodeOrdering ordered_by = NodeOrdering::kAmd;
  bool reorder = true;
  BackgroundReordering reordering;  // of an older `problem` (prepare_in_background)
  // Nested dissection of the same snapshot as the AMD re-ordering under way,
  // beside it on its own thread (SolverOptions::dissection_flops_per_node).
  BackgroundReordering dissection;
  std::optional<StepwiseReordering> stepwise;  // one prepare() stopped part way
  bool stepwise_interrupted = false;  // ... which prepare() had to stop at least once
  bool busy = false;  // the last re-ordering adopted was interrupted (busy_reorder_fill_growth)
  // The last solve's final Y where `y` is its truncation to r0 columns
  // (empty where it is `y` itself), for check_exactness.
  Eigen::MatrixXcd staircase_y;
  // The last converged check_exactness's Ritz vectors of S (rows: the poses
  // then), to start the next check's eigen-iteration from.
  Eigen::MatrixXcd exactness_basis;
  double prepare_seconds = 0;       // re-ordering time adopted since the last solve
  std::string prepare_error;        // of the last background re-ordering that failed

  // Rows from.. of `m` (Y, or the rotations) composed from their parents'
  // rows: z_k = z_parent rel_k. A pose's parent always comes before it
  // (compact indices grow in order of appearance).
  template <typename Matrix>
  void compose_new_rows(Eigen::Index from, Matrix* m) const {
    for (Eigen::Index k = from; k < m->rows(); ++k)
      m->row(k) = m->row(static_cast<Eigen::Index>(parent[static_cast<std::size_t>(k)])) *
                  rel[static_cast<std::size_t>(k)];
  }
  // Whether a re-ordering is under way (on another thread, or stopped
  // between steps): solves go on with the current order meanwhile.
  bool reordering_under_way() const { return reordering.running() || stepwise.has_value(); }
  // Records a fresh order: its augmented factor's flops, of a graph of
  // `entries` entries and `nodes` nodes.
  void record_order(double flops, std::size_t entries, std::size_t nodes, NodeOrdering method) {
    fill_at_order = flops / static_cast<double>(entries);
    flops_per_node_at_order = flops / static_cast<double>(nodes);
    ordered_entries = entries;
    ordered_by = method;
    // A re-ordering stopped part way of no newer a snapshot can only lose
    // to it now (replaces): dropped, so that a finished prepare() always
    // leaves an order that nothing replaces.
    if (stepwise && stepwise->snapshot_entries() <= entries) stepwise.reset();
  }
  // Whether `r` was adopted.
  bool adopt(BackgroundReordering::Result r) {
    if (!replaces(r, ordered_entries, fill_at_order)) return false;
    // The re-ordered matrices are of a prefix of the graph (maybe older than
    // `problem`'s): the next solve extends their order by the nodes since
    // and assembles the measurements since, as after any solve.
    record_order(r.problem->augmented_symbolic.flops, r.problem->entries(), r.problem->node_order.size(), r.method);
    problem = std::move(r.problem);
    reorder = false;
    prepare_seconds += r.seconds;
    return true;
  }
  // Takes `job`'s result if it has finished (or, waiting, once it has) and
  // adopts it; whether it did. A job's failure is kept for
  // take_prepare_error() (the current order stays).
  bool adopt_from(BackgroundReordering& job, bool wait) {
    std::optional<BackgroundReordering::Result> r;
    try {
      r = job.take(wait);
    } catch (const std::exception& e) {
      prepare_error = e.what();
      return false;
    }
    return r && adopt(std::move(*r));
  }
  CertifiedFactor certified;  // of the last solve (proved() if it proved S + eta I > 0)
};

IncrementalSolver::IncrementalSolver(SolverOptions options)
    : options_(options), warm_(std::make_unique<WarmStart>()) {
  check_options(options_);
}

IncrementalSolver::~IncrementalSolver() = default;

void IncrementalSolver::add(const PoseMeasurement& m) {
  // Validate up front so that a bad measurement never waits in the queue.
  MeasurementGraph probe;
  probe.add_pose_measurement(m);
  pending_.emplace_back(m);
  drain_pending();
}

void IncrementalSolver::add(const LandmarkMeasurement& m) {
  MeasurementGraph probe;
  probe.add_landmark_measurement(m);
  pending_.emplace_back(m);
  drain_pending();
}

bool IncrementalSolver::try_apply(const Pending& item) {
  if (const auto* pm = std::get_if<PoseMeasurement>(&item)) {
    const bool has_from = graph_.pose_index(pm->from).has_value();
    const bool has_to = graph_.pose_index(pm->to).has_value();
    const bool empty = graph_.num_poses() == 0;
    // Only a measurement that touches the graph joins it: the graph stays
    // connected (solve_warm tells solve_from so, SolveHints::connected).
    if (!empty && !has_from && !has_to) return false;
    graph_.add_pose_measurement(*pm);
    const Complex zt = std::polar(1.0, pm->dtheta);
    const Pose2 rel{pm->dx, pm->dy, pm->dtheta};
    if (empty) {
      warm_->parent = {0, 0};
      warm_->rel = {Complex(1), zt};
      warm_->rel_pose = {Pose2{}, rel};
    } else if (!has_to) {
      warm_->parent.push_back(*graph_.pose_index(pm->from));
      warm_->rel.push_back(zt);
      warm_->rel_pose.push_back(rel);
    } else if (!has_from) {
      warm_->parent.push_back(*graph_.pose_index(pm->to));
      warm_->rel.push_back(std::conj(zt));
      warm_->rel_pose.push_back(rel.inverse());
    }
  } else {
    const auto& lm = std::get<LandmarkMeasurement>(item);
    if (!graph_.pose_index(lm.pose).has_value()) return false;
    graph_.add_landmark_measurement(lm);
  }
  ++unsolved_;
  return true;
}

void IncrementalSolver::drain_pending() {
  // Apply in arrival order; applying one may connect others that wait, so
  // sweep until nothing changes. Those still waiting keep their order.
  bool progress = true;
  while (progress && !pending_.empty()) {
    progress = false;
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (try_apply(*it)) {
        it = pending_.erase(it);
        progress = true;
      } else {
        ++it;
      }
    }
  }
}

bool IncrementalSolver::update_is_trivial() const {
  if (!solution_) return false;
  // Every new pose came with the one measurement that introduced it (a
  // forest hanging off the solved graph) and every new landmark measurement
  // is the only sighting of a new landmark.
  const std::size_t new_poses = graph_.num_poses() - warm_->solved.num_poses;
  const std::size_t new_pose_meas = graph_.pose_measurements().size() - warm_->solved.num_pose_measurements;
  const std::size_t new_landmarks = graph_.num_landmarks() - warm_->solved.num_landmarks;
  const std::size_t new_landmark_meas = graph_.landmark_measurements().size() - warm_->solved.num_landmark_measurements;
  return new_poses == new_pose_meas && new_landmarks == new_landmark_meas;
}

void IncrementalSolver::extend_trivially() {
  Solution& sol = *solution_;
  const std::size_t n_old = sol.poses.size();
  // Compose each new pose from its parent: zero residual on its only edge.
  for (std::size_t k = n_old; k < graph_.num_poses(); ++k) {
    sol.poses.push_back(sol.poses[warm_->parent[k]].compose(warm_->rel_pose[k]));
    sol.pose_ids.push_back(graph_.pose_ids()[k]);
  }
  // A first sighting places its landmark exactly: s = z_i s~ + c_i.
  const auto& lm = graph_.landmark_measurements();
  for (std::size_t e = warm_->solved.num_landmark_measurements; e < lm.size(); ++e) {
    const std::size_t l = *graph_.landmark_index(lm[e].landmark);
    if (l >= sol.landmarks.size()) sol.landmarks.resize(l + 1);
    sol.landmarks[l] = sol.poses[*graph_.pose_index(lm[e].pose)].transform({lm[e].dx, lm[e].dy});
  }
  sol.landmark_ids = graph_.landmark_ids();
  extend_rotations();
  // F is unchanged; each new pose adds a zero multiplier, so the bound drops
  // by eta per new pose (S' + eta I = (S + eta I) (+) eta I + Laplacians > 0).
  // Without a previous proof there is none now either: the leaves add terms
  // both (QP) and its relaxation can zero, so neither optimum moves and the
  // relaxation is no tighter than before; the map says "not certified".
  Certificate& c = sol.certificate;
  c.lower_bound = std::max(0.0, c.lower_bound - static_cast<double>(graph_.num_poses() - n_old) * c.eta);
  c.relative_gap = relative_gap(c.objective, c.lower_bound, warm_->gap_resolution);
  sol.stats = SolveStatistics{};
  sol.stats.trivial_extension = true;
  c.certified = c.certified && c.relative_gap <= options_.max_relative_gap;
}

const Solution& IncrementalSolver::solve() {
  if (graph_.num_poses() == 0) throw EmptyGraphError("no measurement connected to the graph yet");
  if (update_is_trivial()) {
    const bool was_certified = solution_->certificate.certified;
    extend_trivially();
    record_solved_sizes();
    if (solution_->certificate.certified) return *solution_;
    // An uncertified map extends as it is (a solve could not prove more, see
    // extend_trivially) until a measurement closes a loop; refine() solves it
    // properly once the stream pauses.
    if (!was_certified) {
      refined_ = false;
      return *solution_;
    }
  }
  // The looser gradient tolerance and eta after any solve that proved
  // S + eta I > 0: a warm start next to a proved optimum of the relaxation,
  // whether rounding then reached its bound (a certified map) or not (a
  // relaxation that is not tight: the rank-2 optimum was proved, the map was
  // polished). Measured on M3500c, whose prefixes of 599-1911 poses are not
  // tight: their solves' M products -36% (with the streaming polish
  // tolerance, solver.h), the same 3 rank escalations and the same maps
  // certified; their bounds give up streaming_eta_rel's 4e-6 of F.
  // The more accurate inner solves only after a certified map, where the
  // preconditioner (that solve's S + eta I) is nearly the Hessian's inverse;
  // after an uncertified one they cost +57% (solver.h, streaming_tcg_kappa).
  SolverOptions streaming = options_;
  streaming.polish_grad_tol_rel = std::max(options_.polish_grad_tol_rel, options_.streaming_polish_grad_tol_rel);
  // (A certified map's solve proved it, so this covers certified maps too.)
  const bool streamed = warm_->certified.proved();
  const bool map_certified = solution_ && solution_->certificate.certified;
  if (streamed) {
    streaming.eta_rel = std::max(options_.eta_rel, options_.streaming_eta_rel);
    streaming.grad_tol_rel = streaming_grad_tol_rel();
  }
  if (map_certified) {
    streaming.tcg_kappa = options_.streaming_tcg_kappa;
    streaming.min_tcg_iterations = std::max(options_.min_tcg_iterations, options_.streaming_min_tcg_iterations);
  }
  const Solution& sol = solve_warm(streaming);
  // A pass of the staircase that escalated says nothing about the tolerance.
  if (streamed && warm_->certified.proved() && sol.stats.rank_escalations == 0) {
    constexpr double kAfterRefinement = 0.2, kLoosening = 1.1;  // measured on M3500c, see the header
    warm_->grad_scale =
        sol.stats.certificate_attempts > 1 ? kAfterRefinement : std::min(1.0, kLoosening * warm_->grad_scale);
  }
  refined_ = streaming.grad_tol_rel <= options_.grad_tol_rel && streaming.eta_rel <= options_.eta_rel &&
             (!sol.stats.polished || streaming.polish_grad_tol_rel <= options_.polish_grad_tol_rel);
  return sol;
}

double IncrementalSolver::streaming_grad_tol_rel() const {
  return std::max(options_.grad_tol_rel, warm_->grad_scale * options_.streaming_grad_tol_rel);
}

const Solution& IncrementalSolver::refine(const std::function<bool()>& interrupted) {
  if (!solution_) throw EmptyGraphError("refine() before any solve()");
  if (refined_ || unsolved_ > 0) return *solution_;
  try {
    solve_warm(options_, true, &interrupted);
  } catch (const SolveInterrupted&) {
    return *solution_;  // not refined (solve_warm left the solver as it was)
  }
  refined_ = true;
  return *solution_;
}

ExactnessReport IncrementalSolver::check_exactness(const std::function<bool()>& interrupted) {
  if (!solution_ || unsolved_ > 0) solve();
  const auto stopped = [this] {  // in a solve, dropped
    ExactnessReport r;
    r.interrupted = true;
    r.reason = "interrupted during the refining solve";
    r.solution = *solution_;
    return r;
  };
  refine(interrupted);
  if (!refined_) return stopped();
  // Solved again where the kept matrices (and Y) are of an older graph: the
  // solution was extended trivially since, or a re-ordering of an older
  // graph was adopted.
  if (!is_up_to_date(*warm_->problem, graph_, &warm_->problem->node_order)) {
    try {
      solve_warm(options_, true, &interrupted);
    } catch (const SolveInterrupted&) {
      return stopped();
    }
  }
  const Eigen::MatrixXcd& y = warm_->staircase_y.size() > 0 ? warm_->staircase_y : warm_->y;
  // S's smallest eigenpairs start from the last converged check's, their
  // rows extended to the poses since as Y's are: the graph grew by a few
  // poses, so they are near (M3500c's stream: half the time, see the header).
  Eigen::MatrixXcd start = warm_->exactness_basis;
  const Eigen::Index n = y.rows(), n_old = start.rows();
  const bool warm = n_old > 0 && n_old <= n;
  if (warm) {
    start.conservativeResize(n, Eigen::NoChange);
    warm_->compose_new_rows(n_old, &start);
  }
  Eigen::MatrixXcd basis;
  ExactnessReport report =
      judge_relaxation_exactness(*solution_, y, *warm_->problem, interrupted, warm ? &start : nullptr, &basis);
  if (basis.size() > 0) warm_->exactness_basis = std::move(basis);  // (an interrupted check keeps the last)
  return report;
}

bool IncrementalSolver::reorder_due() const {
  return warm_->reorder && warm_->problem != nullptr && options_.reorder_fill_growth > 0;
}

void IncrementalSolver::try_dissection() {
  if (options_.dissection_flops_per_node <= 0 || warm_->dissection.running() ||
      warm_->flops_per_node_at_order < options_.dissection_flops_per_node)
    return;
  warm_->dissection.start(warm_->problem, NodeOrdering::kNestedDissection);
  ++dissections_tried_;
}

bool IncrementalSolver::prepare(const std::function<bool()>& interrupted) {
  if (warm_->reordering.running()) {
    adopt_reordering(true);
    return true;
  }
  if (!warm_->stepwise) {
    if (!reorder_due()) return false;
    warm_->stepwise.emplace(warm_->problem);
    warm_->stepwise_interrupted = false;
    try_dissection();
  }
  while (!warm_->stepwise->done()) {
    if (interrupted && interrupted()) {
      warm_->stepwise_interrupted = true;
      return true;  // the rest at the next call
    }
    try {
      warm_->stepwise->step();
    } catch (...) {
      warm_->stepwise.reset();  // still due: the next call starts over
      throw;
    }
  }
  warm_->adopt(warm_->stepwise->take());
  warm_->busy = warm_->stepwise_interrupted;
  warm_->stepwise.reset();
  // Called to do all of it (no `interrupted`): also the other method's.
  if (!interrupted) adopt_dissection(true);
  return true;
}

bool IncrementalSolver::prepare_in_background() {
  if (warm_->reordering.running() || !reorder_due()) return false;
  warm_->stepwise.reset();  // the job starts from the newest matrices instead
  warm_->reordering.start(warm_->problem);
  try_dissection();
  return true;
}

bool IncrementalSolver::preparing() const { return warm_->reordering_under_way(); }

bool IncrementalSolver::prepare_due() const { return warm_->reordering_under_way() || reorder_due(); }

// (A failed AMD job leaves the re-ordering due: the next idle moment tries
// again, or a solve orders itself; a failed dissection leaves AMD's order.)
void IncrementalSolver::adopt_reordering(bool wait) { warm_->adopt_from(warm_->reordering, wait); }

void IncrementalSolver::adopt_dissection(bool wait) {
  if (warm_->adopt_from(warm_->dissection, wait)) ++dissection_orders_;
}

std::string IncrementalSolver::take_prepare_error() {
  std::string e;
  e.swap(warm_->prepare_error);
  return e;
}

const Solution& IncrementalSolver::solve_warm(const SolverOptions& options, bool refining,
                                              const std::function<bool()>* interrupted) {
  const Eigen::Index n = static_cast<Eigen::Index>(graph_.num_poses());
  SolveInternals internals;
  Solution sol;
  adopt_reordering(false);  // if one has finished meanwhile (never waits)
  adopt_dissection(false);
  const bool dissected = warm_->ordered_by == NodeOrdering::kNestedDissection;
  const double prepare_seconds = warm_->prepare_seconds;
  // The previous elimination order with new landmarks, then new poses last:
  // a new pose's row of the factor is the etree path of its neighbours, the
  // old rows keep their pattern (no AMD, a fill that grows slowly). Also
  // when a re-ordering is due but running in the background: this solve does
  // not wait for it, nor finish one that prepare() stopped part way.
  SolveHints hints;
  NodeOrder extended;
  if ((!warm_->reorder || warm_->reordering_under_way()) && options.reorder_fill_growth > 0 &&
      warm_->problem != nullptr) {
    extended = warm_->problem->node_order;
    for (std::size_t l = warm_->problem->num_landmarks; l < graph_.num_landmarks(); ++l)
      extended.push_back(landmark_node(l));
    for (std::size_t k = warm_->problem->num_poses; k < graph_.num_poses(); ++k) extended.push_back(static_cast<long>(k));
    hints.node_order = &extended;
    // (Not below kMinExtendedFlopsLimit in all: on small graphs the growth
    // is erratic and a fresh order saves nothing that counts.)
    hints.max_extended_flops_per_entry =
        std::max((1 + options.max_extended_fill_growth) * warm_->fill_at_order,
                 kMinExtendedFlopsLimit / static_cast<double>(GraphPrefix::of(graph_).entries()));
  }
  // Only the new measurements are assembled into the kept matrices (with the
  // extended order; anew with AMD's): in place if nothing else holds them (a
  // re-ordering under way reads its snapshot), so they are handed over and
  // come back with the solve's internals; a solve that throws drops them.
  if (warm_->problem != nullptr && warm_->problem.use_count() == 1 && !warm_->reordering_under_way()) {
    // (C++17's const_pointer_cast copies: the reset hands them over.)
    hints.own_problem = std::const_pointer_cast<ProblemMatrices>(warm_->problem);
    warm_->problem.reset();
  } else {
    hints.problem = warm_->problem;
  }
  hints.connected = true;  // see try_apply
  // Precondition with the last certified solve's S + eta I (plus what is new).
  if (warm_->certified.proved()) hints.previous = &warm_->certified;
  Eigen::MatrixXcd y;
  if (warm_->y.rows() > 0) {  // Y extended to the new poses
    y = warm_->y;
    y.conservativeResize(n, Eigen::NoChange);
    warm_->compose_new_rows(warm_->y.rows(), &y);
    hints.warm_start = &y;
  }
  // The previous map's rotations, extended like Y, to polish from.
  if (warm_->rotations.size() > 0) {
    extend_rotations();
    hints.rotations = &warm_->rotations;
    hints.polish_rounded_too = refining;
  }
  hints.interrupted = interrupted;
  try {
    sol = solve_from(graph_, options, hints, &internals);
  } catch (const SolveInterrupted&) {
    // The matrices are whole (SolveHints::interrupted): kept for the next
    // solve, grown or not. (The rotations extended above stay valid too.)
    warm_->problem = hints.own_problem != nullptr ? std::move(hints.own_problem) : std::move(hints.problem);
    throw;
  }
  warm_->prepare_seconds = 0;
  sol.stats.shifted_preconditioner = internals.used_shifted_preconditioner;
  sol.stats.time_prepare = prepare_seconds;
  sol.stats.dissection_order = dissected && !sol.stats.reordered;
  sol.stats.updated_preconditioner = internals.used_updated_preconditioner;
  warm_->certified = std::move(internals.certified);
  // Factorization cost per graph entry: re-order once it has grown.
  const std::size_t entries = GraphPrefix::of(graph_).entries();
  const double fill = internals.augmented_factor_flops / static_cast<double>(entries);
  if (sol.stats.reordered)  // by AMD (a re-ordering stopped part way is of an older graph: dropped;
                            // a background one is dropped when it is taken)
    warm_->record_order(internals.augmented_factor_flops, entries, graph_.num_poses() + graph_.num_landmarks(),
                        NodeOrdering::kAmd);
  const double growth = warm_->busy ? std::max(options.reorder_fill_growth, options.busy_reorder_fill_growth)
                                    : options.reorder_fill_growth;
  warm_->reorder = fill > (1 + growth) * warm_->fill_at_order;
  warm_->problem = std::move(internals.problem);
  // Return to the lowest rank for the next warm start: keep the leading r0
  // right-singular directions of Y (exact when the relaxation is tight).
  warm_->gap_resolution = internals.gap_resolution;
  Eigen::MatrixXcd& final_y = internals.y;
  const Eigen::Index r0 = std::max(1, options.r0);
  warm_->staircase_y.resize(0, 0);
  if (final_y.cols() > r0) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> eig(final_y.adjoint() * final_y);
    const Eigen::MatrixXcd v = eig.eigenvectors().rightCols(r0).rowwise().reverse();
    warm_->staircase_y = std::move(final_y);
    final_y = warm_->staircase_y * v;
    final_y.rowwise().normalize();
  }
  warm_->y = std::move(final_y);
  warm_->rotations = std::move(internals.rotations);
  solution_ = std::make_unique<Solution>(std::move(sol));
  record_solved_sizes();
  return *solution_;
}

void IncrementalSolver::extend_rotations() {
  const Eigen::Index n_old = warm_->rotations.size();
  warm_->rotations.conservativeResize(static_cast<Eigen::Index>(graph_.num_poses()));
  warm_->compose_new_rows(n_old, &warm_->rotations);
}

void IncrementalSolver::record_solved_sizes() {
  warm_->solved = GraphPrefix::of(graph_);
  unsolved_ = 0;
}

}  // namespace cplslam
