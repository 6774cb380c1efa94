// MRPT rawlogs as a measurement graph (one pose per odometry increment).
//
// Both rawlog formats are read with MRPT's streaming reader
// (CRawlog::getActionObservationPairOrObservation), so large files are never
// held in memory whole:
//  - action / sensory-frame pairs: each CActionRobotMovement2D in an action
//    collection creates the next pose; its poseChange (mean and covariance) is
//    the odometry measurement from the previous pose. The observations of the
//    following sensory frame are made from that pose.
//  - observations only: each CObservationOdometry creates the next pose, the
//    increment being previous_odometry^-1 (+) odometry (CPose2D algebra); the
//    first one only sets the reference. Its covariance is not in the rawlog:
//    `odometry_sigma_xy` / `odometry_sigma_theta` are used.
// The robot starts at pose `first_pose_id`; pose ids then increase by one.
//
// Landmark sightings come from CObservationBearingRange: each (range, yaw,
// pitch, landmarkID) is put in the sensor frame at horizontal distance
// range * cos(pitch), with covariance J diag(s_r^2, s_yaw^2) J^T (J the Jacobian
// of the polar-to-Cartesian map; the rawlog's own per-measurement covariance when
// validCovariances is set), then moved to the robot frame through the sensor pose
// on the robot with CPosePDFGaussian::changeCoordinatesReference. Its
// information matrix is the inverse of that 2x2 covariance. Sightings with an
// invalid landmark id (-1, no data association) are skipped and counted.
#pragma once

#include <cstddef>
#include <string>

#include "cplslam/measurement_graph.h"

namespace cplslam::replay {

struct RawlogOptions {
  PoseId first_pose_id = 0;
  // Used when an odometry covariance is missing or not positive definite.
  double odometry_sigma_xy = 0.05;     // [m] per axis
  double odometry_sigma_theta = 0.01;  // [rad]
  // Used when the sensor declares zero standard deviations.
  double range_sigma = 0.05;  // [m]
  double yaw_sigma = 0.01;    // [rad]
};

struct RawlogStats {
  std::size_t entries = 0;                  // objects read from the file
  std::size_t odometry = 0;                 // pose measurements created
  std::size_t odometry_default_covariance = 0;
  std::size_t bearing_range_observations = 0;
  std::size_t sightings = 0;                // landmark measurements created
  std::size_t sightings_without_id = 0;     // skipped (landmarkID == -1)
  std::size_t other_observations = 0;       // ignored (lasers, images, ...)
};

struct RawlogData {
  MeasurementGraph graph;
  RawlogStats stats;
};

// Throws std::runtime_error ("path: reason") if the file cannot be opened or
// holds no usable odometry/sightings, and cplslam::InputError (naming the
// rawlog entry) on a measurement the core rejects.
RawlogData load_rawlog(const std::string& path, const RawlogOptions& options = {});

}  // namespace cplslam::replay
