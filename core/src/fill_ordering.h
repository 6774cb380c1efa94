// Fill-reducing orderings for the two factorizations of every solve: Lambda
// (translations and landmarks, DataMatrix) and the augmented matrix
// [[Lambda, Theta], [Theta^H, Q + diag(d)]] (preconditioner and certificate).
//
// Both patterns are the measurement graph with one or two variables per node
// (pose k: c_k and z_k; landmark l: s_l), so one AMD ordering of the graph
// itself (n + n' nodes) serves both: Lambda's ordering is the graph order
// without the anchor c_0, the augmented one lists c_k, z_k together.
// Measured against AMD on each matrix (2026-12-14): augmented factor size
// within -2%..+5% (intel +1.9%, city10000 -1.2%, victoriaPark +3.4%),
// symbolic analysis 2-3x faster (intel 2.0 -> 1.05 ms, city10000 28 -> 13.5
// ms), streaming CSAIL pose by pose 10% fewer instructions.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "cplslam/measurement_graph.h"

namespace cplslam {

struct FillOrderings {
  std::vector<long> beta;       // permutation of Lambda's N rows
  std::vector<long> augmented;  // permutation of the augmented matrix's N + n rows
};

// An elimination order of the graph's nodes: pose k is the entry k >= 0,
// landmark l the entry -1 - l (so that the encoding does not change when the
// graph grows). Every pose and landmark appears once.
using NodeOrder = std::vector<long>;
inline long landmark_node(std::size_t l) { return -1 - static_cast<long>(l); }

// How a node order is computed. AMD is the default everywhere; nested
// dissection (CHOLMOD's, on METIS) gives less fill on city10000 (a large pose
// graph with many loop closures; not on a lattice walked row by row, test_graphs.h)
// and more on every other benchmark, at several times AMD's cost:
// augmented factor flops against AMD's (2026-12-15) city10000 0.82x, kitti_00
// 0.92-1.02x, M3500 1.11-1.29x, intel 1.09-1.29x, victoriaPark 1.51-1.65x,
// cityTrees10000 1.60-1.96x; 54-74 ms on city10000's 10000 nodes against
// AMD's 9-16. So the incremental solver only tries it beside AMD, off its own
// thread, on graphs whose AMD factor is dense per node, and keeps the order
// with fewer flops (SolverOptions::dissection_flops_per_node).
enum class NodeOrdering { kAmd, kNestedDissection };

// AMD on the node graph.
NodeOrder amd_node_order(const MeasurementGraph& graph);
// The same from its edges: pose k is node k, landmark l node num_poses + l
// (an edge may appear more than once).
using NodeEdges = std::vector<std::pair<long, long>>;
NodeOrder amd_node_order(std::size_t num_poses, std::size_t num_landmarks, const NodeEdges& edges);
// Either method on those edges.
NodeOrder node_order(NodeOrdering method, std::size_t num_poses, std::size_t num_landmarks, const NodeEdges& edges);

// Beta rows are [landmarks, poses 1..n-1] as in ProblemMatrices (N = n' + n - 1),
// the augmented rows [beta, z_0..z_{n-1}]. Throws std::invalid_argument if
// `order` is not a permutation of the graph's nodes.
FillOrderings fill_orderings(const MeasurementGraph& graph, const NodeOrder& order);
// The same for a graph of num_poses poses and num_landmarks landmarks.
FillOrderings fill_orderings(std::size_t num_poses, std::size_t num_landmarks, const NodeOrder& order);

}  // namespace cplslam
