// The LCM stream, in process (memq://) and through an LCM log (file://): it
// carries exactly the online order's measurements with source and consecutive
// sequence numbers; the log reads back as the same stream; lock-step waits for
// maps and reports timeouts without failing. No network is used.
#include <filesystem>
#include <gtest/gtest.h>

#ifdef CPLSLAM_REPLAY_HAVE_LCM

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "cplslam/errors.h"
#include "cplslam/graph_reader.h"
#include "lcm_stream.h"
#include "online_order.h"
#include "simulator.h"

namespace cplslam::replay {
namespace {

struct RawMessage {
  std::string channel;
  std::vector<unsigned char> data;
};

// An in-process sink: records every message on the measurement channels, and
// optionally answers like a daemon with a certified_map_t naming the newest
// sequence received.
class Sink {
 public:
  Sink(lcm::LCM& lcm, const Channels& ch, bool answer, std::int64_t refine_after = -1)
      : lcm_(lcm), ch_(ch), answer_(answer), refine_after_(refine_after) {
    lcm.subscribe(ch.pose, &Sink::on_raw, this);
    lcm.subscribe(ch.landmark, &Sink::on_raw, this);
    lcm.subscribe(ch.batch, &Sink::on_raw, this);
  }
  void on_raw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    const auto* p = static_cast<const unsigned char*>(rbuf->data);
    raw.push_back({channel, std::vector<unsigned char>(p, p + rbuf->data_size)});
    decode(channel, rbuf->data, rbuf->data_size);
    if (answer_) {
      certified_map_t map{};
      map.map_sequence = maps_sent++;
      map.num_poses = 0;
      map.num_landmarks = 0;
      map.certified = true;
      map.newest_source = last_source;
      map.newest_sequence = last_sequence;
      map.refined = false;
      lcm_.publish(ch_.map, &map);
      if (last_sequence == refine_after_) {  // then, like cplslamd after a pause, the refined map
        map.map_sequence = maps_sent++;
        map.refined = true;
        lcm_.publish(ch_.map, &map);
      }
    }
  }
  void decode(const std::string& channel, const void* data, unsigned size) {
    const int n = static_cast<int>(size);
    if (channel == ch_.pose) {
      pose_measurement_t m;
      ASSERT_EQ(m.decode(data, 0, n), n);
      add(m);
    } else if (channel == ch_.landmark) {
      landmark_measurement_t m;
      ASSERT_EQ(m.decode(data, 0, n), n);
      add(m);
    } else if (channel == ch_.batch) {
      measurement_batch_t b;
      ASSERT_EQ(b.decode(data, 0, n), n);
      ++batches;
      ASSERT_EQ(b.num_poses, static_cast<int>(b.poses.size()));
      for (const auto& m : b.poses) add(m);
      for (const auto& m : b.landmarks) add(m);
    }
  }
  void add(const pose_measurement_t& m) {
    poses.push_back(from_message(m));
    note(m.source, m.sequence);
  }
  void add(const landmark_measurement_t& m) {
    landmarks.push_back(from_message(m));
    note(m.source, m.sequence);
  }
  void note(std::int64_t source, std::int64_t seq) {
    sources.push_back(source);
    sequences.push_back(seq);
    last_source = source;
    last_sequence = std::max(last_sequence, seq);
  }

  std::vector<RawMessage> raw;
  std::vector<PoseMeasurement> poses;
  std::vector<LandmarkMeasurement> landmarks;
  std::vector<std::int64_t> sources, sequences;
  std::int64_t last_source = 0, last_sequence = -1, maps_sent = 0;
  int batches = 0;

 private:
  lcm::LCM& lcm_;
  Channels ch_;
  bool answer_;
  std::int64_t refine_after_;
};

StreamOptions quiet_options() {
  StreamOptions o;
  o.progress = false;
  o.drain_s = 0.0;
  return o;
}

void expect_same_pose(const PoseMeasurement& a, const PoseMeasurement& b) {
  EXPECT_EQ(a.from, b.from);
  EXPECT_EQ(a.to, b.to);
  EXPECT_EQ(a.dx, b.dx);
  EXPECT_EQ(a.dy, b.dy);
  EXPECT_EQ(a.dtheta, b.dtheta);
  EXPECT_NEAR(a.kappa, b.kappa, 1e-14 * b.kappa);
  EXPECT_NEAR(a.tau, b.tau, 1e-14 * b.tau);
}

// Expected stream: the online order flattened (odometry, loop closures, sightings).
void expected_stream(const std::vector<Step>& steps, std::vector<PoseMeasurement>& poses,
                     std::vector<LandmarkMeasurement>& lms) {
  for (const Step& s : steps) {
    for (const auto& m : s.odometry) poses.push_back(m);
    for (const auto& m : s.loop_closures) poses.push_back(m);
    for (const auto& m : s.landmarks) lms.push_back(m);
  }
}

void check_stream(const Sink& sink, const std::vector<Step>& steps, std::int64_t source) {
  std::vector<PoseMeasurement> ep;
  std::vector<LandmarkMeasurement> el;
  expected_stream(steps, ep, el);
  ASSERT_EQ(sink.poses.size(), ep.size());
  ASSERT_EQ(sink.landmarks.size(), el.size());
  for (std::size_t i = 0; i < ep.size(); ++i) expect_same_pose(sink.poses[i], ep[i]);
  for (std::size_t i = 0; i < el.size(); ++i) {
    EXPECT_EQ(sink.landmarks[i].pose, el[i].pose);
    EXPECT_EQ(sink.landmarks[i].landmark, el[i].landmark);
    EXPECT_EQ(sink.landmarks[i].dx, el[i].dx);
    EXPECT_EQ(sink.landmarks[i].dy, el[i].dy);
    EXPECT_NEAR(sink.landmarks[i].nu, el[i].nu, 1e-14 * el[i].nu);
  }
  // Sequence numbers: each used once, 0..N-1 (batches list poses before landmarks).
  std::vector<std::int64_t> seq = sink.sequences;
  std::sort(seq.begin(), seq.end());
  for (std::size_t i = 0; i < seq.size(); ++i) ASSERT_EQ(seq[i], static_cast<std::int64_t>(i));
  for (std::int64_t s : sink.sources) ASSERT_EQ(s, source);
}

// The shared benchmarks live outside the project (../shared/datasets/2D).
bool have_shared_datasets() { return std::filesystem::is_directory(CPLSLAM_DATASET_DIR); }

std::vector<Step> dataset_steps(const std::string& name) {
  return online_order(read_graph_file(std::string(CPLSLAM_DATASET_DIR) + "/" + name + ".g2o"));
}

// All 20 shared datasets through memq://: the sink decodes exactly the online
// order's measurements (values, order, source, consecutive sequence numbers).
TEST(LcmStream, InProcessSinkGetsExactlyTheDatasetsMeasurements) {
  if (!have_shared_datasets()) GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  for (const std::string name :
       {"CSAIL", "FR079", "M3500", "M3500a", "M3500b", "M3500c", "MITb", "ais2klinik", "city10000",
        "cityTrees10000", "intel", "kitti_00", "kitti_02", "kitti_05", "kitti_06", "kitti_07",
        "kitti_08", "kitti_09", "manhattan", "victoriaPark"}) {
    SCOPED_TRACE(name);
    const auto steps = dataset_steps(name);
    lcm::LCM lcm("memq://");
    ASSERT_TRUE(lcm.good());
    StreamOptions o = quiet_options();
    o.source = 42;
    Sink sink(lcm, o.channels, false);
    Streamer streamer(&lcm, nullptr, o);
    const StreamSummary s = streamer.run(steps);
    while (lcm.handleTimeout(0) > 0) {
    }
    EXPECT_EQ(s.steps, steps.size());
    EXPECT_EQ(s.messages, sink.raw.size());
    check_stream(sink, steps, 42);
    // Online order on the wire: pose messages of a step only name poses sent before.
    EXPECT_EQ(sink.batches, 0);
  }
}

TEST(LcmStream, BatchesCarryKStepsEach) {
  if (!have_shared_datasets()) GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  const auto steps = dataset_steps("victoriaPark");
  lcm::LCM lcm("memq://");
  StreamOptions o = quiet_options();
  o.batch = 100;
  Sink sink(lcm, o.channels, false);
  Streamer streamer(&lcm, nullptr, o);
  const StreamSummary s = streamer.run(steps);
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(static_cast<std::size_t>(sink.batches), (steps.size() + 99) / 100);
  EXPECT_EQ(s.messages, static_cast<std::size_t>(sink.batches));
  // Within a batch poses precede landmarks, so compare as per-kind streams.
  check_stream(sink, steps, 1);
}

TEST(LcmStream, LogWrittenThroughFileProviderReadsBackAsTheSameStream) {
  SimulatorConfig c = SimulatorConfig::defaults(World::Tree);
  c.num_poses = 400;
  c.p_loop = 0.1;
  const auto steps = online_order(to_graph(simulate(c)));
  const std::string path = testing::TempDir() + "/cplslam_replay_test.lcmlog";
  std::remove(path.c_str());
  lcm::LCM live("memq://");
  StreamOptions o = quiet_options();
  Sink sink(live, o.channels, false);
  {
    lcm::LCM log("file://" + path + "?mode=w");
    ASSERT_TRUE(log.good());
    Streamer streamer(&live, &log, o);
    streamer.run(steps);
  }
  while (live.handleTimeout(0) > 0) {
  }
  check_stream(sink, steps, 1);

  // Read back with the log reader: same channels, same bytes, same order.
  lcm::LogFile reader(path, "r");
  ASSERT_TRUE(reader.good());
  std::size_t i = 0;
  lcm::LCM unused("memq://");
  Sink from_log(unused, o.channels, false);  // used as a decoder only
  while (const lcm::LogEvent* ev = reader.readNextEvent()) {
    ASSERT_LT(i, sink.raw.size());
    EXPECT_EQ(ev->channel, sink.raw[i].channel);
    const auto* p = static_cast<const unsigned char*>(ev->data);
    ASSERT_EQ(std::vector<unsigned char>(p, p + ev->datalen), sink.raw[i].data);
    from_log.decode(ev->channel, ev->data, static_cast<unsigned>(ev->datalen));
    ++i;
  }
  EXPECT_EQ(i, sink.raw.size());
  check_stream(from_log, steps, 1);

  // And through the file:// provider in read mode (as lcm-logplayer would play it).
  lcm::LCM player("file://" + path + "?mode=r&speed=0");
  ASSERT_TRUE(player.good());
  Sink played(player, o.channels, false);
  while (player.handle() == 0) {
  }
  ASSERT_EQ(played.raw.size(), sink.raw.size());
  for (std::size_t k = 0; k < played.raw.size(); ++k) ASSERT_EQ(played.raw[k].data, sink.raw[k].data);
  std::remove(path.c_str());
}

TEST(LcmStream, LockstepWaitsForTheMapIncludingEachStep) {
  SimulatorConfig c = SimulatorConfig::defaults(World::City);
  c.num_poses = 300;
  const auto steps = online_order(to_graph(simulate(c)));
  lcm::LCM lcm("memq://");
  StreamOptions o = quiet_options();
  o.lockstep = true;
  o.lockstep_timeout_s = 5.0;
  Sink daemon(lcm, o.channels, true);
  Streamer streamer(&lcm, nullptr, o);
  const StreamSummary s = streamer.run(steps);
  EXPECT_EQ(s.lockstep_timeouts, 0u);
  EXPECT_EQ(s.steps_with_map, s.steps_sent);
  EXPECT_EQ(s.steps_sent, steps.size() - 1);  // pose 0 alone has no measurement
  for (const StepRecord& r : streamer.records()) {
    if (r.measurements == 0) continue;
    ASSERT_GE(r.map_s, r.sent_s);
    ASSERT_TRUE(r.certified);
  }
  std::ostringstream jsonl;
  streamer.write_latency_jsonl(jsonl);
  std::istringstream lines(jsonl.str());
  std::string line;
  std::size_t n = 0, with_latency = 0;
  while (std::getline(lines, line)) {
    ++n;
    ASSERT_EQ(line.rfind("{\"step\":", 0), 0u);
    ASSERT_EQ(line.back(), '}');
    if (line.find("\"latency_s\":null") == std::string::npos) ++with_latency;
  }
  EXPECT_EQ(n, steps.size());
  EXPECT_EQ(with_latency, s.steps_sent);
  check_stream(daemon, steps, 1);
}

TEST(LcmStream, WaitRefinedDrainsUntilTheRefinedMap) {
  SimulatorConfig c = SimulatorConfig::defaults(World::City);
  c.num_poses = 20;
  const auto steps = online_order(to_graph(simulate(c)));
  std::int64_t last_sequence = -1;
  for (const auto& s : steps) last_sequence += static_cast<std::int64_t>(s.num_measurements());
  for (const bool wait : {false, true}) {
    lcm::LCM lcm("memq://");
    StreamOptions o = quiet_options();
    o.lockstep = true;
    o.drain_s = 2.0;
    o.batch = 1;  // one message, hence one answer, per step
    o.wait_refined = wait;
    Sink daemon(lcm, o.channels, true, last_sequence);
    Streamer streamer(&lcm, nullptr, o);
    const StreamSummary s = streamer.run(steps);
    EXPECT_EQ(s.steps_with_map, s.steps_sent);
    ASSERT_EQ(daemon.maps_sent, static_cast<std::int64_t>(s.steps_sent) + 1);
    // The refined map is the last one sent; only --wait-refined waits for it.
    EXPECT_EQ(s.last_map_sequence, wait ? daemon.maps_sent - 1 : daemon.maps_sent - 2) << wait;
  }
}

TEST(LcmStream, LockstepTimeoutIsReportedNotFatal) {
  SimulatorConfig c = SimulatorConfig::defaults(World::City);
  c.num_poses = 4;
  const auto steps = online_order(to_graph(simulate(c)));
  lcm::LCM lcm("memq://");
  StreamOptions o = quiet_options();
  o.lockstep = true;
  o.lockstep_timeout_s = 0.02;
  Sink sink(lcm, o.channels, false);  // nobody answers
  Streamer streamer(&lcm, nullptr, o);
  const StreamSummary s = streamer.run(steps);
  EXPECT_EQ(s.lockstep_timeouts, 3u);
  EXPECT_EQ(s.steps_with_map, 0u);
  check_stream(sink, steps, 1);
}

TEST(LcmStream, RateLimitsStepsPerSecond) {
  SimulatorConfig c = SimulatorConfig::defaults(World::City);
  c.num_poses = 11;
  const auto steps = online_order(to_graph(simulate(c)));
  lcm::LCM lcm("memq://");
  StreamOptions o = quiet_options();
  o.rate_hz = 100.0;
  Sink sink(lcm, o.channels, false);
  Streamer streamer(&lcm, nullptr, o);
  const StreamSummary s = streamer.run(steps);
  EXPECT_GE(s.elapsed_s, 0.095);  // step 10 is due at 0.1 s
  check_stream(sink, steps, 1);
}

TEST(LcmStream, MessagesRoundTripThroughCoreValidation) {
  PoseMeasurement p;
  p.from = 3;
  p.to = 9;
  p.dx = 0.5;
  p.dy = -0.25;
  p.dtheta = 1.0;
  p.kappa = 123.0;
  p.tau = 45.0;
  const PoseMeasurement q = from_message(to_message(p, 7, 8, 9));
  expect_same_pose(q, p);
  pose_measurement_t bad = to_message(p, 7, 8, 9);
  bad.to_id = bad.from_id;  // self-loop
  EXPECT_THROW(from_message(bad), InvalidMeasurementError);
}

TEST(LcmStream, TheSummarySaysWhetherAnUncertifiedLastMapsRelaxationIsExact) {
  StreamSummary s;
  s.last_map_sequence = 3;
  s.last_map_poses = 1000;
  auto printed = [&] {
    std::ostringstream out;
    Streamer::print_summary(out, s);
    return out.str();
  };
  s.last_map_relaxation_exactness = certified_map_t::EXACTNESS_NOT_EXACT;
  EXPECT_NE(printed().find("#3, 1000 poses, 0 landmarks, NOT certified (the relaxation is not exact on this graph: "
                           "no relaxation-based certificate exists)\n"),
            std::string::npos)
      << printed();
  s.last_map_relaxation_exactness = certified_map_t::EXACTNESS_NOT_CHECKED;
  EXPECT_NE(printed().find("NOT certified\n"), std::string::npos) << printed();
  s.last_map_certified = true;
  s.last_map_relaxation_exactness = certified_map_t::EXACTNESS_EXACT;
  EXPECT_NE(printed().find("0 landmarks, certified\n"), std::string::npos) << printed();
}

}  // namespace
}  // namespace cplslam::replay

#endif  // CPLSLAM_REPLAY_HAVE_LCM
