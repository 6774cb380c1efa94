// Incremental certified solving: measurements arrive one at a time or in
// batches; solve() re-solves the grown graph, warm-started from the previous
// certified solution. No transport here (see daemon/ for LCM).
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <variant>

#include "cplslam/measurement_graph.h"
#include "cplslam/relaxation_exactness.h"
#include "cplslam/solver.h"

namespace cplslam {

class IncrementalSolver {
 public:
  // Throws InvalidOptionsError on options check_options() rejects.
  explicit IncrementalSolver(SolverOptions options = {});
  ~IncrementalSolver();
  IncrementalSolver(const IncrementalSolver&) = delete;
  IncrementalSolver& operator=(const IncrementalSolver&) = delete;

  // Adds a measurement. Validation errors throw InvalidMeasurementError and
  // leave the solver unchanged. A measurement naming no pose that is already
  // in the graph waits (in arrival order) until one of its poses appears; it is
  // never dropped or reordered. The very first pose measurement starts the graph.
  void add(const PoseMeasurement& m);
  void add(const LandmarkMeasurement& m);

  // Measurements waiting for a pose to connect them to the graph.
  std::size_t num_pending() const { return pending_.size(); }
  // Measurements in the graph that the last solve() did not include yet.
  std::size_t num_unsolved() const { return unsolved_; }
  bool has_solution() const { return static_cast<bool>(solution_); }

  // Re-solves the graph of all applied measurements and certifies the result.
  // When the update since the last solve only added leaf poses (each new pose
  // has exactly the one measurement that introduced it) and first sightings
  // of new landmarks, the previous optimum extends by composition with zero
  // new residual and the previous certificate stays a proof: the new dual
  // matrix is S (+) 0 plus the new edges' connection Laplacians, which are
  // PSD. Then no solve is run (stats.trivial_extension). An uncertified
  // solution extends the same way and stays uncertified (the leaves cannot
  // make the relaxation tighter): only an update that closes a loop or
  // re-observes a landmark is solved again.
  // Throws EmptyGraphError when nothing has been applied yet.
  const Solution& solve();
  // solve() stops the trust region at SolverOptions::streaming_grad_tol_rel;
  // every solution is still certified or says it is not, but F may sit above
  // the batch solver's by up to the certified gap (measured at 5e-2: <= 3.9e-8
  // relative). refine() re-solves the same graph at grad_tol_rel, warm-started
  // (about one solve's cost), so that F equals the batch solver's: call it
  // when no measurement is waiting. A no-op (returning the current solution)
  // if the graph has measurements solve() has not seen yet, or the solution is
  // refined already (trivial extensions of a certified map keep it refined,
  // of an uncertified one not). Throws EmptyGraphError before the first solve().
  // Where rounding does not reach the bound (a relaxation that is not tight),
  // solves polish on (QP) from the previous map's rotations if those are
  // better; refine() polishes from the rounded solution too, as the batch
  // solver does, and keeps the lower F: on all 1296 uncertified maps of
  // M3500c's stream its F is then the batch solver's (at most 9e-15 relative
  // above; from the previous rotations alone up to 8.6e-4 above, at 603 poses).
  // `interrupted`, if given, is asked between the trust regions' inner
  // iterations (one M product and one preconditioner solve apart) and
  // between a saddle's Lanczos products (not during a factorization): once it returns true the
  // refine stops and drops what it computed, and the solution (returned) and
  // is_refined() stay as they were: a later refine() starts over.
  const Solution& refine(const std::function<bool()>& interrupted = {});
  bool is_refined() const { return refined_; }
  // Why a map is not certified: whether the SDP relaxation is exact on the
  // graph (cplslam/relaxation_exactness.h, the same verdict and evidence as
  // check_relaxation_exactness), from the staircase's final Y of the refined
  // solve: solve()s first if measurements are unsolved, refine()s, and
  // solves at the batch tolerance once more only if the map was extended
  // trivially since (or its matrices were replaced by a re-ordering of an
  // older graph). The check itself is S's smallest eigenpairs through one
  // factorization, by a block iteration that starts from the last converged
  // check's Ritz vectors (rows for the poses since composed as Y's): on all
  // 1296 uncertified maps of M3500c's stream (599-1911 poses), each checked,
  // median 12.4-12.5 ms, max 40-49 ms (two runs; CPLSLAM_REFINE_UNCERTIFIED of
  // time_incremental), 23.8 ms and 48 from random vectors, with the same
  // verdicts and S's eigenvalues to 1e-6; against their refine()'s median
  // 12-14 ms, max 41-71 ms (it polishes twice there, see refine()). The
  // report's solution is solution(). `interrupted`, if given, is asked
  // between the eigen-solver's iterations (a few ms apart at M3500c's size)
  // and during the solves before them, as refine() asks it: once it returns
  // true the check stops, report.interrupted (cplslamd passes "a measurement
  // is queued"); solves it stopped are dropped, as refine()'s.
  ExactnessReport check_exactness(const std::function<bool()>& interrupted = {});
  // The gradient tolerance (relative, as SolverOptions::grad_tol_rel) the
  // next solve() after a proved solve stops its first pass at: at most
  // streaming_grad_tol_rel, 5x tighter after a solve whose first certificate
  // attempt failed (the pass needed a refinement), then loosened by 10% per
  // solve that passes at once. A graph whose multipliers need more accuracy
  // than that tolerance gives (noisy data: F large against the Hessian's
  // curvature) would otherwise pay for a failed factorization and a pass
  // 100x tighter than needed on most solves (M3500c: 1279 attempts in 691
  // proved solves after its non-tight prefixes; with this 769, and the trust
  // region's inner iterations there -23%); streams that pass at once keep
  // streaming_grad_tol_rel and are solved exactly as before.
  double streaming_grad_tol_rel() const;
  // Does now the work the next solve() would otherwise start with: once the
  // kept elimination order's fill has grown (SolverOptions::
  // reorder_fill_growth), a fresh AMD order, the kept matrices moved into it
  // and their symbolic analyses. Returns whether there was such work (also
  // when it waited for prepare_in_background's). The solution, and what the
  // next solve() returns, are unchanged by it (but for rounding, when it
  // keeps a nested dissection order that needs fewer flops,
  // SolverOptions::dissection_flops_per_node: without `interrupted` it waits
  // for that too, else a later solve takes it once ready). With `interrupted`, asked
  // between the re-ordering's steps (a few hundred microseconds each at
  // intel's size), it stops as soon as that returns true and goes on at the
  // next call; solves meanwhile keep the current order (cplslamd passes
  // "a measurement is queued", so that an idle re-ordering delays the next
  // solve by at most one step).
  bool prepare(const std::function<bool()>& interrupted = {});
  // Whether prepare() would find work: a re-ordering is due, stopped part
  // way, or running in the background.
  bool prepare_due() const;
  // The same on another thread, returning at once (true if it started one):
  // cplslamd calls it once the queue is empty after a map. A solve() while it
  // runs does not wait: it goes on with the current order and takes the
  // re-ordered matrices at the first solve after they are ready (they are of
  // the graph as it was when started; the measurements since are assembled
  // into them then, as after any solve). A failure (an exception on that
  // thread) is kept for take_prepare_error() and leaves the re-ordering due.
  bool prepare_in_background();
  // A re-ordering was started (in the background, or by a prepare() that
  // stopped part way) and not yet taken by a solve.
  bool preparing() const;
  // The message of the last background re-ordering that failed since the
  // last call ("" if none), and forgets it.
  std::string take_prepare_error();
  // How many nested dissection orders were computed, and how many of them
  // kept instead of AMD's (SolverOptions::dissection_flops_per_node).
  std::size_t dissections_tried() const { return dissections_tried_; }
  std::size_t dissection_orders() const { return dissection_orders_; }
  const Solution& solution() const { return *solution_; }
  const MeasurementGraph& graph() const { return graph_; }

 private:
  using Pending = std::variant<PoseMeasurement, LandmarkMeasurement>;
  bool try_apply(const Pending& m);
  void drain_pending();
  bool update_is_trivial() const;
  void extend_trivially();
  void extend_rotations();  // WarmStart::rotations to every pose of the graph
  void record_solved_sizes();
  bool reorder_due() const;  // the kept order's fill grew (SolverOptions::reorder_fill_growth)
  void adopt_reordering(bool wait);  // takes a finished (or, waiting, the running) background one
  // Starts nested dissection of the kept matrices beside their AMD
  // re-ordering if the current order is dense enough per node
  // (SolverOptions::dissection_flops_per_node) and none is running.
  void try_dissection();
  void adopt_dissection(bool wait);  // as adopt_reordering, if it needs fewer flops than AMD's
  // Runs the staircase on the whole graph from the previous Y (extended to new
  // poses) with `options`, and keeps its solution and final Y.
  // `refining`: to the batch solver's F (SolveHints::polish_rounded_too).
  // Throws SolveInterrupted once `interrupted` (if any) returns true, the
  // solver as it was before (but for a re-ordering adopted, as solves do).
  const Solution& solve_warm(const SolverOptions& options, bool refining = false,
                             const std::function<bool()>* interrupted = nullptr);

  SolverOptions options_;
  MeasurementGraph graph_;
  std::deque<Pending> pending_;
  std::size_t unsolved_ = 0;
  std::unique_ptr<Solution> solution_;
  bool refined_ = false;  // the solution was solved at grad_tol_rel
  std::size_t dissections_tried_ = 0, dissection_orders_ = 0;
  struct WarmStart;
  std::unique_ptr<WarmStart> warm_;
};

}  // namespace cplslam
