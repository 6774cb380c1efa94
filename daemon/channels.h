// LCM channel names used by cplslamd (each can be changed by a flag).
#pragma once

#include <string>

namespace cplslam::daemon {

struct Channels {
  std::string pose = "CPLSLAM_POSE";          // in:  pose_measurement_t
  std::string landmark = "CPLSLAM_LANDMARK";  // in:  landmark_measurement_t
  std::string batch = "CPLSLAM_BATCH";        // in:  measurement_batch_t
  std::string map = "CPLSLAM_MAP";            // out: certified_map_t
  std::string status = "CPLSLAM_STATUS";      // out: status_t
  std::string gaps = "CPLSLAM_GAPS";          // out: gap_report_t
};

}  // namespace cplslam::daemon
