#include "daemon/update_log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace cplslam::daemon {
namespace {

TEST(Json, StringsAreEscaped) {
  EXPECT_EQ(json_string("plain"), "\"plain\"");
  EXPECT_EQ(json_string("a\"b\\c\nd\te"), "\"a\\\"b\\\\c\\nd\\te\"");
  EXPECT_EQ(json_string(std::string("x\x01y", 3)), "\"x\\u0001y\"");
}

TEST(Json, NonFiniteNumbersAreNull) {
  EXPECT_EQ(json_number(1.5), "1.5");
  EXPECT_EQ(json_number(NAN), "null");
  EXPECT_EQ(json_number(INFINITY), "null");
  EXPECT_EQ(std::stod(json_number(0.1)), 0.1);  // round-trips
}

TEST(UpdateLog, UpdateLineHasEveryField) {
  std::ostringstream out;
  UpdateLog log(&out);
  UpdateRecord u;
  u.map_sequence = 3;
  u.n_poses = 10;
  u.n_landmarks = 2;
  u.m = 14;
  u.measurements = 4;
  u.included = 4;
  u.queue_depth = 1;
  u.latency_newest_ms = 1.25;
  u.latency_oldest_ms = 2.5;
  u.wait_ms = 0.125;
  u.apply_ms = 0.0625;
  u.solve_ms = 0.75;
  u.publish_ms = 0.3125;
  u.prepare_ms = 0.5;
  u.certify_ms = 0.25;
  u.rank = 2;
  u.escalations = 1;
  u.certified = true;
  u.dissection = true;
  u.objective = 12.5;
  u.relative_gap = 1e-9;
  log.log_update(u);
  const std::string line = out.str();
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);  // one line
  for (const char* field :
       {"\"event\":\"update\"", "\"map_seq\":3", "\"n_poses\":10", "\"n_landmarks\":2", "\"m\":14",
        "\"measurements\":4", "\"queue_depth\":1", "\"latency_newest_ms\":1.25",
        "\"latency_oldest_ms\":2.5", "\"wait_ms\":0.125", "\"apply_ms\":0.0625",
        "\"solve_ms\":0.75", "\"publish_ms\":0.3125", "\"prepare_ms\":0.5", "\"certify_ms\":0.25", "\"rank\":2",
        "\"escalations\":1", "\"certified\":true", "\"trivial\":false", "\"dissection\":true", "\"objective\":12.5",
        "\"relative_gap\":1.0000000000000001e-09", "\"utime\":"}) {
    EXPECT_NE(line.find(field), std::string::npos) << field << " missing in " << line;
  }
  EXPECT_EQ(line.find("error"), std::string::npos);
}

TEST(UpdateLog, MissingLatencyIsNullAndErrorsAreLogged) {
  std::ostringstream out;
  UpdateLog log(&out);
  UpdateRecord u;
  u.error = "graph is \"empty\"";
  log.log_update(u);
  EXPECT_NE(out.str().find("\"latency_newest_ms\":null"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("\"publish_ms\":null"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("\"error\":\"graph is \\\"empty\\\"\""), std::string::npos);
}

TEST(UpdateLog, RejectionLineNamesReasonChannelAndKey) {
  std::ostringstream out;
  UpdateLog log(&out);
  Rejection r;
  r.reason = RejectReason::kSelfLoop;
  r.message = "self-loop on pose 4";
  r.has_key = true;
  r.source = 2;
  r.sequence = 9;
  log.log_rejection(r, "CPLSLAM_POSE");
  Rejection u;
  u.reason = RejectReason::kUndecodable;
  u.message = "undecodable";
  log.log_rejection(u, "CPLSLAM_BATCH");
  std::istringstream lines(out.str());
  std::string first, second;
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_NE(first.find("\"event\":\"rejected\""), std::string::npos);
  EXPECT_NE(first.find("\"reason\":\"self_loop\""), std::string::npos);
  EXPECT_NE(first.find("\"channel\":\"CPLSLAM_POSE\""), std::string::npos);
  EXPECT_NE(first.find("\"source\":2,\"sequence\":9"), std::string::npos) << first;
  EXPECT_NE(first.find("\"message\":\"self-loop on pose 4\""), std::string::npos);
  EXPECT_EQ(second.find("\"source\""), std::string::npos) << second;
}

TEST(UpdateLog, DisabledLogWritesNothingAndBadPathThrows) {
  UpdateLog off("");
  EXPECT_FALSE(off.enabled());
  off.log_event("start", "nothing");
  EXPECT_THROW(UpdateLog("/nonexistent-dir/x/log.jsonl"), std::runtime_error);
}

TEST(UpdateLog, FileIsAppendedLineByLine) {
  const std::string path = ::testing::TempDir() + "cplslam_update_log_test.jsonl";
  std::remove(path.c_str());
  {
    UpdateLog log(path);
    log.log_event("start", "one");
  }
  {
    UpdateLog log(path);
    log.log_event("stop", "two");
  }
  std::ifstream in(path);
  std::string a, b, c;
  ASSERT_TRUE(std::getline(in, a));
  ASSERT_TRUE(std::getline(in, b));
  EXPECT_FALSE(std::getline(in, c));
  EXPECT_NE(a.find("\"event\":\"start\""), std::string::npos);
  EXPECT_NE(b.find("\"message\":\"two\""), std::string::npos);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cplslam::daemon
