#include "rawlog_loader.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/math/CMatrixFixed.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationBearingRange.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CRawlog.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <mrpt/serialization/CArchive.h>

#include "cplslam/errors.h"
#include "cplslam/measurement.h"

namespace cplslam::replay {
namespace {

using mrpt::math::CMatrixDouble33;

// Inverse of a symmetric 3x3 covariance as g2o upper-triangular information;
// false if it is not positive definite (or not finite).
bool information_of(const CMatrixDouble33& C, std::array<double, 6>& info) {
  const double a = C(0, 0), b = C(0, 1), c = C(0, 2), d = C(1, 1), e = C(1, 2), f = C(2, 2);
  for (double v : {a, b, c, d, e, f})
    if (!std::isfinite(v)) return false;
  const double m1 = a, m2 = a * d - b * b;
  const double det = a * (d * f - e * e) - b * (b * f - e * c) + c * (b * e - d * c);
  if (!(m1 > 0 && m2 > 0 && det > 0)) return false;
  // Adjugate / det.
  info[0] = (d * f - e * e) / det;   // xx
  info[1] = (c * e - b * f) / det;   // xy
  info[2] = (b * e - c * d) / det;   // xt
  info[3] = (a * f - c * c) / det;   // yy
  info[4] = (b * c - a * e) / det;   // yt
  info[5] = (a * d - b * b) / det;   // tt
  return true;
}

class Builder {
 public:
  Builder(const std::string& path, const RawlogOptions& o) : path_(path), opt_(o), current_(o.first_pose_id) {}

  void odometry(const mrpt::poses::CPose2D& delta, const CMatrixDouble33* cov) {
    std::array<double, 6> info{};
    if (!cov || !information_of(*cov, info)) {
      const double sxy = opt_.odometry_sigma_xy, sth = opt_.odometry_sigma_theta;
      info = {1.0 / (sxy * sxy), 0.0, 0.0, 1.0 / (sxy * sxy), 0.0, 1.0 / (sth * sth)};
      ++data_.stats.odometry_default_covariance;
    }
    const PoseId next = current_ + 1;
    try {
      data_.graph.add_pose_measurement(
          make_pose_measurement(current_, next, delta.x(), delta.y(), delta.phi(), info));
    } catch (const InputError& e) {
      throw InputError(where() + ": odometry " + std::to_string(current_) + "->" +
                       std::to_string(next) + ": " + e.what());
    }
    current_ = next;
    ++data_.stats.odometry;
  }

  void bearing_range(const mrpt::obs::CObservationBearingRange& obs) {
    ++data_.stats.bearing_range_observations;
    for (const auto& m : obs.sensedData) {
      if (m.landmarkID < 0) {
        ++data_.stats.sightings_without_id;
        continue;
      }
      const double r = m.range, yaw = m.yaw, pitch = m.pitch;
      const double h = r * std::cos(pitch);  // horizontal distance
      double var_r, var_yaw, cov_ry;
      if (obs.validCovariances) {
        var_r = m.covariance(0, 0);
        var_yaw = m.covariance(1, 1);
        cov_ry = m.covariance(0, 1);
      } else {
        const double sr = obs.sensor_std_range > 0 ? obs.sensor_std_range : opt_.range_sigma;
        const double sy = obs.sensor_std_yaw > 0 ? obs.sensor_std_yaw : opt_.yaw_sigma;
        var_r = sr * sr;
        var_yaw = sy * sy;
        cov_ry = 0.0;
      }
      // Polar -> Cartesian in the sensor frame, first-order propagation.
      const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch);
      const double J[2][2] = {{cp * cy, -h * sy}, {cp * sy, h * cy}};
      const double P[2][2] = {{var_r, cov_ry}, {cov_ry, var_yaw}};
      double S[2][2] = {{0, 0}, {0, 0}};
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int k = 0; k < 2; ++k)
            for (int l = 0; l < 2; ++l) S[i][j] += J[i][k] * P[k][l] * J[j][l];
      // Sensor frame -> robot frame with MRPT's pose-PDF algebra (the heading
      // entry is a placeholder: only the position part is used).
      CMatrixDouble33 cov;
      cov.setZero();
      cov(0, 0) = S[0][0];
      cov(0, 1) = cov(1, 0) = S[0][1];
      cov(1, 1) = S[1][1];
      cov(2, 2) = 1.0;
      mrpt::poses::CPosePDFGaussian pdf(mrpt::poses::CPose2D(h * cy, h * sy, 0.0), cov);
      pdf.changeCoordinatesReference(obs.sensorLocationOnRobot);
      const double a = pdf.cov(0, 0), b = pdf.cov(0, 1), d = pdf.cov(1, 1);
      const double det = a * d - b * b;
      if (!(a > 0 && det > 0) || !std::isfinite(det))
        throw InputError(where() + ": landmark " + std::to_string(m.landmarkID) +
                         ": covariance of the sighting is not positive definite");
      const std::array<double, 3> info{d / det, -b / det, a / det};
      try {
        data_.graph.add_landmark_measurement(make_landmark_measurement(
            current_, static_cast<LandmarkId>(m.landmarkID), pdf.mean.x(), pdf.mean.y(), info));
      } catch (const InputError& e) {
        throw InputError(where() + ": landmark " + std::to_string(m.landmarkID) + ": " + e.what());
      }
      ++data_.stats.sightings;
    }
  }

  void observation(const mrpt::obs::CObservation::Ptr& obs) {
    if (!obs) return;
    if (auto br = std::dynamic_pointer_cast<mrpt::obs::CObservationBearingRange>(obs)) {
      bearing_range(*br);
    } else if (auto od = std::dynamic_pointer_cast<mrpt::obs::CObservationOdometry>(obs)) {
      if (have_odometry_reference_) odometry(od->odometry - last_odometry_, nullptr);
      last_odometry_ = od->odometry;
      have_odometry_reference_ = true;
    } else {
      ++data_.stats.other_observations;
    }
  }

  void action(const mrpt::obs::CActionCollection& actions) {
    auto mv = actions.getBestMovementEstimation();
    if (!mv || !mv->poseChange) return;
    const auto [cov, mean] = mv->poseChange->getCovarianceAndMean();
    odometry(mean, &cov);
  }

  std::string where() const { return path_ + ": rawlog entry " + std::to_string(entry_); }
  void set_entry(std::size_t e) { entry_ = e; }
  RawlogData take() { return std::move(data_); }

 private:
  std::string path_;
  RawlogOptions opt_;
  RawlogData data_;
  PoseId current_;
  std::size_t entry_ = 0;
  bool have_odometry_reference_ = false;
  mrpt::poses::CPose2D last_odometry_;
};

}  // namespace

RawlogData load_rawlog(const std::string& path, const RawlogOptions& options) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": cannot open rawlog");
  mrpt::io::CFileGZInputStream file;
  if (!file.open(path)) throw std::runtime_error(path + ": cannot open rawlog");
  auto archive = mrpt::serialization::archiveFrom(file);
  Builder builder(path, options);
  std::size_t entry = 0;
  std::size_t read = 0;
  for (;;) {
    mrpt::obs::CActionCollection::Ptr actions;
    mrpt::obs::CSensoryFrame::Ptr frame;
    mrpt::obs::CObservation::Ptr obs;
    builder.set_entry(entry);
    bool ok = false;
    try {
      ok = mrpt::obs::CRawlog::getActionObservationPairOrObservation(archive, actions, frame, obs, entry);
    } catch (const std::exception& e) {
      throw std::runtime_error(builder.where() + ": cannot decode: " + e.what());
    }
    if (!ok) break;
    if (actions) {
      ++read;
      builder.action(*actions);
    }
    if (frame) {
      ++read;
      for (const auto& o : *frame) builder.observation(o);
    }
    if (obs) {
      ++read;
      builder.observation(obs);
    }
  }
  RawlogData data = builder.take();
  data.stats.entries = read;
  if (data.graph.num_poses() == 0)
    throw std::runtime_error(path + ": no odometry or landmark sightings in " + std::to_string(read) +
                             " rawlog entries");
  return data;
}

}  // namespace cplslam::replay
