// The generated C++ message types: round trips, distinct fingerprints, and
// the documented field layout.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/landmark_measurement_t.hpp>
#include <cplslam/measurement_batch_t.hpp>
#include <cplslam/pose_measurement_t.hpp>
#include <cplslam/status_t.hpp>

namespace {

template <typename Msg>
Msg round_trip(const Msg& m) {
  std::vector<char> buf(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  Msg out;
  EXPECT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return out;
}

TEST(LcmTypes, FingerprintsAreDistinct) {
  const std::set<std::int64_t> hashes = {
      cplslam::pose_measurement_t::getHash(), cplslam::landmark_measurement_t::getHash(),
      cplslam::measurement_batch_t::getHash(), cplslam::certified_map_t::getHash(),
      cplslam::status_t::getHash()};
  EXPECT_EQ(hashes.size(), 5u);
  EXPECT_STREQ(cplslam::pose_measurement_t::getTypeName(), "pose_measurement_t");
}

TEST(LcmTypes, MeasurementsRoundTripWithG2oInformationOrder) {
  cplslam::pose_measurement_t p;
  p.utime = 1;
  p.source = 2;
  p.sequence = 3;
  p.from_id = -4;
  p.to_id = 1LL << 40;  // 64-bit ids
  p.dx = 0.5;
  p.dy = -0.5;
  p.dtheta = 3.0;
  for (int i = 0; i < 6; ++i) p.information[i] = 10.0 + i;  // xx xy xt yy yt tt
  const auto q = round_trip(p);
  EXPECT_EQ(q.to_id, 1LL << 40);
  EXPECT_EQ(q.from_id, -4);
  EXPECT_EQ(q.dtheta, 3.0);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(q.information[i], 10.0 + i);
  static_assert(sizeof(p.information) / sizeof(p.information[0]) == 6, "xx xy xt yy yt tt");

  cplslam::landmark_measurement_t l;
  static_assert(sizeof(l.information) / sizeof(l.information[0]) == 3, "xx xy yy");
  l.utime = 9;
  l.pose_id = 7;
  l.landmark_id = 7;
  l.information[0] = 1;
  l.information[1] = 2;
  l.information[2] = 3;
  const auto m = round_trip(l);
  EXPECT_EQ(m.landmark_id, 7);
  EXPECT_EQ(m.information[2], 3);
}

TEST(LcmTypes, BatchMapAndStatusRoundTrip) {
  cplslam::measurement_batch_t b;
  b.utime = 5;
  b.num_poses = 2;
  b.poses.resize(2);
  b.poses[1].to_id = 8;
  b.num_landmarks = 1;
  b.landmarks.resize(1);
  b.landmarks[0].landmark_id = 99;
  const auto c = round_trip(b);
  ASSERT_EQ(c.poses.size(), 2u);
  EXPECT_EQ(c.poses[1].to_id, 8);
  EXPECT_EQ(c.landmarks.at(0).landmark_id, 99);

  cplslam::certified_map_t map;
  map.num_poses = 1;
  map.pose_ids = {3};
  map.x = {1};
  map.y = {2};
  map.theta = {0.5};
  map.num_landmarks = 0;
  map.certified = true;
  map.newest_sequence = 44;
  map.relaxation_exactness = cplslam::certified_map_t::EXACTNESS_UNDECIDED;
  const auto m2 = round_trip(map);
  EXPECT_TRUE(m2.certified);
  EXPECT_EQ(m2.relaxation_exactness, 3);
  EXPECT_EQ(m2.theta.at(0), 0.5);
  EXPECT_EQ(m2.newest_sequence, 44);

  cplslam::status_t s;
  s.last_rejection = "self-loop on pose 3";
  s.last_map_sequence = -1;
  const auto t = round_trip(s);
  EXPECT_EQ(t.last_rejection, "self-loop on pose 3");
  EXPECT_EQ(t.last_map_sequence, -1);
}

}  // namespace
