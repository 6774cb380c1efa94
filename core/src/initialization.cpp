#include "initialization.h"

#include <cmath>
#include <queue>
#include <stdexcept>
#include <vector>

#include "sparse_cholesky.h"

namespace cplslam {
namespace {

using Complex = std::complex<double>;

struct RotationEdge {
  std::size_t other;
  Complex z;  // rotation taking this pose's frame to other's: z_other = z_this * z
};

std::vector<std::vector<RotationEdge>> rotation_adjacency(const MeasurementGraph& graph) {
  std::vector<std::vector<RotationEdge>> adj(graph.num_poses());
  for (const auto& e : graph.pose_edges()) {
    adj[e.from].push_back({e.to, e.rotation});
    adj[e.to].push_back({e.from, std::conj(e.rotation)});
  }
  return adj;
}

// BFS over pose-pose edges; roots are the first pose of each component.
Eigen::VectorXcd spanning_tree_rotations(const MeasurementGraph& graph, std::vector<bool>* is_root) {
  const auto adj = rotation_adjacency(graph);
  const std::size_t n = graph.num_poses();
  Eigen::VectorXcd z = Eigen::VectorXcd::Zero(static_cast<Eigen::Index>(n));
  std::vector<bool> seen(n, false);
  if (is_root) is_root->assign(n, false);
  for (std::size_t root = 0; root < n; ++root) {
    if (seen[root]) continue;
    seen[root] = true;
    if (is_root) (*is_root)[root] = true;
    z(static_cast<Eigen::Index>(root)) = 1.0;
    std::queue<std::size_t> q;
    q.push(root);
    while (!q.empty()) {
      const std::size_t i = q.front();
      q.pop();
      for (const RotationEdge& e : adj[i]) {
        if (seen[e.other]) continue;
        seen[e.other] = true;
        z(static_cast<Eigen::Index>(e.other)) = z(static_cast<Eigen::Index>(i)) * e.z;
        q.push(e.other);
      }
    }
  }
  return z;
}

}  // namespace

Eigen::VectorXcd odometry_initialization(const MeasurementGraph& graph) {
  return spanning_tree_rotations(graph, nullptr);
}

Eigen::VectorXcd chordal_initialization(const MeasurementGraph& graph) {
  std::vector<bool> is_root;
  Eigen::VectorXcd z_tree = spanning_tree_rotations(graph, &is_root);
  const Eigen::Index n = static_cast<Eigen::Index>(graph.num_poses());
  // Free poses get compact indices; roots are fixed at z = 1.
  std::vector<SpIndex> free_index(static_cast<std::size_t>(n), -1);
  SpIndex nf = 0;
  for (Eigen::Index k = 0; k < n; ++k)
    if (!is_root[static_cast<std::size_t>(k)]) free_index[static_cast<std::size_t>(k)] = nf++;
  if (nf == 0) return z_tree;

  // L_ff z_f = -L_fr z_r (z_r = 1 for every root), with L = L(G~z) assembled
  // edge by edge: kappa on both diagonals, -kappa z~ at (j, i).
  std::vector<Eigen::Triplet<Complex, SpIndex>> t;
  t.reserve(3 * graph.pose_measurements().size());
  Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(nf, 1);
  const auto& edges = graph.pose_edges();
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const PoseMeasurement& m = graph.pose_measurements()[e];
    const std::size_t i = edges[e].from, j = edges[e].to;
    const SpIndex fi = free_index[i], fj = free_index[j];
    const Complex lji = -m.kappa * edges[e].rotation;  // L(j, i); L(i, j) = conj
    if (fi >= 0) t.emplace_back(fi, fi, m.kappa);
    if (fj >= 0) t.emplace_back(fj, fj, m.kappa);
    if (fi >= 0 && fj >= 0) {
      if (fj > fi) t.emplace_back(fj, fi, lji);
      else t.emplace_back(fi, fj, std::conj(lji));
    } else if (fj >= 0) {
      rhs(fj, 0) -= lji;  // z of a root is 1
    } else if (fi >= 0) {
      rhs(fi, 0) -= std::conj(lji);
    }
  }
  ComplexSparse lff(nf, nf);
  lff.setFromTriplets(t.begin(), t.end());
  lff.makeCompressed();
  SparseCholesky<Complex> chol;
  if (!chol.factorize(lff)) return z_tree;  // degenerate weights: fall back
  const Eigen::MatrixXcd zf = chol.solve(rhs);
  Eigen::VectorXcd z(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const SpIndex f = free_index[static_cast<std::size_t>(k)];
    const Complex v = f < 0 ? Complex(1.0) : zf(f, 0);
    const double a = std::abs(v);
    z(k) = a > 1e-12 ? v / a : z_tree(k);
  }
  return z;
}

}  // namespace cplslam
