// The blocks of the quadratic form Gamma~ of Eq. (11), with the gauge fixed by
// removing the first pose's translation c_0 (it is set to 0):
//
//   F(beta, z) = beta^H Lambda beta + 2 Re(beta^H Theta z) + z^H Q z     (Eq. 12)
//
// beta = [s_1..s_n', c_1..c_{n-1}] (landmarks first, as in the paper), z the
// unit-complex rotations. Lambda is real SPD for a connected graph, Theta is
// complex sparse and Q = L(G~z) + Sigma~z is complex Hermitian sparse.
#pragma once

#include <Eigen/SparseCore>
#include <complex>
#include <cstddef>
#include <vector>

#include "cholesky_symbolic.h"
#include "cplslam/measurement_graph.h"
#include "fill_ordering.h"
#include "graph_prefix.h"

namespace cplslam {

using SpIndex = long;  // CHOLMOD's SuiteSparse_long
using RealSparse = Eigen::SparseMatrix<double, Eigen::ColMajor, SpIndex>;
using ComplexSparse = Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, SpIndex>;

// Every matrix is stored as the factorizations use it: Lambda and Theta's rows
// in Lambda's fill-reducing order, K (below) permuted by its own. Both orders
// list the variables node by node in ProblemMatrices::node_order, so when
// the order only grows (new nodes last, the incremental solver) the old
// variables keep their rows, and update_problem_matrices() copies the old
// entries and assembles only the new measurements' terms.
// The GraphPrefix fields say which graph (prefix) was assembled.
struct ProblemMatrices : GraphPrefix {
  std::size_t num_beta = 0;  // N = n' + n - 1

  NodeOrder node_order;     // elimination order of the graph's nodes
  FillOrderings orderings;  // for Lambda's and the augmented factorization, from node_order
  std::vector<SpIndex> beta_pinv;       // row of P Lambda P^T holding beta_i (P = orderings.beta)
  std::vector<SpIndex> augmented_pinv;  // row of P K P^T holding variable i of K ([beta, z])

  RealSparse lambda_upper;        // N x N, upper triangle of P Lambda P^T (Lambda reduced)
  ComplexSparse theta;            // N x n, P Theta
  ComplexSparse q;                // n x n, upper triangle of Q = L(G~z) + Sigma~z (rotations unpermuted)
  ComplexSparse augmented_upper;  // upper triangle of P K P^T, K = [[Lambda, Theta], [Theta^H, Q]]
  // Symbolic analyses of lambda_upper and augmented_upper (their factors'
  // column counts), extended rather than redone as the graph grows.
  CholeskySymbolic lambda_symbolic, augmented_symbolic;
  double scale = 1;               // largest diagonal entry of Gamma~, for tolerances
  // The last update kept both symbolic analyses and traced only the new
  // variables' rows (the old columns kept their pattern), instead of
  // analyzing afresh.
  bool symbolic_extended = false;
  // The last update was asked for an order whose augmented factor would have
  // needed more flops than allowed (grow_problem_matrices'
  // max_augmented_flops), and eliminates in AMD's order instead.
  bool fell_back_to_amd = false;

  void swap(ProblemMatrices& other) noexcept;

  // Row of beta (before P) holding landmark l / pose k's translation (k >= 1).
  std::size_t landmark_row(std::size_t l) const { return l; }
  std::size_t pose_row(std::size_t k) const { return num_landmarks + k - 1; }
};

// Assembles the blocks from the graph (compact indices). Pose 0 is the anchor.
// The factorizations eliminate nodes in `node_order` if given (the
// incremental solver's previous order, new nodes last), else in AMD order.
ProblemMatrices build_problem_matrices(const MeasurementGraph& graph, const NodeOrder* node_order = nullptr);

// Brings `problem` up to date with `graph`, eliminating nodes in
// `node_order` (AMD's if null). If `problem` was assembled from a prefix of
// this graph (its first measurements, as an incremental solver's graph
// grows), its entries are kept and only the newer measurements are
// assembled: when `node_order` extends problem->node_order the old variables
// keep their rows, else the kept entries move to the new rows first (cheaper
// than assembling them again). Returns true iff the kept entries were used.
// On an exception `problem` is unchanged.
bool update_problem_matrices(const MeasurementGraph& graph, const NodeOrder* node_order, ProblemMatrices* problem);

// The same into *grown (another object), leaving `old` as it is: what the
// incremental solver does, so that a re-ordering on another thread can keep
// reading the matrices it started from (reordered_problem_matrices).
// If the augmented factor in `node_order` would need more than
// `max_augmented_flops`, the grown matrices eliminate in AMD's order instead
// (grown->fell_back_to_amd); the analysis in `node_order` stops as soon as
// that is known (extend_symbolic), so a burst of measurements appended to an
// old order costs about max_augmented_flops' worth of tracing, not all of
// its fill.
bool grow_problem_matrices(const ProblemMatrices& old, const MeasurementGraph& graph, const NodeOrder* node_order,
                           ProblemMatrices* grown, double max_augmented_flops = kNoFlopsLimit);

// What grow_problem_matrices gives, into `p` itself, when it can be done in
// place: `p` was assembled for a prefix of `graph`, `node_order` extends its
// order, and no new measurement joins two old nodes (so the old columns of
// Lambda, Q and the augmented matrix, all upper triangles with new nodes
// last, keep their pattern: their new entries are appended as new columns,
// and both symbolic analyses extend in place).
// Returns false, `p` unchanged, otherwise (the caller then grows a copy). For
// matrices nobody else reads (IncrementalSolver's, when no re-ordering holds
// them); an exception may leave `p` half grown, to be dropped.
// With `max_augmented_flops` as in grow_problem_matrices (then `p` is grown
// into AMD's order, returning true).
bool grow_problem_matrices_in_place(ProblemMatrices* p, const MeasurementGraph& graph, const NodeOrder* node_order,
                                    double max_augmented_flops = kNoFlopsLimit);

// The median diagonal entry of Gamma~ (Lambda's and Q's): the size of a
// typical variable's weight, which one heavy measurement does not move (the
// largest, ProblemMatrices::scale, follows the heaviest). For the gap's
// resolution (solve_from).
double typical_diagonal(const ProblemMatrices& p);

// Whether update_problem_matrices(graph, node_order, &problem) has nothing to
// do: `problem` was assembled for all of `graph` in `node_order`.
bool is_up_to_date(const ProblemMatrices& problem, const MeasurementGraph& graph, const NodeOrder* node_order);

// AMD on the node graph `p` was assembled from: amd_node_order(graph) for
// that graph, read off p's own matrices (no graph needed).
NodeOrder amd_node_order(const ProblemMatrices& p);
// Either method (fill_ordering.h) on that node graph.
NodeOrder node_order(NodeOrdering method, const ProblemMatrices& p);

// `p` with its nodes eliminated in `order` (a permutation of p's nodes): the
// entries move to their new rows, none is assembled again, and both
// symbolic analyses are redone; what update_problem_matrices gives for that
// order when the graph has nothing new. Reads only `p`, so it can run on
// another thread while the graph grows.
// With analyze = false both symbolic analyses are left empty: the caller
// runs extend_symbolic on lambda_upper and augmented_upper (StepwiseReordering).
ProblemMatrices reordered_problem_matrices(const ProblemMatrices& p, const NodeOrder& order, bool analyze = true);

// The augmented Hermitian matrix
//   K = [[Lambda, Theta], [Theta^H, Q + diag(d)]]     (size N + n)
// whose Schur complement onto z is M + diag(d) (Eq. 14 with a shifted
// rotation block). Used by the Appendix C preconditioner (d = delta) and by the
// certificate (d = eta - lambda). ProblemMatrices::augmented_upper (ready for
// SparseCholesky::analyze_prepermuted) with the shift kept apart, as the
// factorizations of kept analyses take it (no copy of the matrix per solve);
// shifted_upper() writes it in for CHOLMOD's. Refers to `p`'s matrix: `p`
// must outlive permuted_upper() / shifted_upper() (row() and rotation_row()
// need only this object).
class AugmentedMatrix {
 public:
  explicit AugmentedMatrix(const ProblemMatrices& p);
  void set_shift(const Eigen::VectorXd& d);
  const ComplexSparse& permuted_upper() const { return *upper_; }  // without the shift
  // The shift of every row of P K P^T (d on the rotations', 0 elsewhere).
  const Eigen::VectorXd& diagonal_shift() const { return row_shift_; }
  ComplexSparse shifted_upper() const;  // the upper triangle of P K P^T with the shift
  // Row of P K P^T holding variable i of K ([beta, z]) / z_k.
  SpIndex row(std::size_t i) const { return pinv_[i]; }
  SpIndex rotation_row(std::size_t k) const { return pinv_[num_beta_ + k]; }
  std::size_t num_beta() const { return num_beta_; }

 private:
  const ComplexSparse* upper_;
  std::vector<SpIndex> pinv_;  // row of variable i of K in P K P^T (ProblemMatrices::augmented_pinv)
  std::size_t num_beta_;
  Eigen::VectorXd row_shift_;
};

}  // namespace cplslam
