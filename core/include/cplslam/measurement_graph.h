// The pose/landmark graph: measurements with the user's ids, optional initial
// guesses, and the compaction of ids to contiguous indices used internally.
#pragma once

#include <complex>
#include <cstddef>
#include <optional>
#include <unordered_map>
#include <vector>

#include "cplslam/measurement.h"
#include "cplslam/pose2.h"

namespace cplslam {

class MeasurementGraph {
 public:
  // Appends a measurement; unseen ids get the next compact index (in order of
  // first appearance). Validates (finite, no self-loop, weights within
  // [kMinWeight, kMaxWeight], measurement.h) and throws
  // InvalidMeasurementError otherwise.
  void add_pose_measurement(const PoseMeasurement& m);
  void add_landmark_measurement(const LandmarkMeasurement& m);

  // Optional initial guesses (g2o VERTEX_SE2 / VERTEX_XY). A second guess for
  // the same id throws InvalidMeasurementError.
  void set_pose_guess(PoseId id, const Pose2& pose);
  void set_landmark_guess(LandmarkId id, const Point2& position);

  std::size_t num_poses() const { return pose_ids_.size(); }
  std::size_t num_landmarks() const { return landmark_ids_.size(); }
  const std::vector<PoseMeasurement>& pose_measurements() const { return pose_meas_; }
  const std::vector<LandmarkMeasurement>& landmark_measurements() const { return landmark_meas_; }

  // Each measurement's endpoints as compact indices (entry e for
  // measurement e), so that loops over all measurements need no id lookup;
  // a pose edge also keeps its unit rotation z~ = exp(i dtheta).
  struct PoseEdge {
    std::size_t from, to;
    std::complex<double> rotation;
  };
  struct LandmarkEdge {
    std::size_t pose, landmark;
  };
  const std::vector<PoseEdge>& pose_edges() const { return pose_edges_; }
  const std::vector<LandmarkEdge>& landmark_edges() const { return landmark_edges_; }

  // Compact index <-> user id. Indices follow first appearance in a measurement
  // (a guess alone does not create a pose).
  const std::vector<PoseId>& pose_ids() const { return pose_ids_; }
  const std::vector<LandmarkId>& landmark_ids() const { return landmark_ids_; }
  std::optional<std::size_t> pose_index(PoseId id) const;
  std::optional<std::size_t> landmark_index(LandmarkId id) const;

  const std::unordered_map<PoseId, Pose2>& pose_guesses() const { return pose_guess_; }
  const std::unordered_map<LandmarkId, Point2>& landmark_guesses() const { return landmark_guess_; }

  // Sizes of the connected components of the undirected graph over poses and
  // landmarks, largest first (one entry when connected).
  std::vector<std::size_t> component_sizes() const;
  // Throws EmptyGraphError when there is no pose, DisconnectedGraphError
  // (naming the components' sizes) when the graph is not connected.
  void check_solvable() const;

 private:
  std::size_t intern_pose(PoseId id);
  std::size_t intern_landmark(LandmarkId id);

  std::vector<PoseMeasurement> pose_meas_;
  std::vector<LandmarkMeasurement> landmark_meas_;
  std::vector<PoseEdge> pose_edges_;
  std::vector<LandmarkEdge> landmark_edges_;
  std::vector<PoseId> pose_ids_;
  std::vector<LandmarkId> landmark_ids_;
  std::unordered_map<PoseId, std::size_t> pose_index_;
  std::unordered_map<LandmarkId, std::size_t> landmark_index_;
  std::unordered_map<PoseId, Pose2> pose_guess_;
  std::unordered_map<LandmarkId, Point2> landmark_guess_;
};

// The graph of `graph`'s first n poses (compact indices below n: what a
// stream in order of first appearance had after n poses): the pose
// measurements among them, their landmark measurements, and the guesses of
// the poses and landmarks it keeps. Throws std::invalid_argument if n is
// more than graph.num_poses().
MeasurementGraph first_poses(const MeasurementGraph& graph, std::size_t n);

}  // namespace cplslam
