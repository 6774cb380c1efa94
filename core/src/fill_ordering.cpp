#include "fill_ordering.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <stdexcept>
#include <string>

#include "sparse_assembly.h"
#include "sparse_cholesky.h"

namespace cplslam {

NodeOrder amd_node_order(const MeasurementGraph& graph) {
  const long n = static_cast<long>(graph.num_poses());
  NodeEdges edges;
  edges.reserve(graph.pose_measurements().size() + graph.landmark_measurements().size());
  for (const auto& e : graph.pose_edges()) edges.emplace_back(static_cast<long>(e.from), static_cast<long>(e.to));
  for (const auto& e : graph.landmark_edges())
    edges.emplace_back(n + static_cast<long>(e.landmark), static_cast<long>(e.pose));
  return amd_node_order(graph.num_poses(), graph.num_landmarks(), edges);
}

NodeOrder amd_node_order(std::size_t num_poses, std::size_t num_landmarks, const NodeEdges& edges) {
  return node_order(NodeOrdering::kAmd, num_poses, num_landmarks, edges);
}

NodeOrder node_order(NodeOrdering method, std::size_t num_poses, std::size_t num_landmarks, const NodeEdges& edges) {
  const long n = static_cast<long>(num_poses);
  const long nodes = n + static_cast<long>(num_landmarks);
  std::vector<Eigen::Triplet<double, long>> t;
  t.reserve(edges.size() + static_cast<std::size_t>(nodes));
  for (long k = 0; k < nodes; ++k) t.emplace_back(k, k, 1.0);
  for (const auto& [a, b] : edges) t.emplace_back(std::max(a, b), std::min(a, b), 1.0);
  Eigen::SparseMatrix<double, Eigen::ColMajor, long> pattern;
  assemble_columns(nodes, nodes, t, &pattern);  // (duplicate edges summed: the same pattern)
  NodeOrder order = method == NodeOrdering::kAmd ? amd_ordering(pattern) : nested_dissection_ordering(pattern);
  for (long& node : order)
    if (node >= n) node = landmark_node(static_cast<std::size_t>(node - n));
  return order;
}

FillOrderings fill_orderings(const MeasurementGraph& graph, const NodeOrder& order) {
  return fill_orderings(graph.num_poses(), graph.num_landmarks(), order);
}

FillOrderings fill_orderings(std::size_t num_poses, std::size_t num_landmarks, const NodeOrder& order) {
  const long n = static_cast<long>(num_poses);
  const long nl = static_cast<long>(num_landmarks);
  const long nb = nl + n - 1;
  if (static_cast<long>(order.size()) != n + nl)
    throw std::invalid_argument("fill_orderings: the node order has " + std::to_string(order.size()) +
                                " entries for " + std::to_string(n + nl) + " nodes");
  std::vector<char> seen(order.size(), 0);
  // Rows as in ProblemMatrices: landmark l -> l, pose k >= 1 -> nl + k - 1,
  // z_k -> nb + k.
  FillOrderings out;
  out.beta.reserve(static_cast<std::size_t>(nb));
  out.augmented.reserve(static_cast<std::size_t>(nb + n));
  for (const long node : order) {
    const long slot = node >= 0 ? node : n - 1 - node;
    if (node >= n || slot >= n + nl || seen[static_cast<std::size_t>(slot)] != 0)
      throw std::invalid_argument("fill_orderings: the node order is not a permutation (node " +
                                  std::to_string(node) + ")");
    seen[static_cast<std::size_t>(slot)] = 1;
    if (node < 0) {
      out.beta.push_back(-1 - node);
      out.augmented.push_back(-1 - node);
      continue;
    }
    if (node > 0) {
      out.beta.push_back(nl + node - 1);
      out.augmented.push_back(nl + node - 1);
    }
    out.augmented.push_back(nb + node);
  }
  return out;
}

}  // namespace cplslam
