// An accepted measurement on its way from the receive thread to the solver:
// the core measurement plus where it came from and when it arrived.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <variant>

#include "cplslam/measurement.h"

namespace cplslam::daemon {

using Clock = std::chrono::steady_clock;

struct MeasurementRecord {
  std::variant<PoseMeasurement, LandmarkMeasurement> measurement;
  std::int64_t source = 0;
  std::int64_t sequence = 0;
  std::int64_t utime = 0;      // the sender's utime [us]
  Clock::time_point received;  // when the receive thread decoded it
  // The measurement as one LCM-encoded pose_measurement_t or
  // landmark_measurement_t (also for batch elements): the journal's payload.
  std::string wire;
};

}  // namespace cplslam::daemon
