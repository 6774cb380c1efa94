// Writes the raw-bytes LCM inputs of tests/corpus/lcm/ (run by hand when the
// corpus changes: make_lcm_corpus DIR). Each file is exactly what would
// arrive on a channel; the channel kind is the file name's prefix
// (pose_*, landmark_*, batch_*). The expected outcomes are in the sidecar
// NAME.expected files, written and reviewed by hand.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <cplslam/landmark_measurement_t.hpp>
#include <cplslam/measurement_batch_t.hpp>
#include <cplslam/pose_measurement_t.hpp>

namespace {

using Bytes = std::vector<std::uint8_t>;
using cplslam::landmark_measurement_t;
using cplslam::measurement_batch_t;
using cplslam::pose_measurement_t;

std::string g_dir;

void write(const std::string& name, const Bytes& b) {
  std::ofstream out(g_dir + "/" + name + ".lcm", std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

template <typename Msg>
Bytes encode(const Msg& m) {
  Bytes buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

pose_measurement_t pose(std::int64_t seq, std::int64_t from, std::int64_t to) {
  pose_measurement_t m;
  m.utime = 1000 + seq;
  m.source = 7;
  m.sequence = seq;
  m.from_id = from;
  m.to_id = to;
  m.dx = 1.0;
  m.dy = 0.5;
  m.dtheta = 0.1;
  const double info[6] = {100, 0, 0, 100, 0, 400};
  for (int i = 0; i < 6; ++i) m.information[i] = info[i];
  return m;
}

landmark_measurement_t landmark(std::int64_t seq, std::int64_t p, std::int64_t l) {
  landmark_measurement_t m;
  m.utime = 1000 + seq;
  m.source = 7;
  m.sequence = seq;
  m.pose_id = p;
  m.landmark_id = l;
  m.dx = 2.0;
  m.dy = -1.0;
  m.information[0] = 50;
  m.information[1] = 0;
  m.information[2] = 50;
  return m;
}

measurement_batch_t batch(std::vector<pose_measurement_t> p, std::vector<landmark_measurement_t> l) {
  measurement_batch_t b;
  b.utime = 5;
  b.num_poses = static_cast<std::int32_t>(p.size());
  b.poses = std::move(p);
  b.num_landmarks = static_cast<std::int32_t>(l.size());
  b.landmarks = std::move(l);
  return b;
}

void put_be32(Bytes& b, std::size_t at, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(u >> (24 - 8 * i));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_lcm_corpus DIR\n";
    return 2;
  }
  g_dir = argv[1];
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  write("pose_empty", {});
  write("pose_garbage", {1, 2, 3, 4, 5, 6, 7, 8, 9});
  Bytes good = encode(pose(1, 0, 1));
  write("pose_truncated", Bytes(good.begin(), good.end() - 5));
  write("pose_fingerprint_only", Bytes(good.begin(), good.begin() + 8));
  Bytes trailing = good;
  trailing.insert(trailing.end(), {0xAA, 0xBB, 0xCC});
  write("pose_trailing_bytes", trailing);
  write("pose_wrong_type_landmark", encode(landmark(1, 0, 3)));
  write("pose_wrong_type_batch", encode(batch({pose(1, 0, 1)}, {})));
  write("landmark_wrong_type_pose", encode(pose(1, 0, 1)));
  write("batch_wrong_type_pose", encode(pose(1, 0, 1)));

  auto p = pose(2, 0, 1);
  auto l = landmark(8, 0, 3);
  p.dx = nan;
  write("pose_nan_dx", encode(p));
  p = pose(2, 0, 1);
  p.dtheta = -inf;
  write("pose_inf_dtheta", encode(p));
  p = pose(2, 0, 1);
  p.information[3] = nan;
  write("pose_nan_information", encode(p));
  write("pose_self_loop", encode(pose(3, 4, 4)));
  p = pose(4, 0, 1);
  p.information[5] = -400;
  write("pose_not_positive_definite", encode(p));
  p = pose(4, 0, 1);
  for (double& v : p.information) v = 0;
  write("pose_zero_information", encode(p));
  p = pose(5, 0, 1);
  p.information[0] = p.information[3] = p.information[5] = 1e308;
  write("pose_information_overflows_weight", encode(p));
  p = pose(5, 0, 1);
  p.information[0] = p.information[3] = 1e13;  // a "fixed" constraint: finite, beyond kMaxWeight
  write("pose_information_too_large", encode(p));
  p = pose(6, 0, 1);
  p.dx = 1e308;
  p.dy = -1e308;
  write("pose_extreme_translation", encode(p));
  p = pose(6, 0, 1);
  p.dtheta = 1e300;
  write("pose_huge_dtheta", encode(p));
  l = landmark(8, 0, 3);
  l.dx = -2e9;
  write("landmark_extreme_position", encode(l));
  p = pose(6, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
  write("pose_extreme_ids", encode(p));

  l = landmark(8, 0, 3);
  l.dy = nan;
  write("landmark_nan_dy", encode(l));
  l = landmark(8, 0, 3);
  l.information[1] = 100;  // |xy| > sqrt(xx yy)
  write("landmark_not_positive_definite", encode(l));
  l = landmark(8, 0, 3);
  l.information[0] = l.information[2] = 1e-320;  // positive, but the weight underflows to 0
  write("landmark_denormal_information", encode(l));
  write("landmark_unknown_pose", encode(landmark(9, 999, 3)));

  // Batches.
  Bytes b = encode(batch({pose(1, 0, 1)}, {}));
  put_be32(b, 16, -1);
  write("batch_negative_num_poses", b);
  b = encode(batch({pose(1, 0, 1)}, {}));
  put_be32(b, 16, std::numeric_limits<std::int32_t>::max());
  write("batch_num_poses_too_large", b);
  b = encode(batch({}, {landmark(1, 0, 3)}));
  put_be32(b, 20, 1 << 30);
  write("batch_num_landmarks_too_large", b);
  b = encode(batch({pose(1, 0, 1), pose(2, 1, 2)}, {}));
  write("batch_truncated", Bytes(b.begin(), b.end() - 1));
  auto bad = pose(11, 1, 2);
  bad.dy = nan;
  write("batch_mixed", encode(batch({pose(10, 0, 1), bad, pose(12, 3, 3)},
                                    {landmark(13, 0, 3), landmark(14, 1, 3)})));
  write("batch_duplicate_sequence", encode(batch({pose(20, 0, 1), pose(20, 1, 2)},
                                                 {landmark(20, 0, 3)})));
  write("batch_empty", encode(batch({}, {})));
  std::cout << "wrote the LCM corpus to " << g_dir << "\n";
  return 0;
}
