#include "daemon/messages.h"

#include <gtest/gtest.h>

#include <utility>

namespace cplslam::daemon {
namespace {

TEST(Messages, CertifiedMapCarriesSolutionCertificateAndNewest) {
  Solution s;
  s.pose_ids = {5, 9};
  s.poses = {{0, 0, 0}, {1, 2, 0.5}};
  s.landmark_ids = {100};
  s.landmarks = {{3, 4}};
  s.certificate.certified = true;
  s.certificate.objective = 2.0;
  s.certificate.lower_bound = 1.999;
  s.certificate.relative_gap = 5e-4;
  s.certificate.eta = 1e-6;
  s.certificate.lambda_min = -1e-9;
  s.certificate.rank = 3;
  s.stats.rtr_iterations = 17;
  s.stats.rank_escalations = 1;
  s.stats.time_certify = 0.0025;
  MapInfo info;
  info.utime = 123;
  info.map_sequence = 4;
  info.num_measurements = 3;
  info.solve_us = 9000;
  info.newest = {2, 77, 555};
  info.refined = true;

  const certified_map_t m = to_certified_map(s, info);
  EXPECT_EQ(m.utime, 123);
  EXPECT_EQ(m.map_sequence, 4);
  ASSERT_EQ(m.num_poses, 2);
  EXPECT_EQ(m.pose_ids, (std::vector<std::int64_t>{5, 9}));
  EXPECT_EQ(m.x[1], 1);
  EXPECT_EQ(m.y[1], 2);
  EXPECT_EQ(m.theta[1], 0.5);
  ASSERT_EQ(m.num_landmarks, 1);
  EXPECT_EQ(m.landmark_ids[0], 100);
  EXPECT_EQ(m.landmark_x[0], 3);
  EXPECT_EQ(m.landmark_y[0], 4);
  EXPECT_EQ(m.num_measurements, 3);
  EXPECT_TRUE(m.certified);
  EXPECT_EQ(m.objective, 2.0);
  EXPECT_EQ(m.lower_bound, 1.999);
  EXPECT_EQ(m.relative_gap, 5e-4);
  EXPECT_EQ(m.eta, 1e-6);
  EXPECT_EQ(m.lambda_min, -1e-9);
  EXPECT_EQ(m.rank, 3);
  EXPECT_TRUE(m.refined);
  EXPECT_EQ(m.iterations, 17);
  EXPECT_EQ(m.rank_escalations, 1);
  EXPECT_EQ(m.solve_us, 9000);
  EXPECT_EQ(m.certify_us, 2500);
  EXPECT_EQ(m.newest_source, 2);
  EXPECT_EQ(m.newest_sequence, 77);
  EXPECT_EQ(m.newest_utime, 555);

  // It encodes (array lengths consistent) and decodes to the same content.
  std::vector<char> buf(static_cast<std::size_t>(m.getEncodedSize()));
  ASSERT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  certified_map_t back;
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(back.pose_ids, m.pose_ids);
  EXPECT_EQ(back.landmark_y, m.landmark_y);
}

TEST(Messages, AMapSaysWhetherTheRelaxationIsExact) {
  Solution s;
  s.certificate.certified = true;
  MapInfo info;  // not checked
  EXPECT_EQ(to_certified_map(s, info).relaxation_exactness, +certified_map_t::EXACTNESS_EXACT);  // certified
  s.certificate.certified = false;
  EXPECT_EQ(to_certified_map(s, info).relaxation_exactness, +certified_map_t::EXACTNESS_NOT_CHECKED);
  for (const auto& [verdict, code] : {std::pair{Exactness::kExact, +certified_map_t::EXACTNESS_EXACT},
                                      std::pair{Exactness::kNotExact, +certified_map_t::EXACTNESS_NOT_EXACT},
                                      std::pair{Exactness::kUndecided, +certified_map_t::EXACTNESS_UNDECIDED}}) {
    info.relaxation_exactness = exactness_code(verdict);
    EXPECT_EQ(to_certified_map(s, info).relaxation_exactness, code) << to_string(verdict);
  }
}

TEST(Messages, StatusCarriesCountsByReason) {
  DaemonStats stats;
  stats.count_accepted(10);
  Rejection r;
  r.reason = RejectReason::kDuplicate;
  r.message = "dup";
  stats.count_rejection(r);
  r.reason = RejectReason::kUndecodable;
  r.message = "garbage";
  stats.count_rejection(r);
  stats.set_graph(6, 2, 9, 1);
  stats.count_map(true, false, 0);
  stats.count_map(false, false, 1);
  stats.count_map(false, true, 2);
  stats.count_refine_interrupted();
  stats.count_solve_failure();
  const status_t st = to_status(stats.snapshot(), 3, 42);
  EXPECT_EQ(st.utime, 42);
  EXPECT_EQ(st.queue_depth, 3);
  EXPECT_EQ(st.accepted, 10);
  EXPECT_EQ(st.rejected, 2);
  EXPECT_EQ(st.rejected_duplicate, 1);
  EXPECT_EQ(st.rejected_undecodable, 1);
  EXPECT_EQ(st.rejected_self_loop, 0);
  EXPECT_EQ(st.last_rejection, "garbage");
  EXPECT_EQ(st.num_poses, 6);
  EXPECT_EQ(st.num_landmarks, 2);
  EXPECT_EQ(st.num_measurements, 9);
  EXPECT_EQ(st.pending, 1);
  EXPECT_EQ(st.maps_certified, 1);
  EXPECT_EQ(st.maps_uncertified, 2);
  EXPECT_EQ(st.maps_not_exact, 1);
  EXPECT_EQ(st.refines_interrupted, 1);
  EXPECT_EQ(st.last_map_sequence, 2);
  EXPECT_EQ(st.solve_failures, 1);
}

TEST(Messages, NowUtimeIsMicrosecondsSinceEpoch) {
  const std::int64_t t = now_utime();
  EXPECT_GT(t, 1'600'000'000'000'000);  // after 2020
  EXPECT_LT(t, 4'000'000'000'000'000);
}

}  // namespace
}  // namespace cplslam::daemon
