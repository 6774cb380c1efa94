// Id compaction, validation and connectivity of the pose/landmark graph.
#include "cplslam/measurement_graph.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "cplslam/errors.h"

namespace cplslam {
namespace {

void require_finite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw InvalidMeasurementError(std::string("non-finite value in ") + name);
  }
}

// Capacity for one more element, growing geometrically (reserve(size + 1)
// would reallocate on every append).
template <typename T>
void make_room(std::vector<T>* v) {
  if (v->size() == v->capacity()) v->reserve(2 * v->size() + 16);
}

// Union-find with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }
  std::size_t size_of_root(std::size_t root) const { return size_[root]; }

 private:
  std::vector<std::size_t> parent_;
  std::vector<std::size_t> size_;
};

struct Component {
  std::size_t size;
  std::size_t first_node;  // smallest node index: poses first, then landmarks
};

// Components of the union graph; node k < n_poses is pose k, else landmark k - n_poses.
std::vector<Component> components(const MeasurementGraph& g) {
  const std::size_t np = g.num_poses(), nl = g.num_landmarks();
  DisjointSets sets(np + nl);
  for (const auto& e : g.pose_edges()) sets.unite(e.from, e.to);
  for (const auto& e : g.landmark_edges()) sets.unite(e.pose, np + e.landmark);
  std::vector<Component> out;
  for (std::size_t k = 0; k < np + nl; ++k) {
    if (sets.find(k) == k) out.push_back({sets.size_of_root(k), k});
  }
  // Largest first; ties by first appearance so the order is deterministic.
  std::sort(out.begin(), out.end(), [](const Component& a, const Component& b) {
    return a.size != b.size ? a.size > b.size : a.first_node < b.first_node;
  });
  return out;
}

}  // namespace

void MeasurementGraph::add_pose_measurement(const PoseMeasurement& m) {
  // Validate everything before touching the graph, so a rejected
  // measurement leaves it unchanged.
  if (m.from == m.to) throw InvalidMeasurementError("self-loop on pose " + std::to_string(m.from));
  require_finite(m.dx, "dx");
  require_finite(m.dy, "dy");
  require_finite(m.dtheta, "dtheta");
  require_weight_in_range(m.kappa, "kappa");
  require_weight_in_range(m.tau, "tau");
  make_room(&pose_meas_);  // (no throw after interning)
  make_room(&pose_edges_);
  const std::size_t from = intern_pose(m.from);
  const std::size_t to = intern_pose(m.to);
  pose_meas_.push_back(m);
  pose_edges_.push_back({from, to, std::polar(1.0, m.dtheta)});
}

void MeasurementGraph::add_landmark_measurement(const LandmarkMeasurement& m) {
  require_finite(m.dx, "dx");
  require_finite(m.dy, "dy");
  require_weight_in_range(m.nu, "nu");
  make_room(&landmark_meas_);
  make_room(&landmark_edges_);
  const std::size_t pose = intern_pose(m.pose);
  const std::size_t landmark = intern_landmark(m.landmark);
  landmark_meas_.push_back(m);
  landmark_edges_.push_back({pose, landmark});
}

void MeasurementGraph::set_pose_guess(PoseId id, const Pose2& pose) {
  require_finite(pose.x, "x");
  require_finite(pose.y, "y");
  require_finite(pose.theta, "theta");
  if (!pose_guess_.emplace(id, pose).second) {
    throw InvalidMeasurementError("duplicate initial guess for pose " + std::to_string(id));
  }
}

void MeasurementGraph::set_landmark_guess(LandmarkId id, const Point2& position) {
  require_finite(position.x, "x");
  require_finite(position.y, "y");
  if (!landmark_guess_.emplace(id, position).second) {
    throw InvalidMeasurementError("duplicate initial guess for landmark " + std::to_string(id));
  }
}

std::optional<std::size_t> MeasurementGraph::pose_index(PoseId id) const {
  const auto it = pose_index_.find(id);
  if (it == pose_index_.end()) return std::nullopt;
  return it->second;
}

std::optional<std::size_t> MeasurementGraph::landmark_index(LandmarkId id) const {
  const auto it = landmark_index_.find(id);
  if (it == landmark_index_.end()) return std::nullopt;
  return it->second;
}

std::size_t MeasurementGraph::intern_pose(PoseId id) {
  const auto [it, inserted] = pose_index_.emplace(id, pose_ids_.size());
  if (inserted) pose_ids_.push_back(id);
  return it->second;
}

std::size_t MeasurementGraph::intern_landmark(LandmarkId id) {
  const auto [it, inserted] = landmark_index_.emplace(id, landmark_ids_.size());
  if (inserted) landmark_ids_.push_back(id);
  return it->second;
}

std::vector<std::size_t> MeasurementGraph::component_sizes() const {
  std::vector<std::size_t> sizes;
  for (const Component& c : components(*this)) sizes.push_back(c.size);
  return sizes;
}

void MeasurementGraph::check_solvable() const {
  if (num_poses() == 0) throw EmptyGraphError("graph is empty: no pose measurements");
  const std::vector<Component> comps = components(*this);
  if (comps.size() <= 1) return;

  // Name every size (up to a limit, so a graph of isolated nodes stays
  // readable), then show one node cut off from the largest component.
  constexpr std::size_t kMaxListed = 20;
  auto node_name = [this](std::size_t node) {
    return node < num_poses() ? "pose " + std::to_string(pose_ids_[node])
                              : "landmark " + std::to_string(landmark_ids_[node - num_poses()]);
  };
  std::string msg = "graph is disconnected: " + std::to_string(comps.size()) +
                    " components of sizes ";
  std::vector<std::size_t> sizes;
  for (std::size_t k = 0; k < comps.size(); ++k) {
    sizes.push_back(comps[k].size);
    if (k < kMaxListed) {
      msg += (k ? ", " : "") + std::to_string(comps[k].size);
    }
  }
  if (comps.size() > kMaxListed) {
    msg += ", ... (" + std::to_string(comps.size() - kMaxListed) + " more)";
  }
  msg += " (" + node_name(comps[1].first_node) + " is not connected to " +
         node_name(comps[0].first_node) + ")";
  throw DisconnectedGraphError(msg, std::move(sizes));
}

MeasurementGraph first_poses(const MeasurementGraph& graph, std::size_t n) {
  if (n > graph.num_poses())
    throw std::invalid_argument("first_poses: " + std::to_string(n) + " of a graph of " +
                                std::to_string(graph.num_poses()) + " poses");
  MeasurementGraph prefix;
  const auto kept = [&](PoseId id) { return *graph.pose_index(id) < n; };
  for (const PoseMeasurement& m : graph.pose_measurements())
    if (kept(m.from) && kept(m.to)) prefix.add_pose_measurement(m);
  for (const LandmarkMeasurement& m : graph.landmark_measurements())
    if (kept(m.pose)) prefix.add_landmark_measurement(m);
  for (const auto& [id, pose] : graph.pose_guesses())
    if (prefix.pose_index(id)) prefix.set_pose_guess(id, pose);
  for (const auto& [id, position] : graph.landmark_guesses())
    if (prefix.landmark_index(id)) prefix.set_landmark_guess(id, position);
  return prefix;
}

}  // namespace cplslam
