#include "problem_matrices.h"

#include "sparse_assembly.h"
#include "sparse_cholesky.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cplslam {
namespace {

using Complex = std::complex<double>;
template <typename T>
using Triplets = std::vector<Eigen::Triplet<T, SpIndex>>;

// The terms of Gamma~ (Eq. 11) that measurements add, already in the stored
// (permuted) coordinates of every matrix.
class Terms {
 public:
  Terms(const ProblemMatrices& layout, std::size_t pose_measurements, std::size_t landmark_measurements)
      : layout_(layout) {
    lambda_.reserve(3 * (pose_measurements + landmark_measurements));
    theta_.reserve(2 * (pose_measurements + landmark_measurements));
    q_.reserve(4 * pose_measurements + landmark_measurements);
    augmented_.reserve(6 * pose_measurements + 4 * landmark_measurements);
  }

  // Structural zeros for a new pose k: on z_k's diagonal, so that every
  // rotation's diagonal entry exists (AugmentedMatrix::shifted_upper writes it),
  // and at Theta(c_k, z_k), which a measurement from k fills. Without the
  // latter the first such measurement (the next pose's odometry) grows an old
  // column of K and the incremental symbolic analysis must start over (it
  // did on all but one of M3500's streamed solves).
  void add_pose_structure(std::size_t k) {
    q_.emplace_back(k, k, 0.0);
    const SpIndex r = rotation(k);
    augmented_.emplace_back(r, r, 0.0);
    add_theta(pose_beta(k), k, 0.0);
  }

  // tau |c_j - c_i - z_i c~|^2 + kappa |z_j - z_i z~|^2.
  void add(const PoseMeasurement& m, std::size_t i, std::size_t j) {
    const Complex ct(m.dx, m.dy);
    const Complex zt = std::polar(1.0, m.dtheta);
    // Laplacian in (c_i, c_j), cross terms with z_i.
    add_laplacian(pose_beta(i), pose_beta(j), m.tau);
    add_theta(pose_beta(j), i, -m.tau * ct);
    add_theta(pose_beta(i), i, m.tau * ct);
    add_q(i, i, m.tau * std::norm(ct));
    // Connection Laplacian L(G~z): Q(j, i) = -kappa z~.
    add_q(i, i, m.kappa);
    add_q(j, j, m.kappa);
    add_q(j, i, -m.kappa * zt);
  }

  // nu |s_l - c_i - z_i s~|^2.
  void add(const LandmarkMeasurement& m, std::size_t i, std::size_t l) {
    const Complex st(m.dx, m.dy);
    const long s = static_cast<long>(layout_.landmark_row(l));
    add_laplacian(pose_beta(i), s, m.nu);
    add_theta(s, i, -m.nu * st);
    add_theta(pose_beta(i), i, m.nu * st);
    add_q(i, i, m.nu * std::norm(st));
  }

  Triplets<double>& lambda() { return lambda_; }
  Triplets<Complex>& theta() { return theta_; }
  Triplets<Complex>& q() { return q_; }
  Triplets<Complex>& augmented() { return augmented_; }

 private:
  // Row of beta for pose k's translation; -1 for the anchor c_0 (Eq. 12 with c_0 = 0).
  long pose_beta(std::size_t k) const { return k == 0 ? -1 : static_cast<long>(layout_.pose_row(k)); }
  SpIndex beta_position(long b) const { return layout_.beta_pinv[static_cast<std::size_t>(b)]; }
  SpIndex augmented_position(long b) const { return layout_.augmented_pinv[static_cast<std::size_t>(b)]; }
  SpIndex rotation(std::size_t k) const { return layout_.augmented_pinv[layout_.num_beta + k]; }

  // Entry (r, c) = v of the Hermitian P K P^T, kept in its upper triangle.
  void add_augmented(SpIndex r, SpIndex c, Complex v) {
    if (r <= c) augmented_.emplace_back(r, c, v);
    else augmented_.emplace_back(c, r, std::conj(v));
  }
  // Weight w on the Laplacian entries of the edge (a, b) of beta rows.
  void add_laplacian(long a, long b, double w) {
    for (const long x : {a, b}) {
      if (x < 0) continue;
      const SpIndex p = beta_position(x);
      lambda_.emplace_back(p, p, w);
      augmented_.emplace_back(augmented_position(x), augmented_position(x), w);
    }
    if (a < 0 || b < 0) return;
    const SpIndex pa = beta_position(a), pb = beta_position(b);
    lambda_.emplace_back(std::min(pa, pb), std::max(pa, pb), -w);
    add_augmented(augmented_position(a), augmented_position(b), -w);
  }
  // Theta(b, k) = v: also K(b, z_k) = v.
  void add_theta(long b, std::size_t k, Complex v) {
    if (b < 0) return;
    theta_.emplace_back(beta_position(b), static_cast<SpIndex>(k), v);
    add_augmented(augmented_position(b), rotation(k), v);
  }
  // Q(a, b) = v (and Q(b, a) = conj(v)), kept in Q's upper triangle.
  void add_q(std::size_t a, std::size_t b, Complex v) {
    if (a <= b) q_.emplace_back(static_cast<SpIndex>(a), static_cast<SpIndex>(b), v);
    else q_.emplace_back(static_cast<SpIndex>(b), static_cast<SpIndex>(a), std::conj(v));
    add_augmented(rotation(a), rotation(b), v);
  }

  const ProblemMatrices& layout_;
  Triplets<double> lambda_;
  Triplets<Complex> theta_, q_, augmented_;
};

// Whether `p` was assembled for a prefix of `graph` (as far as sizes tell).
bool is_prefix(const ProblemMatrices& p, const MeasurementGraph& graph) {
  return p.is_prefix_of(graph) && p.node_order.size() == p.num_poses + p.num_landmarks;
}

// Whether `order` lists p's nodes first, in p's order.
bool extends(const ProblemMatrices& p, const NodeOrder& order) {
  return order.size() >= p.node_order.size() && std::equal(p.node_order.begin(), p.node_order.end(), order.begin());
}

// Where the variables stored at old.orderings' rows go in `now`'s orderings
// (beta and augmented), old.num_poses poses and old.num_landmarks landmarks
// being the first of now's: natural rows [landmarks, poses] shift by the new
// landmarks.
void moved_rows(const ProblemMatrices& old, const ProblemMatrices& now, std::vector<SpIndex>* beta,
                std::vector<SpIndex>* augmented) {
  const SpIndex old_landmarks = static_cast<SpIndex>(old.num_landmarks);
  const SpIndex old_beta = static_cast<SpIndex>(old.num_beta);
  const SpIndex new_landmarks = static_cast<SpIndex>(now.num_landmarks - old.num_landmarks);
  auto natural = [&](SpIndex v) {  // old natural row of K -> new natural row
    if (v < old_landmarks) return v;
    if (v < old_beta) return v + new_landmarks;
    return v - old_beta + static_cast<SpIndex>(now.num_beta);
  };
  beta->resize(old.orderings.beta.size());
  for (std::size_t k = 0; k < beta->size(); ++k)
    (*beta)[k] = now.beta_pinv[static_cast<std::size_t>(natural(old.orderings.beta[k]))];
  augmented->resize(old.orderings.augmented.size());
  for (std::size_t k = 0; k < augmented->size(); ++k)
    (*augmented)[k] = now.augmented_pinv[static_cast<std::size_t>(natural(old.orderings.augmented[k]))];
}

// old's Lambda, Theta and K with their variables in now's rows (a new
// elimination order): entries move, none is summed or recomputed.
void move_kept_entries(const ProblemMatrices& old, const ProblemMatrices& now, RealSparse* lambda,
                       ComplexSparse* theta, ComplexSparse* augmented) {
  const SpIndex big_n = static_cast<SpIndex>(now.num_beta);
  std::vector<SpIndex> beta_rows, augmented_rows;
  moved_rows(old, now, &beta_rows, &augmented_rows);
  permute_symmetric(old.lambda_upper, beta_rows, big_n, lambda);
  permute_symmetric(old.augmented_upper, augmented_rows, big_n + static_cast<SpIndex>(now.num_poses), augmented);
  // Theta's columns (rotations) stay; its rows move and are sorted again.
  const SpIndex nnz = old.theta.nonZeros();
  theta->resize(big_n, old.theta.cols());
  theta->resizeNonZeros(nnz);
  std::copy(old.theta.outerIndexPtr(), old.theta.outerIndexPtr() + old.theta.cols() + 1, theta->outerIndexPtr());
  std::copy(old.theta.valuePtr(), old.theta.valuePtr() + nnz, theta->valuePtr());
  SpIndex* rows = theta->innerIndexPtr();
  for (SpIndex k = 0; k < nnz; ++k) rows[k] = beta_rows[static_cast<std::size_t>(old.theta.innerIndexPtr()[k])];
  for (SpIndex c = 0; c < theta->outerSize(); ++c)
    sort_column_rows(theta->outerIndexPtr()[c], theta->outerIndexPtr()[c + 1], rows, theta->valuePtr());
}

// (old + terms) into *out, where `old` (possibly smaller, or empty) holds
// the leading rows and columns; returns the first column of `old` whose
// pattern grew (see add_compressed).
template <typename Scalar>
SpIndex add_terms(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SpIndex>& old, SpIndex rows, SpIndex cols,
                  const Triplets<Scalar>& terms, Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SpIndex>* out) {
  if (old.nonZeros() == 0) {
    assemble_columns(rows, cols, terms, out);
    return 0;
  }
  Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SpIndex> added;
  assemble_columns(rows, cols, terms, &added);
  return add_compressed(old, added, out);
}

// The symbolic analysis of `upper` into *out: `kept` extended if upper's
// leading `unchanged` columns have kept's pattern and kept covers no more
// (then *extended is true), else anew. Returns false, as soon as known, if
// the factor would need more than `max_flops` (extend_symbolic).
template <typename Scalar>
bool analysis_of(const Eigen::SparseMatrix<Scalar, Eigen::ColMajor, SpIndex>& upper, const CholeskySymbolic& kept,
                 SpIndex unchanged, CholeskySymbolic* out, bool* extended_out, double max_flops = kNoFlopsLimit) {
  const bool extended = kept.size() > 0 && static_cast<SpIndex>(kept.size()) <= unchanged;
  *extended_out = extended;
  *out = CholeskySymbolic{};
  if (extended) {
    // Room for the rows traced next, so that they need no second copy.
    for (auto [to, from] : {std::pair{&out->row_columns, &kept.row_columns}, std::pair{&out->row_offsets, &kept.row_offsets}}) {
      to->reserve(from->size() + from->size() / 4 + 64);
      *to = *from;
    }
    out->parent = kept.parent;
    out->column_counts = kept.column_counts;
    out->row_start = kept.row_start;
  }
  return extend_symbolic(upper, out, max_flops);
}

// f(d) for each diagonal entry d of Gamma~ (Lambda's, then Q's).
template <typename F>
void for_each_diagonal_entry(const ProblemMatrices& p, F f) {
  auto visit = [&f](const auto& m) {
    for (SpIndex c = 0; c < m.outerSize(); ++c)
      for (typename std::decay_t<decltype(m)>::InnerIterator it(m, c); it; ++it)
        if (it.row() == c) f(std::real(it.value()));
  };
  visit(p.lambda_upper);
  visit(p.q);
}

// The largest diagonal entry of Gamma~, for tolerances.
double diagonal_scale(const ProblemMatrices& p) {
  double scale = 0;
  for_each_diagonal_entry(p, [&scale](double d) { scale = std::max(scale, d); });
  return scale > 0 ? scale : 1.0;
}

// p's sizes, measurement counts and orderings for `graph` eliminated in
// `order` (no matrices): what the new terms' coordinates depend on.
void lay_out(const MeasurementGraph& graph, NodeOrder order, ProblemMatrices* p) {
  p->num_poses = graph.num_poses();
  p->num_landmarks = graph.num_landmarks();
  p->num_beta = p->num_landmarks + p->num_poses - 1;
  p->num_pose_measurements = graph.pose_measurements().size();
  p->num_landmark_measurements = graph.landmark_measurements().size();
  p->node_order = std::move(order);
  p->orderings = fill_orderings(graph, p->node_order);
  p->beta_pinv = inverse_permutation(p->orderings.beta);
  p->augmented_pinv = inverse_permutation(p->orderings.augmented);
}

// Exchanges what lay_out() sets (the same fields: keep both lists in step)
// between a and b, leaving their matrices and symbolic analyses as they are.
void swap_layout(ProblemMatrices& a, ProblemMatrices& b) noexcept {
  std::swap(static_cast<GraphPrefix&>(a), static_cast<GraphPrefix&>(b));
  std::swap(a.num_beta, b.num_beta);
  a.node_order.swap(b.node_order);
  a.orderings.beta.swap(b.orderings.beta);
  a.orderings.augmented.swap(b.orderings.augmented);
  a.beta_pinv.swap(b.beta_pinv);
  a.augmented_pinv.swap(b.augmented_pinv);
}

// The terms of what `graph` has beyond its prefix `old` (new poses'
// structural zeros, new measurements), in `layout`'s coordinates.
Terms new_terms(const GraphPrefix& old, const MeasurementGraph& graph, const ProblemMatrices& layout) {
  const auto& pm = graph.pose_measurements();
  const auto& lm = graph.landmark_measurements();
  Terms terms(layout, pm.size() - old.num_pose_measurements, lm.size() - old.num_landmark_measurements);
  for (std::size_t k = old.num_poses; k < graph.num_poses(); ++k) terms.add_pose_structure(k);
  for (std::size_t e = old.num_pose_measurements; e < pm.size(); ++e)
    terms.add(pm[e], *graph.pose_index(pm[e].from), *graph.pose_index(pm[e].to));
  for (std::size_t e = old.num_landmark_measurements; e < lm.size(); ++e)
    terms.add(lm[e], *graph.pose_index(lm[e].pose), *graph.landmark_index(lm[e].landmark));
  return terms;
}

}  // namespace

double typical_diagonal(const ProblemMatrices& p) {
  std::vector<double> d;
  d.reserve(static_cast<std::size_t>(p.lambda_upper.cols() + p.q.cols()));
  for_each_diagonal_entry(p, [&d](double v) { d.push_back(v); });
  if (d.empty()) return p.scale;
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid > 0 ? *mid : p.scale;
}

ProblemMatrices build_problem_matrices(const MeasurementGraph& graph, const NodeOrder* node_order) {
  ProblemMatrices p;
  update_problem_matrices(graph, node_order, &p);
  return p;
}

bool is_up_to_date(const ProblemMatrices& problem, const MeasurementGraph& graph, const NodeOrder* node_order) {
  // (node_order then equals problem.node_order: it extends it and has as many nodes)
  return is_prefix(problem, graph) && node_order != nullptr && extends(problem, *node_order) &&
         problem.num_poses == graph.num_poses() && problem.num_landmarks == graph.num_landmarks() &&
         problem.num_pose_measurements == graph.pose_measurements().size() &&
         problem.num_landmark_measurements == graph.landmark_measurements().size();
}

namespace {

// `p`, assembled for all of `graph` but in an order whose augmented factor
// would need more flops than allowed (its analyses stopped part way), moved
// into AMD's order (no entry assembled again) and analyzed.
void grow_in_amd_order_instead(const MeasurementGraph& graph, ProblemMatrices* p) {
  p->lambda_symbolic = CholeskySymbolic{};
  p->augmented_symbolic = CholeskySymbolic{};
  ProblemMatrices fresh;
  grow_problem_matrices(*p, graph, nullptr, &fresh, kNoFlopsLimit);
  fresh.fell_back_to_amd = true;
  p->swap(fresh);
}

}  // namespace

bool update_problem_matrices(const MeasurementGraph& graph, const NodeOrder* node_order, ProblemMatrices* problem) {
  if (is_up_to_date(*problem, graph, node_order)) return true;
  ProblemMatrices grown;
  const bool reused = grow_problem_matrices(*problem, graph, node_order, &grown, kNoFlopsLimit);
  problem->swap(grown);  // (no-throw)
  return reused;
}

bool grow_problem_matrices(const ProblemMatrices& old_problem, const MeasurementGraph& graph,
                           const NodeOrder* node_order, ProblemMatrices* grown, double max_augmented_flops) {
  if (grown == &old_problem) throw std::logic_error("grow_problem_matrices: `grown` must be another object");
  const bool reuse = is_prefix(old_problem, graph);
  const bool extend = reuse && node_order != nullptr && extends(old_problem, *node_order);
  ProblemMatrices p;
  lay_out(graph, node_order != nullptr ? *node_order : amd_node_order(graph), &p);
  const SpIndex big_n = static_cast<SpIndex>(p.num_beta);
  const SpIndex sn = static_cast<SpIndex>(p.num_poses);
  const ProblemMatrices empty;
  const ProblemMatrices& old = reuse ? old_problem : empty;
  // The kept entries, in the new order's rows: as they are if it extends
  // the old one (old variables keep their rows), else moved (no arithmetic).
  RealSparse moved_lambda;
  ComplexSparse moved_theta, moved_augmented;
  const RealSparse* lambda0 = &old.lambda_upper;
  const ComplexSparse* theta0 = &old.theta;
  const ComplexSparse* augmented0 = &old.augmented_upper;
  if (reuse && !extend) {
    move_kept_entries(old, p, &moved_lambda, &moved_theta, &moved_augmented);
    lambda0 = &moved_lambda;
    theta0 = &moved_theta;
    augmented0 = &moved_augmented;
  }

  Terms terms = new_terms(old, graph, p);
  const SpIndex lambda_unchanged = add_terms(*lambda0, big_n, big_n, terms.lambda(), &p.lambda_upper);
  add_terms(*theta0, big_n, sn, terms.theta(), &p.theta);
  add_terms(old.q, sn, sn, terms.q(), &p.q);
  const SpIndex augmented_unchanged =
      add_terms(*augmented0, big_n + sn, big_n + sn, terms.augmented(), &p.augmented_upper);
  // Only rows of L for the new variables are traced if the old ones keep
  // their rows and pattern (a new pose's measurements to old ones, not a
  // late loop closure between two old poses).
  // The augmented analysis first: in an order that fills too much it stops
  // early, and these matrices (for all of the graph) are moved into AMD's.
  // (Lambda's factor is bounded by K's: same node order, a sub-pattern.)
  const CholeskySymbolic none;
  bool lambda_extended = false, augmented_extended = false;
  const double max_flops = node_order != nullptr ? max_augmented_flops : kNoFlopsLimit;
  if (!analysis_of(p.augmented_upper, extend ? old.augmented_symbolic : none, augmented_unchanged,
                   &p.augmented_symbolic, &augmented_extended, max_flops)) {
    grow_in_amd_order_instead(graph, &p);
    grown->swap(p);
    return reuse;
  }
  analysis_of(p.lambda_upper, extend ? old.lambda_symbolic : none, lambda_unchanged, &p.lambda_symbolic,
              &lambda_extended);
  p.symbolic_extended = lambda_extended && augmented_extended;
  p.scale = diagonal_scale(p);
  grown->swap(p);
  return reuse;
}

bool grow_problem_matrices_in_place(ProblemMatrices* p, const MeasurementGraph& graph, const NodeOrder* node_order,
                                    double max_augmented_flops) {
  if (p->num_poses == 0 || node_order == nullptr || !is_prefix(*p, graph) || !extends(*p, *node_order))
    return false;
  // The grown layout (sizes and orderings, O(n)): the new terms' coordinates.
  ProblemMatrices layout;
  lay_out(graph, *node_order, &layout);
  Terms terms = new_terms(*p, graph, layout);
  const SpIndex big_n = static_cast<SpIndex>(layout.num_beta);
  const SpIndex sn = static_cast<SpIndex>(layout.num_poses);
  const auto lambda_terms = summed_terms(terms.lambda());
  const auto augmented_terms = summed_terms(terms.augmented());
  const auto q_terms = summed_terms(terms.q());
  // A measurement between two old nodes adds to an old column's pattern: the
  // copying grow then (it also starts the symbolic analyses over).
  if (!fits_in_place(p->lambda_upper, big_n, big_n, lambda_terms) ||
      !fits_in_place(p->augmented_upper, big_n + sn, big_n + sn, augmented_terms) ||
      !fits_in_place(p->q, sn, sn, q_terms))
    return false;
  // Theta gains entries in old columns (an old pose's rotation with a new
  // translation): merged into new arrays.
  ComplexSparse theta;
  add_terms(p->theta, big_n, sn, terms.theta(), &theta);
  add_in_place(&p->lambda_upper, big_n, big_n, lambda_terms);
  add_in_place(&p->augmented_upper, big_n + sn, big_n + sn, augmented_terms);
  add_in_place(&p->q, sn, sn, q_terms);
  p->theta.swap(theta);
  swap_layout(layout, *p);  // (layout is dropped)
  // The old columns kept their pattern: only the new rows of L are traced
  // (the augmented ones first, as in grow_problem_matrices).
  if (!extend_symbolic(p->augmented_upper, &p->augmented_symbolic, max_augmented_flops)) {
    grow_in_amd_order_instead(graph, p);
    return true;
  }
  extend_symbolic(p->lambda_upper, &p->lambda_symbolic);
  p->symbolic_extended = true;
  p->fell_back_to_amd = false;
  // Diagonals only grow (every weight is positive): the scale is the old one
  // or a diagonal the new terms touched.
  double most = 0;
  for (const auto& t : lambda_terms)
    if (t.row() == t.col()) most = std::max(most, p->lambda_upper.coeff(t.row(), t.col()));
  for (const auto& t : q_terms)
    if (t.row() == t.col()) most = std::max(most, std::real(p->q.coeff(t.row(), t.col())));
  p->scale = std::max(p->scale, most);
  return true;
}

NodeOrder amd_node_order(const ProblemMatrices& p) { return node_order(NodeOrdering::kAmd, p); }

NodeOrder node_order(NodeOrdering method, const ProblemMatrices& p) {
  // The node graph of amd_node_order(graph) (pose k is node k, landmark l
  // node n + l, an edge per measured pair), from Q (every pose pair: the
  // connection Laplacian) and Theta's landmark rows (every sighting).
  const SpIndex n = static_cast<SpIndex>(p.num_poses);
  const SpIndex nl = static_cast<SpIndex>(p.num_landmarks);
  NodeEdges edges;
  edges.reserve(static_cast<std::size_t>(p.q.nonZeros() + p.theta.nonZeros()));
  for (SpIndex c = 0; c < p.q.outerSize(); ++c)
    for (ComplexSparse::InnerIterator it(p.q, c); it; ++it)
      if (it.row() < c) edges.emplace_back(c, it.row());
  for (SpIndex c = 0; c < p.theta.outerSize(); ++c)
    for (ComplexSparse::InnerIterator it(p.theta, c); it; ++it) {
      const SpIndex beta = p.orderings.beta[static_cast<std::size_t>(it.row())];
      if (beta < nl) edges.emplace_back(n + beta, c);
    }
  return node_order(method, p.num_poses, p.num_landmarks, edges);
}

ProblemMatrices reordered_problem_matrices(const ProblemMatrices& old, const NodeOrder& order, bool analyze) {
  ProblemMatrices p;
  static_cast<GraphPrefix&>(p) = old;
  p.num_beta = old.num_beta;
  p.node_order = order;
  p.orderings = fill_orderings(old.num_poses, old.num_landmarks, order);
  p.beta_pinv = inverse_permutation(p.orderings.beta);
  p.augmented_pinv = inverse_permutation(p.orderings.augmented);
  move_kept_entries(old, p, &p.lambda_upper, &p.theta, &p.augmented_upper);
  p.q = old.q;
  if (analyze) {
    extend_symbolic(p.lambda_upper, &p.lambda_symbolic);
    extend_symbolic(p.augmented_upper, &p.augmented_symbolic);
  }
  p.scale = old.scale;
  return p;
}

void ProblemMatrices::swap(ProblemMatrices& other) noexcept {
  swap_layout(*this, other);
  lambda_upper.swap(other.lambda_upper);
  theta.swap(other.theta);
  q.swap(other.q);
  augmented_upper.swap(other.augmented_upper);
  std::swap(lambda_symbolic, other.lambda_symbolic);
  std::swap(augmented_symbolic, other.augmented_symbolic);
  std::swap(scale, other.scale);
  std::swap(symbolic_extended, other.symbolic_extended);
  std::swap(fell_back_to_amd, other.fell_back_to_amd);
}

AugmentedMatrix::AugmentedMatrix(const ProblemMatrices& p)
    : upper_(&p.augmented_upper),
      pinv_(p.augmented_pinv),
      num_beta_(p.num_beta),
      row_shift_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p.num_beta + p.num_poses))) {}

void AugmentedMatrix::set_shift(const Eigen::VectorXd& d) {
  if (static_cast<std::size_t>(d.size()) + num_beta_ != pinv_.size())
    throw std::logic_error("AugmentedMatrix::set_shift: " + std::to_string(d.size()) + " shifts for " +
                           std::to_string(pinv_.size() - num_beta_) + " rotations");
  for (Eigen::Index k = 0; k < d.size(); ++k) row_shift_(rotation_row(static_cast<std::size_t>(k))) = d(k);
}

ComplexSparse AugmentedMatrix::shifted_upper() const {
  ComplexSparse out = *upper_;
  for (SpIndex col = 0; col < out.outerSize(); ++col) {
    if (row_shift_(col) == 0) continue;
    // Upper triangle, sorted: the diagonal is the last entry of its column
    // (every rotation has one, see Terms::add_pose_structure).
    const SpIndex at = out.outerIndexPtr()[col + 1] - 1;
    if (at < out.outerIndexPtr()[col] || out.innerIndexPtr()[at] != col)
      throw std::logic_error("AugmentedMatrix: a rotation has no diagonal entry");
    out.valuePtr()[at] += row_shift_(col);
  }
  return out;
}

}  // namespace cplslam
