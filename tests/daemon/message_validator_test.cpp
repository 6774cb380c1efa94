#include "daemon/message_validator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "cplslam/errors.h"
#include "test_messages.h"

namespace cplslam::daemon {
namespace {

using testing::batch_msg;
using testing::encode;
using testing::landmark_msg;
using testing::pose_msg;

const Clock::time_point kNow{};

// The core's own message for a measurement it rejects.
std::string core_reason(const pose_measurement_t& m) {
  std::array<double, 6> info{};
  for (int i = 0; i < 6; ++i) info[i] = m.information[i];
  try {
    make_pose_measurement(m.from_id, m.to_id, m.dx, m.dy, m.dtheta, info);
  } catch (const InvalidMeasurementError& e) {
    return e.what();
  }
  return "";
}

std::string core_reason(const landmark_measurement_t& m) {
  std::array<double, 3> info{m.information[0], m.information[1], m.information[2]};
  try {
    make_landmark_measurement(m.pose_id, m.landmark_id, m.dx, m.dy, info);
  } catch (const InvalidMeasurementError& e) {
    return e.what();
  }
  return "";
}

template <typename Msg>
Rejection expect_rejected(MessageValidator& v, const Msg& m, RejectReason reason) {
  auto r = v.validate(m, kNow);
  EXPECT_TRUE(std::holds_alternative<Rejection>(r));
  if (!std::holds_alternative<Rejection>(r)) return {};
  Rejection rej = std::get<Rejection>(r);
  EXPECT_EQ(rej.reason, reason) << rej.message;
  EXPECT_TRUE(rej.has_key);
  EXPECT_EQ(rej.source, m.source);
  EXPECT_EQ(rej.sequence, m.sequence);
  return rej;
}

TEST(MessageValidator, AcceptsValidPoseMeasurementWithCoreWeights) {
  MessageValidator v;
  const auto msg = pose_msg(7, 1, 10, 11, 0.5, -0.25, 0.1);
  const auto t = Clock::now();
  auto r = v.validate(msg, t);
  ASSERT_TRUE(std::holds_alternative<MeasurementRecord>(r));
  const auto& rec = std::get<MeasurementRecord>(r);
  EXPECT_EQ(rec.source, 7);
  EXPECT_EQ(rec.sequence, 1);
  EXPECT_EQ(rec.utime, msg.utime);
  EXPECT_EQ(rec.received, t);
  const auto& p = std::get<PoseMeasurement>(rec.measurement);
  const auto expected = make_pose_measurement(10, 11, 0.5, -0.25, 0.1, {100, 0, 0, 100, 0, 400});
  EXPECT_EQ(p.from, 10);
  EXPECT_EQ(p.to, 11);
  EXPECT_DOUBLE_EQ(p.dx, 0.5);
  EXPECT_DOUBLE_EQ(p.dy, -0.25);
  EXPECT_DOUBLE_EQ(p.dtheta, 0.1);
  EXPECT_DOUBLE_EQ(p.kappa, expected.kappa);
  EXPECT_DOUBLE_EQ(p.tau, expected.tau);
}

TEST(MessageValidator, AcceptsValidLandmarkMeasurement) {
  MessageValidator v;
  auto r = v.validate(landmark_msg(1, 4, 3, 3, 2.0, -1.0), kNow);  // pose id == landmark id is fine
  ASSERT_TRUE(std::holds_alternative<MeasurementRecord>(r));
  const auto& l = std::get<LandmarkMeasurement>(std::get<MeasurementRecord>(r).measurement);
  EXPECT_EQ(l.pose, 3);
  EXPECT_EQ(l.landmark, 3);
  EXPECT_DOUBLE_EQ(l.dx, 2.0);
  EXPECT_GT(l.nu, 0);
}

TEST(MessageValidator, RejectsNonFiniteValuesWithCoreMessage) {
  MessageValidator v;
  auto m = pose_msg(1, 1, 0, 1);
  m.dy = std::numeric_limits<double>::quiet_NaN();
  Rejection rej = expect_rejected(v, m, RejectReason::kNonFinite);
  EXPECT_EQ(rej.message, "pose measurement (source 1, sequence 1) 0 -> 1: " + core_reason(m));
  EXPECT_NE(rej.message.find("dy"), std::string::npos) << rej.message;

  auto m2 = pose_msg(1, 2, 0, 1);
  m2.information[5] = std::numeric_limits<double>::infinity();
  rej = expect_rejected(v, m2, RejectReason::kNonFinite);
  EXPECT_NE(rej.message.find(core_reason(m2)), std::string::npos);
  EXPECT_NE(rej.message.find("non-finite"), std::string::npos) << rej.message;

  auto l = landmark_msg(2, 1, 0, 5);
  l.dx = -std::numeric_limits<double>::infinity();
  rej = expect_rejected(v, l, RejectReason::kNonFinite);
  EXPECT_EQ(rej.message,
            "landmark measurement (source 2, sequence 1) pose 0 -> landmark 5: " + core_reason(l));
}

TEST(MessageValidator, RejectsInformationNotPositiveDefinite) {
  MessageValidator v;
  auto m = pose_msg(1, 1, 0, 1);
  m.information[5] = 0;  // no rotational information
  Rejection rej = expect_rejected(v, m, RejectReason::kNotPositiveDefinite);
  EXPECT_NE(rej.message.find("positive definite"), std::string::npos) << rej.message;
  EXPECT_NE(rej.message.find(core_reason(m)), std::string::npos);

  auto m2 = pose_msg(1, 2, 0, 1);
  m2.information[1] = 200;  // |xy| > sqrt(xx yy): indefinite 2x2 block
  expect_rejected(v, m2, RejectReason::kNotPositiveDefinite);

  auto l = landmark_msg(1, 3, 0, 9);
  l.information[0] = -1;
  rej = expect_rejected(v, l, RejectReason::kNotPositiveDefinite);
  EXPECT_NE(rej.message.find(core_reason(l)), std::string::npos);
}

TEST(MessageValidator, RejectsSelfLoop) {
  MessageValidator v;
  const auto m = pose_msg(3, 8, 42, 42);
  Rejection rej = expect_rejected(v, m, RejectReason::kSelfLoop);
  EXPECT_EQ(rej.message, "pose measurement (source 3, sequence 8) 42 -> 42: " + core_reason(m));
  EXPECT_NE(rej.message.find("self-loop"), std::string::npos);
}

TEST(MessageValidator, RejectsDuplicateSourceSequence) {
  MessageValidator v;
  ASSERT_TRUE(std::holds_alternative<MeasurementRecord>(v.validate(pose_msg(1, 5, 0, 1), kNow)));
  // Same key, even with other content, and across message types of one source.
  Rejection rej = expect_rejected(v, pose_msg(1, 5, 1, 2), RejectReason::kDuplicate);
  EXPECT_NE(rej.message.find("duplicate"), std::string::npos);
  EXPECT_NE(rej.message.find("source 1, sequence 5"), std::string::npos) << rej.message;
  expect_rejected(v, landmark_msg(1, 5, 0, 3), RejectReason::kDuplicate);
  // Another source may use the same sequence number.
  EXPECT_TRUE(std::holds_alternative<MeasurementRecord>(v.validate(pose_msg(2, 5, 0, 1), kNow)));
  EXPECT_EQ(v.num_remembered(), 2u);
}

TEST(MessageValidator, RejectedMessageDoesNotClaimItsKey) {
  MessageValidator v;
  expect_rejected(v, pose_msg(1, 1, 4, 4), RejectReason::kSelfLoop);
  // A corrected resend with the same key is accepted.
  EXPECT_TRUE(std::holds_alternative<MeasurementRecord>(v.validate(pose_msg(1, 1, 4, 5), kNow)));
}

TEST(MessageValidator, DecodesEachMessageKind) {
  MessageValidator v;
  auto bytes = encode(pose_msg(1, 1, 0, 1));
  auto r = v.decode_and_validate(MessageKind::kPose, bytes.data(), bytes.size(), kNow);
  EXPECT_EQ(r.accepted.size(), 1u);
  EXPECT_TRUE(r.rejected.empty());

  bytes = encode(landmark_msg(1, 2, 0, 1));
  r = v.decode_and_validate(MessageKind::kLandmark, bytes.data(), bytes.size(), kNow);
  EXPECT_EQ(r.accepted.size(), 1u);
}

TEST(MessageValidator, RejectsUndecodableBytes) {
  MessageValidator v;
  const std::vector<std::uint8_t> garbage = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  auto r = v.decode_and_validate(MessageKind::kPose, garbage.data(), garbage.size(), kNow);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_TRUE(r.accepted.empty());
  EXPECT_EQ(r.rejected[0].reason, RejectReason::kUndecodable);
  EXPECT_FALSE(r.rejected[0].has_key);
  EXPECT_EQ(r.rejected[0].message,
            "undecodable pose_measurement_t (12 bytes): wrong type fingerprint or truncated data");

  // Empty message.
  r = v.decode_and_validate(MessageKind::kBatch, nullptr, 0, kNow);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].reason, RejectReason::kUndecodable);

  // A landmark message on the pose channel: wrong fingerprint.
  auto bytes = encode(landmark_msg(1, 1, 0, 1));
  r = v.decode_and_validate(MessageKind::kPose, bytes.data(), bytes.size(), kNow);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].reason, RejectReason::kUndecodable);

  // Truncated and over-long.
  bytes = encode(pose_msg(1, 1, 0, 1));
  r = v.decode_and_validate(MessageKind::kPose, bytes.data(), bytes.size() - 1, kNow);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].reason, RejectReason::kUndecodable);
  bytes.push_back(0);
  r = v.decode_and_validate(MessageKind::kPose, bytes.data(), bytes.size(), kNow);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].message.find("trailing bytes"), std::string::npos);
  EXPECT_EQ(v.num_remembered(), 0u);
}

TEST(MessageValidator, RejectsBatchWithCorruptCountsWithoutAllocating) {
  MessageValidator v;
  auto bytes = encode(batch_msg({pose_msg(1, 1, 0, 1)}, {}));
  const std::size_t count_at = 8 + 8;  // fingerprint, utime, then num_poses (big-endian)
  for (const std::uint8_t first : {0x80, 0x7f}) {  // negative; ~2^31 elements
    auto corrupt = bytes;
    corrupt[count_at] = first;
    auto r = v.decode_and_validate(MessageKind::kBatch, corrupt.data(), corrupt.size(), kNow);
    ASSERT_EQ(r.rejected.size(), 1u);
    EXPECT_EQ(r.rejected[0].reason, RejectReason::kUndecodable);
    EXPECT_NE(r.rejected[0].message.find("num_poses"), std::string::npos) << r.rejected[0].message;
    EXPECT_TRUE(r.accepted.empty());
  }
  // Corrupt landmark count (right after the one pose element).
  auto corrupt = bytes;
  corrupt[corrupt.size() - 4] = 0x7f;
  auto r = v.decode_and_validate(MessageKind::kBatch, corrupt.data(), corrupt.size(), kNow);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_NE(r.rejected[0].message.find("num_landmarks"), std::string::npos);
}

TEST(MessageValidator, BatchKeepsGoodElementsAndRejectsBadOnes) {
  MessageValidator v;
  auto nan_pose = pose_msg(1, 3, 1, 2);
  nan_pose.dtheta = std::nan("");
  auto bad_lm = landmark_msg(1, 6, 0, 1);
  bad_lm.information[2] = 0;
  const auto batch = batch_msg(
      {pose_msg(1, 1, 0, 1), pose_msg(1, 2, 1, 1), nan_pose, pose_msg(1, 1, 2, 3),
       pose_msg(1, 4, 1, 2)},
      {landmark_msg(1, 5, 0, 1), bad_lm});
  const auto bytes = encode(batch);
  auto r = v.decode_and_validate(MessageKind::kBatch, bytes.data(), bytes.size(), kNow);
  ASSERT_EQ(r.accepted.size(), 3u);
  EXPECT_EQ(r.accepted[0].sequence, 1);
  EXPECT_EQ(r.accepted[1].sequence, 4);
  EXPECT_EQ(r.accepted[2].sequence, 5);
  EXPECT_TRUE(std::holds_alternative<LandmarkMeasurement>(r.accepted[2].measurement));
  ASSERT_EQ(r.rejected.size(), 4u);
  EXPECT_EQ(r.rejected[0].reason, RejectReason::kSelfLoop);
  EXPECT_EQ(r.rejected[1].reason, RejectReason::kNonFinite);
  EXPECT_EQ(r.rejected[2].reason, RejectReason::kDuplicate);
  EXPECT_EQ(r.rejected[3].reason, RejectReason::kNotPositiveDefinite);
}

TEST(MessageValidator, ReasonNamesAreStable) {
  EXPECT_STREQ(reason_name(RejectReason::kUndecodable), "undecodable");
  EXPECT_STREQ(reason_name(RejectReason::kNonFinite), "non_finite");
  EXPECT_STREQ(reason_name(RejectReason::kNotPositiveDefinite), "not_positive_definite");
  EXPECT_STREQ(reason_name(RejectReason::kSelfLoop), "self_loop");
  EXPECT_STREQ(reason_name(RejectReason::kDuplicate), "duplicate");
  EXPECT_STREQ(reason_name(RejectReason::kOther), "other");
}

TEST(PositiveDefinite, SylvesterByCholeskyPivots) {
  EXPECT_TRUE(is_positive_definite(std::array<double, 6>{1, 0, 0, 1, 0, 1}));
  EXPECT_TRUE(is_positive_definite(std::array<double, 6>{4, 1, 0.5, 3, 0.2, 2}));
  EXPECT_FALSE(is_positive_definite(std::array<double, 6>{1, 0, 0, 1, 0, 0}));
  EXPECT_FALSE(is_positive_definite(std::array<double, 6>{1, 1, 0, 1, 0, 1}));   // singular xy
  EXPECT_FALSE(is_positive_definite(std::array<double, 6>{1, 0, 1, 1, 0, 1}));   // singular xt
  EXPECT_FALSE(is_positive_definite(std::array<double, 6>{1, 0, 0, 1, 0, NAN}));
  EXPECT_TRUE(is_positive_definite(std::array<double, 3>{2, 1, 2}));
  EXPECT_FALSE(is_positive_definite(std::array<double, 3>{2, 2, 2}));
  EXPECT_FALSE(is_positive_definite(std::array<double, 3>{-1, 0, 2}));
}

}  // namespace
}  // namespace cplslam::daemon
