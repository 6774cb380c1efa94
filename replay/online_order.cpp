#include "online_order.h"

#include <algorithm>
#include <unordered_map>

namespace cplslam::replay {

std::vector<Step> online_order(const MeasurementGraph& graph, PoseOrder order) {
  std::vector<PoseId> ids = graph.pose_ids();  // first-appearance order
  if (order == PoseOrder::ById) std::sort(ids.begin(), ids.end());

  std::unordered_map<PoseId, std::size_t> rank;
  rank.reserve(ids.size() * 2);
  std::vector<Step> steps(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    rank.emplace(ids[i], i);
    steps[i].index = i;
    steps[i].pose = ids[i];
  }

  const auto& pm = graph.pose_measurements();
  // Two passes keep "odometry first, then loop closures" in the index lists.
  std::vector<std::size_t> later(pm.size());
  for (std::size_t i = 0; i < pm.size(); ++i) {
    const std::size_t a = rank.at(pm[i].from), b = rank.at(pm[i].to);
    const std::size_t hi = std::max(a, b), lo = std::min(a, b);
    later[i] = hi;
    if (lo + 1 == hi) {
      steps[hi].odometry.push_back(pm[i]);
      steps[hi].pose_measurement_indices.push_back(i);
    }
  }
  for (std::size_t i = 0; i < pm.size(); ++i) {
    const std::size_t a = rank.at(pm[i].from), b = rank.at(pm[i].to);
    if (std::min(a, b) + 1 != later[i]) {
      steps[later[i]].loop_closures.push_back(pm[i]);
      steps[later[i]].pose_measurement_indices.push_back(i);
    }
  }
  const auto& lm = graph.landmark_measurements();
  for (std::size_t i = 0; i < lm.size(); ++i) {
    const std::size_t k = rank.at(lm[i].pose);
    steps[k].landmarks.push_back(lm[i]);
    steps[k].landmark_measurement_indices.push_back(i);
  }
  return steps;
}

std::string check_online_order(const std::vector<Step>& steps) {
  std::unordered_map<PoseId, std::size_t> rank;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (!rank.emplace(steps[k].pose, k).second)
      return "pose " + std::to_string(steps[k].pose) + " appears in two steps";
  }
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    const std::string where = "step " + std::to_string(k) + " (pose " + std::to_string(s.pose) + "): ";
    auto check_pose = [&](const PoseMeasurement& m, bool odometry) -> std::string {
      const auto a = rank.find(m.from), b = rank.find(m.to);
      if (a == rank.end() || b == rank.end())
        return where + "edge " + std::to_string(m.from) + "->" + std::to_string(m.to) + " names an unknown pose";
      const std::size_t hi = std::max(a->second, b->second), lo = std::min(a->second, b->second);
      if (hi != k)
        return where + "edge " + std::to_string(m.from) + "->" + std::to_string(m.to) +
               " does not end at this step's pose or needs a later pose";
      if (odometry && lo + 1 != k)
        return where + "odometry " + std::to_string(m.from) + "->" + std::to_string(m.to) +
               " does not join the previous pose";
      return "";
    };
    for (const auto& m : s.odometry)
      if (auto e = check_pose(m, true); !e.empty()) return e;
    for (const auto& m : s.loop_closures)
      if (auto e = check_pose(m, false); !e.empty()) return e;
    for (const auto& m : s.landmarks)
      if (m.pose != s.pose)
        return where + "landmark sighting from pose " + std::to_string(m.pose);
  }
  return "";
}

OrderStats stats_of(const std::vector<Step>& steps) {
  OrderStats st;
  st.steps = steps.size();
  for (std::size_t k = 0; k < steps.size(); ++k) {
    st.odometry += steps[k].odometry.size();
    st.loop_closures += steps[k].loop_closures.size();
    st.landmark_sightings += steps[k].landmarks.size();
    if (k > 0 && steps[k].odometry.empty()) ++st.steps_without_odometry;
  }
  return st;
}

}  // namespace cplslam::replay
