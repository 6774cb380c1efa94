#include "daemon/update_log.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "daemon/messages.h"

namespace cplslam::daemon {

namespace {

// Builds {"k":v,...} in insertion order.
class JsonObject {
 public:
  JsonObject& raw(const char* key, const std::string& value) {
    os_ << (first_ ? "{" : ",") << '"' << key << "\":" << value;
    first_ = false;
    return *this;
  }
  JsonObject& str(const char* key, const std::string& v) { return raw(key, json_string(v)); }
  JsonObject& num(const char* key, double v) { return raw(key, json_number(v)); }
  JsonObject& integer(const char* key, std::int64_t v) { return raw(key, std::to_string(v)); }
  JsonObject& boolean(const char* key, bool v) { return raw(key, v ? "true" : "false"); }
  std::string done() {
    os_ << (first_ ? "{}" : "}");
    return os_.str();
  }

 private:
  std::ostringstream os_;
  bool first_ = true;
};

}  // namespace

UpdateLog::UpdateLog(const std::string& path) {
  if (path.empty()) return;
  if (path == "-") {
    out_ = &std::cout;
    return;
  }
  file_.open(path, std::ios::out | std::ios::app);
  if (!file_) throw std::runtime_error("cannot open log file '" + path + "' for appending");
  out_ = &file_;
}

UpdateLog::UpdateLog(std::ostream* out) : out_(out) {}

void UpdateLog::write_line(const std::string& line) {
  if (out_ == nullptr) return;
  std::lock_guard<std::mutex> lock(mutex_);
  *out_ << line << '\n';
  out_->flush();
}

void UpdateLog::log_update(const UpdateRecord& u) {
  if (!enabled()) return;
  JsonObject o;
  o.str("event", "update")
      .integer("utime", now_utime())
      .integer("map_seq", u.map_sequence)
      .integer("n_poses", u.n_poses)
      .integer("n_landmarks", u.n_landmarks)
      .integer("m", u.m)
      .integer("measurements", u.measurements)
      .integer("included", u.included)
      .integer("pending", u.pending)
      .integer("queue_depth", u.queue_depth)
      .num("latency_newest_ms", u.latency_newest_ms < 0 ? NAN : u.latency_newest_ms)
      .num("latency_oldest_ms", u.latency_oldest_ms < 0 ? NAN : u.latency_oldest_ms)
      .num("wait_ms", u.wait_ms < 0 ? NAN : u.wait_ms)
      .num("apply_ms", u.apply_ms < 0 ? NAN : u.apply_ms)
      .num("solve_ms", u.solve_ms)
      .num("prepare_ms", u.prepare_ms)
      .num("publish_ms", u.publish_ms < 0 ? NAN : u.publish_ms)
      .num("certify_ms", u.certify_ms)
      .integer("rank", u.rank)
      .integer("escalations", u.escalations)
      .integer("iterations", u.iterations)
      .boolean("certified", u.certified)
      .boolean("trivial", u.trivial)
      .boolean("refined", u.refined)
      .boolean("dissection", u.dissection)
      .num("objective", u.objective)
      .num("relative_gap", u.relative_gap);
  if (!u.exactness.empty())
    o.str("exactness", u.exactness).str("exactness_reason", u.exactness_reason).num("exactness_ms", u.exactness_ms);
  if (!u.error.empty()) o.str("error", u.error);
  write_line(o.done());
}

void UpdateLog::log_rejection(const Rejection& r, const std::string& channel) {
  if (!enabled()) return;
  JsonObject o;
  o.str("event", "rejected")
      .integer("utime", now_utime())
      .str("channel", channel)
      .str("reason", reason_name(r.reason));
  if (r.has_key) o.integer("source", r.source).integer("sequence", r.sequence);
  o.str("message", r.message);
  write_line(o.done());
}

void UpdateLog::log_event(const std::string& event, const std::string& message) {
  if (!enabled()) return;
  JsonObject o;
  o.str("event", event).integer("utime", now_utime()).str("message", message);
  write_line(o.done());
}

void UpdateLog::flush() {
  if (out_ == nullptr) return;
  std::lock_guard<std::mutex> lock(mutex_);
  out_->flush();
}

}  // namespace cplslam::daemon
