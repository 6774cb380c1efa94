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

#include "cplslam/measurement_graph.h"
#include "fill_ordering.h"

namespace cplslam {

using SpIndex = long;  // CHOLMOD's SuiteSparse_long
using RealSparse = Eigen::SparseMatrix<double, Eigen::ColMajor, SpIndex>;
using ComplexSparse = Eigen::SparseMatrix<std::complex<double>, Eigen::ColMajor, SpIndex>;

struct ProblemMatrices {
  std::size_t num_poses = 0;      // n
  std::size_t num_landmarks = 0;  // n'
  std::size_t num_beta = 0;       // N = n' + n - 1

  RealSparse lambda_lower;  // N x N, lower triangle of Lambda (reduced)
  ComplexSparse theta;      // N x n
  ComplexSparse q;          // n x n, full Hermitian Q = L(G~z) + Sigma~z
  NodeOrder node_order;     // elimination order of the graph's nodes
  FillOrderings orderings;  // for Lambda's and the augmented factorization, from node_order
  double scale = 1;         // largest diagonal entry of Gamma~, for tolerances

  // Row of beta holding landmark l / pose k's translation (k >= 1).
  std::size_t landmark_row(std::size_t l) const { return l; }
  std::size_t pose_row(std::size_t k) const { return num_landmarks + k - 1; }
};

// Assembles the blocks from the graph (compact indices). Pose 0 is the anchor.
// The factorizations eliminate nodes in `node_order` if given (the
// incremental solver's previous order, new nodes last), else in AMD order.
ProblemMatrices build_problem_matrices(const MeasurementGraph& graph, const NodeOrder* node_order = nullptr);

// The augmented Hermitian matrix
//   K = [[Lambda, Theta], [Theta^H, Q + diag(d)]]     (size N + n)
// whose Schur complement onto z is M + diag(d) (Eq. 14 with a shifted
// rotation block). Used by the Appendix C preconditioner (d = delta) and by the
// certificate (d = eta - lambda). Stored as the upper triangle of P K P^T, P
// the augmented fill-reducing order (orderings.augmented), ready for
// SparseCholesky::analyze_prepermuted. set_shift() rewrites only the diagonal.
class AugmentedMatrix {
 public:
  explicit AugmentedMatrix(const ProblemMatrices& p);
  void set_shift(const Eigen::VectorXd& d);
  const ComplexSparse& permuted_upper() const { return upper_; }
  // Row of P K P^T holding variable i of K ([beta, z]) / z_k.
  SpIndex row(std::size_t i) const { return pinv_[i]; }
  SpIndex rotation_row(std::size_t k) const { return pinv_[num_beta_ + k]; }
  std::size_t num_beta() const { return num_beta_; }

 private:
  ComplexSparse upper_;
  std::vector<SpIndex> pinv_;  // row of variable i of K in P K P^T
  std::size_t num_beta_;
  Eigen::VectorXd q_diagonal_;                 // diag(Q)
  std::vector<SpIndex> z_diagonal_positions_;  // value index of each z diagonal
};

}  // namespace cplslam
