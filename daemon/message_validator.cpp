#include "daemon/message_validator.h"

#include <cmath>
#include <cstdio>
#include <cstdint>
#include <exception>
#include <string>

#include <cplslam/landmark_measurement_t.hpp>
#include <cplslam/measurement_batch_t.hpp>
#include <cplslam/pose_measurement_t.hpp>

#include "cplslam/errors.h"

namespace cplslam::daemon {
namespace {

template <std::size_t N>
bool all_finite(const double (&values)[N]) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

template <std::size_t N>
std::array<double, N> to_array(const double (&values)[N]) {
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
  return out;
}

std::string describe(const pose_measurement_t& m) {
  return "pose measurement (source " + std::to_string(m.source) + ", sequence " +
         std::to_string(m.sequence) + ") " + std::to_string(m.from_id) + " -> " +
         std::to_string(m.to_id);
}

std::string describe(const landmark_measurement_t& m) {
  return "landmark measurement (source " + std::to_string(m.source) + ", sequence " +
         std::to_string(m.sequence) + ") pose " + std::to_string(m.pose_id) + " -> landmark " +
         std::to_string(m.landmark_id);
}

Rejection make_rejection(RejectReason reason, std::string message, std::int64_t source,
                         std::int64_t sequence) {
  Rejection r;
  r.reason = reason;
  r.message = std::move(message);
  r.has_key = true;
  r.source = source;
  r.sequence = sequence;
  return r;
}

// Finite but absurd values would overflow the solver's squared residuals
// (1e308 m squared is infinite) and end in a failed solve or a silently
// wrong map; no robot measures a million kilometres or a million radians.
constexpr double kMaxTranslation = 1e9;  // [m]
constexpr double kMaxRotation = 1e6;     // [rad]

// "" if `v` is in range, else what is wrong followed by "; ".
std::string range_problem(const char* name, double v, double limit, const char* unit) {
  if (std::fabs(v) <= limit) return "";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s %.6g %s is out of range (|%s| <= %.0e %s); ", name, v,
                unit, name, limit, unit);
  return buf;
}

Rejection undecodable(MessageKind kind, std::size_t size, const char* why) {
  Rejection r;
  r.reason = RejectReason::kUndecodable;
  r.message = std::string("undecodable ") + kind_type_name(kind) + " (" + std::to_string(size) +
              " bytes): " + why;
  return r;
}

// Decodes exactly `size` bytes into `msg`; returns an error text or nullptr.
template <typename Msg>
const char* decode_exact(Msg& msg, const void* data, std::size_t size) {
  if (size > static_cast<std::size_t>(INT32_MAX)) return "message too large";
  int n = -1;
  try {
    n = msg.decode(data, 0, static_cast<int>(size));
  } catch (const std::exception&) {  // e.g. bad_alloc from a corrupt array count
    return "corrupt array length";
  }
  if (n < 0) return "wrong type fingerprint or truncated data";
  if (static_cast<std::size_t>(n) != size) return "trailing bytes after the message";
  return nullptr;
}

std::int32_t read_be_int32(const unsigned char* p) {
  const std::uint32_t v = (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                          (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
  return static_cast<std::int32_t>(v);
}

std::int64_t fingerprint(const void* data) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<std::int64_t>(v);
}

// lcm-gen's decoder resizes arrays to the encoded counts before reading the
// elements, so a corrupt count would allocate without bound. Checks the two
// counts of a batch against the bytes actually there first.
const char* check_batch_counts(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  const std::size_t pose_size = pose_measurement_t().getEncodedSize() - 8;  // minus fingerprint
  const std::size_t landmark_size = landmark_measurement_t().getEncodedSize() - 8;
  std::size_t pos = 8 + 8;  // fingerprint, utime
  if (size < pos + 4) return "truncated data";
  const std::int32_t num_poses = read_be_int32(bytes + pos);
  pos += 4;
  if (num_poses < 0) return "negative num_poses";
  if (static_cast<std::size_t>(num_poses) > (size - pos) / pose_size) {
    return "num_poses larger than the data";
  }
  pos += static_cast<std::size_t>(num_poses) * pose_size;
  if (size < pos + 4) return "truncated data";
  const std::int32_t num_landmarks = read_be_int32(bytes + pos);
  pos += 4;
  if (num_landmarks < 0) return "negative num_landmarks";
  if (static_cast<std::size_t>(num_landmarks) > (size - pos) / landmark_size) {
    return "num_landmarks larger than the data";
  }
  return nullptr;
}

template <typename Msg>
std::string encode_wire(const Msg& msg) {
  std::string out(static_cast<std::size_t>(msg.getEncodedSize()), '\0');
  msg.encode(&out[0], 0, static_cast<int>(out.size()));
  return out;
}

template <typename Result>
void collect(ValidationResult& out, Result&& r) {
  if (auto* rec = std::get_if<MeasurementRecord>(&r)) {
    out.accepted.push_back(std::move(*rec));
  } else {
    out.rejected.push_back(std::move(std::get<Rejection>(r)));
  }
}

}  // namespace

const char* reason_name(RejectReason reason) {
  switch (reason) {
    case RejectReason::kUndecodable: return "undecodable";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kNotPositiveDefinite: return "not_positive_definite";
    case RejectReason::kSelfLoop: return "self_loop";
    case RejectReason::kDuplicate: return "duplicate";
    case RejectReason::kOther: return "other";
  }
  return "other";
}

const char* kind_type_name(MessageKind kind) {
  switch (kind) {
    case MessageKind::kPose: return "pose_measurement_t";
    case MessageKind::kLandmark: return "landmark_measurement_t";
    case MessageKind::kBatch: return "measurement_batch_t";
  }
  return "message";
}

bool is_positive_definite(const std::array<double, 3>& u) {
  // [[a b] [b d]]: pivots a and d - b^2/a.
  const double a = u[0], b = u[1], d = u[2];
  if (!(std::isfinite(a) && std::isfinite(b) && std::isfinite(d))) return false;
  if (!(a > 0)) return false;
  return d - b * b / a > 0;
}

bool is_positive_definite(const std::array<double, 6>& u) {
  for (double v : u) {
    if (!std::isfinite(v)) return false;
  }
  // [[a b c] [b d e] [c e f]]: Cholesky L with l11 = sqrt(a), ...
  const double a = u[0], b = u[1], c = u[2], d = u[3], e = u[4], f = u[5];
  if (!(a > 0)) return false;
  const double l11 = std::sqrt(a);
  const double l21 = b / l11, l31 = c / l11;
  const double p2 = d - l21 * l21;
  if (!(p2 > 0)) return false;
  const double l22 = std::sqrt(p2);
  const double l32 = (e - l31 * l21) / l22;
  return f - l31 * l31 - l32 * l32 > 0;
}

template <class Msg>
std::variant<MeasurementRecord, Rejection> MessageValidator::accept(const Msg& msg, MeasurementRecord rec,
                                                                    std::string range_why,
                                                                    Clock::time_point received) {
  if (!range_why.empty()) {
    range_why.resize(range_why.size() - 2);  // the last "; "
    return make_rejection(RejectReason::kOther, describe(msg) + ": " + range_why, msg.source,
                          msg.sequence);
  }
  if (seen(msg.source, msg.sequence)) {
    return make_rejection(RejectReason::kDuplicate,
                          describe(msg) + ": duplicate (source, sequence) already accepted",
                          msg.source, msg.sequence);
  }
  remember(msg.source, msg.sequence);
  rec.source = msg.source;
  rec.sequence = msg.sequence;
  rec.utime = msg.utime;
  rec.received = received;
  rec.wire = encode_wire(msg);
  return rec;
}

std::variant<MeasurementRecord, Rejection> MessageValidator::validate(
    const pose_measurement_t& msg, Clock::time_point received) {
  const std::array<double, 6> info = to_array(msg.information);
  MeasurementRecord rec;
  try {
    rec.measurement = make_pose_measurement(msg.from_id, msg.to_id, msg.dx, msg.dy, msg.dtheta,
                                            info);
  } catch (const InvalidMeasurementError& e) {
    RejectReason reason = RejectReason::kOther;
    if (msg.from_id == msg.to_id) {
      reason = RejectReason::kSelfLoop;
    } else if (!std::isfinite(msg.dx) || !std::isfinite(msg.dy) || !std::isfinite(msg.dtheta) ||
               !all_finite(msg.information)) {
      reason = RejectReason::kNonFinite;
    } else if (!is_positive_definite(info)) {
      reason = RejectReason::kNotPositiveDefinite;
    }
    return make_rejection(reason, describe(msg) + ": " + e.what(), msg.source, msg.sequence);
  }
  return accept(msg, std::move(rec),
                range_problem("dx", msg.dx, kMaxTranslation, "m") +
                    range_problem("dy", msg.dy, kMaxTranslation, "m") +
                    range_problem("dtheta", msg.dtheta, kMaxRotation, "rad"),
                received);
}

std::variant<MeasurementRecord, Rejection> MessageValidator::validate(
    const landmark_measurement_t& msg, Clock::time_point received) {
  const std::array<double, 3> info = to_array(msg.information);
  MeasurementRecord rec;
  try {
    rec.measurement = make_landmark_measurement(msg.pose_id, msg.landmark_id, msg.dx, msg.dy, info);
  } catch (const InvalidMeasurementError& e) {
    RejectReason reason = RejectReason::kOther;
    if (!std::isfinite(msg.dx) || !std::isfinite(msg.dy) || !all_finite(msg.information)) {
      reason = RejectReason::kNonFinite;
    } else if (!is_positive_definite(info)) {
      reason = RejectReason::kNotPositiveDefinite;
    }
    return make_rejection(reason, describe(msg) + ": " + e.what(), msg.source, msg.sequence);
  }
  return accept(msg, std::move(rec),
                range_problem("dx", msg.dx, kMaxTranslation, "m") +
                    range_problem("dy", msg.dy, kMaxTranslation, "m"),
                received);
}

ValidationResult MessageValidator::decode_and_validate(MessageKind kind, const void* data,
                                                       std::size_t size,
                                                       Clock::time_point received) {
  ValidationResult out;
  switch (kind) {
    case MessageKind::kPose: {
      pose_measurement_t msg;
      if (const char* why = decode_exact(msg, data, size)) {
        out.rejected.push_back(undecodable(kind, size, why));
      } else {
        collect(out, validate(msg, received));
      }
      break;
    }
    case MessageKind::kLandmark: {
      landmark_measurement_t msg;
      if (const char* why = decode_exact(msg, data, size)) {
        out.rejected.push_back(undecodable(kind, size, why));
      } else {
        collect(out, validate(msg, received));
      }
      break;
    }
    case MessageKind::kBatch: {
      measurement_batch_t msg;
      const char* why = size >= 8 && msg.getHash() == fingerprint(data)
                            ? check_batch_counts(data, size)
                            : nullptr;
      if (why == nullptr) why = decode_exact(msg, data, size);
      if (why != nullptr) {
        out.rejected.push_back(undecodable(kind, size, why));
        break;
      }
      out.accepted.reserve(msg.poses.size() + msg.landmarks.size());
      for (const auto& m : msg.poses) collect(out, validate(m, received));
      for (const auto& m : msg.landmarks) collect(out, validate(m, received));
      break;
    }
  }
  return out;
}

bool measurement_kind(const void* data, std::size_t size, MessageKind* kind) {
  if (data == nullptr || size < 8) return false;
  const std::int64_t hash = fingerprint(data);
  if (hash == pose_measurement_t::getHash()) {
    *kind = MessageKind::kPose;
    return true;
  }
  if (hash == landmark_measurement_t::getHash()) {
    *kind = MessageKind::kLandmark;
    return true;
  }
  return false;
}

bool MessageValidator::seen(std::int64_t source, std::int64_t sequence) const {
  const auto it = seen_.find(source);
  return it != seen_.end() && it->second.count(sequence) > 0;
}

void MessageValidator::remember(std::int64_t source, std::int64_t sequence) {
  seen_[source].insert(sequence);
}

std::size_t MessageValidator::num_remembered() const {
  std::size_t n = 0;
  for (const auto& [source, sequences] : seen_) n += sequences.size();
  return n;
}

}  // namespace cplslam::daemon
