// Decoding and validation of incoming measurement messages. Every message
// either becomes MeasurementRecords or Rejections with a counted reason; no
// input makes it throw. Not thread-safe: owned by the receive thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <variant>
#include <vector>

#include "daemon/measurement_record.h"

namespace cplslam {
class pose_measurement_t;
class landmark_measurement_t;
}  // namespace cplslam

namespace cplslam::daemon {

enum class RejectReason {
  kUndecodable = 0,       // bytes that do not decode as the channel's message type
  kNonFinite,             // NaN or infinite value or information entry
  kNotPositiveDefinite,   // information matrix not positive definite
  kSelfLoop,              // pose measurement from a pose to itself
  kDuplicate,             // (source, sequence) already accepted
  kOther,                 // anything else the core rejects
};
inline constexpr std::size_t kNumRejectReasons = 6;

// Stable lower-case names ("undecodable", "non_finite", ...), used in the log.
const char* reason_name(RejectReason reason);

struct Rejection {
  RejectReason reason = RejectReason::kOther;
  std::string message;  // human-readable, names the message and what is wrong
  bool has_key = false;  // source/sequence known (false when undecodable)
  std::int64_t source = 0;
  std::int64_t sequence = 0;
};

enum class MessageKind { kPose, kLandmark, kBatch };
const char* kind_type_name(MessageKind kind);  // "pose_measurement_t", ...

struct ValidationResult {
  std::vector<MeasurementRecord> accepted;
  std::vector<Rejection> rejected;
};

class MessageValidator {
 public:
  // Decodes `size` bytes as the message type of `kind` and validates every
  // measurement in it. A batch is split: bad elements are rejected, the rest
  // accepted. A message with trailing bytes after the encoded struct is
  // rejected as undecodable.
  ValidationResult decode_and_validate(MessageKind kind, const void* data, std::size_t size,
                                       Clock::time_point received);

  // Validates one decoded measurement. On acceptance its (source, sequence)
  // is remembered, so a later copy is rejected as a duplicate. Pose and
  // landmark measurements of one source share one sequence space.
  std::variant<MeasurementRecord, Rejection> validate(const pose_measurement_t& msg,
                                                      Clock::time_point received);
  std::variant<MeasurementRecord, Rejection> validate(const landmark_measurement_t& msg,
                                                      Clock::time_point received);

  std::size_t num_remembered() const;

 private:
  // The checks shared by both kinds once the core accepted the values: range
  // (`range_why`, empty when fine), duplicate, then the accepted record.
  template <class Msg>
  std::variant<MeasurementRecord, Rejection> accept(const Msg& msg, MeasurementRecord rec,
                                                    std::string range_why, Clock::time_point received);
  bool seen(std::int64_t source, std::int64_t sequence) const;
  void remember(std::int64_t source, std::int64_t sequence);

  std::unordered_map<std::int64_t, std::unordered_set<std::int64_t>> seen_;
};

// The kind of a single LCM-encoded measurement (pose_measurement_t or
// landmark_measurement_t) from its fingerprint; false for anything else.
bool measurement_kind(const void* data, std::size_t size, MessageKind* kind);

// Positive definiteness of a symmetric matrix given in upper-triangular order
// (3x3: xx xy xt yy yt tt; 2x2: xx xy yy), by the pivots of a Cholesky
// factorisation. False for any non-finite entry.
bool is_positive_definite(const std::array<double, 6>& upper);
bool is_positive_definite(const std::array<double, 3>& upper);

}  // namespace cplslam::daemon
