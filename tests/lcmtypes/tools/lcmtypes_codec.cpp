// Helper of python_types_test.py (C++ <-> Python wire compatibility):
//   lcmtypes_codec encode DIR   writes DIR/cpp_batch.bin and DIR/cpp_map.bin
//   lcmtypes_codec check DIR    decodes DIR/py_batch.bin, checks the values
//                               python_types_test.py put there; exit 0 if equal
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include <cplslam/certified_map_t.hpp>
#include <cplslam/measurement_batch_t.hpp>

namespace {

template <typename Msg>
bool write(const Msg& m, const std::string& path) {
  std::vector<char> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  std::ofstream out(path, std::ios::binary);
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  return static_cast<bool>(out);
}

cplslam::measurement_batch_t reference_batch() {
  cplslam::measurement_batch_t b;
  b.utime = 1700000000000001;
  b.num_poses = 1;
  b.poses.resize(1);
  auto& p = b.poses[0];
  p.utime = 11;
  p.source = 2;
  p.sequence = 3;
  p.from_id = 4;
  p.to_id = 5;
  p.dx = 1.5;
  p.dy = -2.25;
  p.dtheta = 0.125;
  for (int i = 0; i < 6; ++i) p.information[i] = 100.0 + i;
  b.num_landmarks = 1;
  b.landmarks.resize(1);
  auto& l = b.landmarks[0];
  l.utime = 12;
  l.source = 2;
  l.sequence = 4;
  l.pose_id = 5;
  l.landmark_id = 6;
  l.dx = 0.5;
  l.dy = 0.75;
  l.information[0] = 7;
  l.information[1] = 8;
  l.information[2] = 9;
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: lcmtypes_codec encode|check DIR\n";
    return 2;
  }
  const std::string mode = argv[1], dir = argv[2];
  if (mode == "encode") {
    cplslam::certified_map_t map;
    map.utime = 42;
    map.map_sequence = 7;
    map.num_poses = 2;
    map.pose_ids = {10, 11};
    map.x = {0.0, 1.0};
    map.y = {0.0, 2.0};
    map.theta = {0.0, -1.5};
    map.num_landmarks = 1;
    map.landmark_ids = {20};
    map.landmark_x = {3.0};
    map.landmark_y = {4.0};
    map.num_measurements = 2;
    map.certified = true;
    map.objective = 1.25;
    map.rank = 2;
    map.relaxation_exactness = cplslam::certified_map_t::EXACTNESS_NOT_EXACT;
    map.newest_source = 2;
    map.newest_sequence = 4;
    map.newest_utime = 12;
    return write(reference_batch(), dir + "/cpp_batch.bin") && write(map, dir + "/cpp_map.bin")
               ? 0
               : 1;
  }
  if (mode == "check") {
    std::ifstream in(dir + "/py_batch.bin", std::ios::binary);
    const std::vector<char> buf((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
    cplslam::measurement_batch_t b;
    if (b.decode(buf.data(), 0, static_cast<int>(buf.size())) != static_cast<int>(buf.size())) {
      std::cerr << "cannot decode py_batch.bin as measurement_batch_t\n";
      return 1;
    }
    // Python encodes the same reference values: the bytes must agree exactly.
    const auto ref = reference_batch();
    std::vector<char> mine(static_cast<std::size_t>(ref.getEncodedSize()));
    ref.encode(mine.data(), 0, static_cast<int>(mine.size()));
    if (mine != buf) {
      std::cerr << "py_batch.bin differs from the C++ encoding of the same values\n";
      return 1;
    }
    std::cout << "python batch decoded: " << b.num_poses << " pose, " << b.num_landmarks
              << " landmark, dx " << b.poses[0].dx << '\n';
    return 0;
  }
  std::cerr << "unknown mode " << mode << '\n';
  return 2;
}
