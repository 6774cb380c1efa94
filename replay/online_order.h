// The online order of a measurement graph: the stream a live front-end would
// have produced. Poses come in the order the robot visits them; with pose k come
// its odometry (pose edges to the previous pose of the order), every loop closure
// whose other end is an earlier pose (so it already exists), and its landmark
// sightings. Every measurement of the graph is in exactly one step, with its
// values and direction unchanged; within a step, file order is kept.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cplslam/measurement.h"
#include "cplslam/measurement_graph.h"

namespace cplslam::replay {

enum class PoseOrder {
  ById,               // ascending pose id (the convention of every public dataset)
  ByFirstAppearance,  // order of first appearance in the file (the graph's compact indices)
};

struct Step {
  std::size_t index = 0;  // position in the order
  PoseId pose = 0;
  std::vector<PoseMeasurement> odometry;       // edges {previous pose, pose}
  std::vector<PoseMeasurement> loop_closures;  // edges {earlier pose, pose}
  std::vector<LandmarkMeasurement> landmarks;  // sightings from pose
  // Positions of these measurements in graph.pose_measurements() /
  // graph.landmark_measurements() (odometry first, then loop closures).
  std::vector<std::size_t> pose_measurement_indices;
  std::vector<std::size_t> landmark_measurement_indices;

  std::size_t num_measurements() const {
    return odometry.size() + loop_closures.size() + landmarks.size();
  }
};

std::vector<Step> online_order(const MeasurementGraph& graph, PoseOrder order = PoseOrder::ById);

// Checks that `steps` is a valid online order: distinct poses; every pose
// measurement of step k joins pose k and a pose of an earlier (or the same)
// step, odometry joins the previous step's pose; every landmark measurement is
// made from pose k. Returns "" when valid, else a description of the first problem.
std::string check_online_order(const std::vector<Step>& steps);

struct OrderStats {
  std::size_t steps = 0, odometry = 0, loop_closures = 0, landmark_sightings = 0;
  std::size_t steps_without_odometry = 0;  // excluding the first
};
OrderStats stats_of(const std::vector<Step>& steps);

}  // namespace cplslam::replay
