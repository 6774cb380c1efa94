// IncrementalSolver: grows the graph measurement by measurement and re-solves
// it warm-started from the previous staircase iterate Y. New poses get rows of
// Y by composing the measurement that introduced them with a known pose (each
// row of Y rotated by z~), so an update that only adds a leaf pose starts at
// the optimum and needs no trust-region iteration; the certificate is still
// checked on every solve.
#include "cplslam/incremental_solver.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "cplslam/errors.h"
#include "solve_pipeline.h"

namespace cplslam {

struct IncrementalSolver::WarmStart {
  Eigen::MatrixXcd y;  // rows for poses 0 .. y.rows()-1 (compact indices)
  // For every pose: the pose it was introduced from and the rotation taking
  // that pose's frame to its own (z_k = z_parent * rel). Pose 0 has none.
  std::vector<std::size_t> parent;
  std::vector<Complex> rel;
};

IncrementalSolver::IncrementalSolver(SolverOptions options)
    : options_(options), warm_(std::make_unique<WarmStart>()) {}

IncrementalSolver::~IncrementalSolver() = default;

void IncrementalSolver::add(const PoseMeasurement& m) {
  // Validate up front so that a bad measurement never waits in the queue.
  MeasurementGraph probe;
  probe.add_pose_measurement(m);
  pending_.emplace_back(m);
  drain_pending();
}

void IncrementalSolver::add(const LandmarkMeasurement& m) {
  MeasurementGraph probe;
  probe.add_landmark_measurement(m);
  pending_.emplace_back(m);
  drain_pending();
}

bool IncrementalSolver::try_apply(const Pending& item) {
  if (const auto* pm = std::get_if<PoseMeasurement>(&item)) {
    const bool has_from = graph_.pose_index(pm->from).has_value();
    const bool has_to = graph_.pose_index(pm->to).has_value();
    const bool empty = graph_.num_poses() == 0;
    if (!empty && !has_from && !has_to) return false;
    graph_.add_pose_measurement(*pm);
    const Complex zt = std::polar(1.0, pm->dtheta);
    if (empty) {
      warm_->parent = {0, 0};
      warm_->rel = {Complex(1), zt};
    } else if (!has_to) {
      warm_->parent.push_back(*graph_.pose_index(pm->from));
      warm_->rel.push_back(zt);
    } else if (!has_from) {
      warm_->parent.push_back(*graph_.pose_index(pm->to));
      warm_->rel.push_back(std::conj(zt));
    }
  } else {
    const auto& lm = std::get<LandmarkMeasurement>(item);
    if (!graph_.pose_index(lm.pose).has_value()) return false;
    graph_.add_landmark_measurement(lm);
  }
  ++unsolved_;
  return true;
}

void IncrementalSolver::drain_pending() {
  // Apply in arrival order; applying one may connect others that wait, so
  // sweep until nothing changes. Those still waiting keep their order.
  bool progress = true;
  while (progress && !pending_.empty()) {
    progress = false;
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (try_apply(*it)) {
        it = pending_.erase(it);
        progress = true;
      } else {
        ++it;
      }
    }
  }
}

const Solution& IncrementalSolver::solve() {
  if (graph_.num_poses() == 0) throw EmptyGraphError("no measurement connected to the graph yet");
  const Eigen::Index n = static_cast<Eigen::Index>(graph_.num_poses());
  Eigen::MatrixXcd final_y;
  Solution sol;
  if (warm_->y.rows() > 0) {
    // Extend Y to the new poses (compact indices grow in order of appearance,
    // and a pose's parent always comes before it).
    Eigen::MatrixXcd y(n, warm_->y.cols());
    y.topRows(warm_->y.rows()) = warm_->y;
    for (Eigen::Index k = warm_->y.rows(); k < n; ++k)
      y.row(k) = y.row(static_cast<Eigen::Index>(warm_->parent[k])) * warm_->rel[k];
    sol = solve_from(graph_, options_, &y, &final_y);
  } else {
    sol = solve_from(graph_, options_, nullptr, &final_y);
  }
  // Return to the lowest rank for the next warm start: keep the leading r0
  // right-singular directions of Y (exact when the relaxation is tight).
  const Eigen::Index r0 = std::max(1, options_.r0);
  if (final_y.cols() > r0) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> eig(final_y.adjoint() * final_y);
    const Eigen::MatrixXcd v = eig.eigenvectors().rightCols(r0).rowwise().reverse();
    final_y = final_y * v;
    final_y.rowwise().normalize();
  }
  warm_->y = std::move(final_y);
  solution_ = std::make_unique<Solution>(std::move(sol));
  unsolved_ = 0;
  return *solution_;
}

}  // namespace cplslam
