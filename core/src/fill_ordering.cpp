#include "fill_ordering.h"

#include <Eigen/SparseCore>
#include <algorithm>

#include "sparse_cholesky.h"

namespace cplslam {

FillOrderings compute_fill_orderings(const MeasurementGraph& graph) {
  const long n = static_cast<long>(graph.num_poses());
  const long nl = static_cast<long>(graph.num_landmarks());
  const long nb = nl + n - 1;
  // Node graph: pose k is node k, landmark l is node n + l.
  std::vector<Eigen::Triplet<double, long>> t;
  t.reserve(graph.pose_measurements().size() + graph.landmark_measurements().size() +
            static_cast<std::size_t>(n + nl));
  for (long k = 0; k < n + nl; ++k) t.emplace_back(k, k, 1.0);
  for (const PoseMeasurement& m : graph.pose_measurements()) {
    const long i = static_cast<long>(*graph.pose_index(m.from));
    const long j = static_cast<long>(*graph.pose_index(m.to));
    t.emplace_back(std::max(i, j), std::min(i, j), 1.0);
  }
  for (const LandmarkMeasurement& m : graph.landmark_measurements())
    t.emplace_back(n + static_cast<long>(*graph.landmark_index(m.landmark)),
                   static_cast<long>(*graph.pose_index(m.pose)), 1.0);
  Eigen::SparseMatrix<double, Eigen::ColMajor, long> pattern(n + nl, n + nl);
  pattern.setFromTriplets(t.begin(), t.end());
  pattern.makeCompressed();
  const std::vector<long> order = amd_ordering(pattern);

  // Rows as in ProblemMatrices: landmark l -> l, pose k >= 1 -> nl + k - 1,
  // z_k -> nb + k.
  FillOrderings out;
  out.beta.reserve(static_cast<std::size_t>(nb));
  out.augmented.reserve(static_cast<std::size_t>(nb + n));
  for (const long node : order) {
    if (node >= n) {
      out.beta.push_back(node - n);
      out.augmented.push_back(node - n);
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
