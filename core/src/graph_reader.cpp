// g2o / TORO reader. The whole input is read into memory and tokenized in
// place (string_views, std::from_chars), which is locale-independent and fast.
#include "cplslam/graph_reader.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string_view>
#include <sys/stat.h>
#include <system_error>
#include <vector>

#include "cplslam/errors.h"

namespace cplslam {
namespace {

// Longest record has 11 fields after the tag; keep a little slack so the
// field-count message can report the real count of longer lines.
constexpr std::size_t kMaxTokens = 16;
// Warnings per unknown tag before the rest are only counted.
constexpr std::size_t kMaxWarningsPerTag = 10;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

struct Vertex {
  std::int64_t id;
  std::size_t line;
};

// Line of the (only) earlier definition of `id`; a rare, error-path search.
std::size_t first_line(const std::vector<Vertex>& vertices, std::int64_t id) {
  for (const Vertex& v : vertices) {
    if (v.id == id) return v.line;
  }
  return 0;
}

class Reader {
 public:
  Reader(const std::string& name, const ReadOptions& options) : name_(name), options_(options) {}

  MeasurementGraph parse(std::string_view text) {
    // A UTF-8 byte-order mark is not part of the first tag.
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    std::size_t pos = 0;
    while (pos < text.size()) {
      ++line_no_;
      const void* nl = std::memchr(text.data() + pos, '\n', text.size() - pos);
      const std::size_t end =
          nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - text.data()) : text.size();
      parse_line(text.substr(pos, end - pos));
      pos = end + 1;
    }
    for (const auto& [tag, count] : skipped_) {
      if (count > kMaxWarningsPerTag && options_.warnings) {
        *options_.warnings << name_ << ": skipped " << (count - kMaxWarningsPerTag)
                           << " more lines with unknown tag " << tag << "\n";
      }
    }
    if (options_.warnings) warn_unused_vertices();
    return std::move(graph_);
  }

 private:
  [[noreturn]] void fail(const std::string& reason) const {
    throw ParseError(name_, line_no_, reason);
  }

  void parse_line(std::string_view line) {
    // Strip a comment, then split on blanks.
    if (const void* hash = std::memchr(line.data(), '#', line.size())) {
      line = line.substr(0, static_cast<std::size_t>(static_cast<const char*>(hash) - line.data()));
    }
    count_ = 0;
    std::size_t i = 0;
    while (true) {
      while (i < line.size() && is_space(line[i])) ++i;
      if (i == line.size()) break;
      const std::size_t start = i;
      while (i < line.size() && !is_space(line[i])) ++i;
      if (count_ < kMaxTokens) tok_[count_] = line.substr(start, i - start);
      ++count_;
    }
    if (count_ == 0) return;  // blank or comment-only line

    const std::string_view tag = tok_[0];
    if (tag == "EDGE_SE2") {
      pose_edge(tag, false);
    } else if (tag == "LANDMARK2" || tag == "EDGE_SE2_XY") {
      landmark_edge(tag);
    } else if (tag == "VERTEX_SE2" || tag == "VERTEX2") {
      pose_vertex(tag);
    } else if (tag == "VERTEX_XY") {
      landmark_vertex(tag);
    } else if (tag == "EDGE2") {
      pose_edge(tag, true);
    } else {
      unknown_tag(tag);
    }
  }

  void expect_fields(std::string_view tag, std::size_t n) const {
    if (count_ - 1 != n) {
      fail(std::string(tag) + " expects " + std::to_string(n) + " fields, got " +
           std::to_string(count_ - 1));
    }
  }

  // Field k (1-based, after the tag) as a finite double.
  double number(std::size_t k, const char* field) const {
    const std::string_view t = tok_[k];
    const char* b = t.data();
    const char* e = b + t.size();
    // from_chars rejects a leading '+', which printf-style writers may emit.
    if (e - b > 1 && *b == '+' && b[1] != '-' && b[1] != '+') ++b;
    double v = 0;
    const auto [p, ec] = std::from_chars(b, e, v);
    if (p != e || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
      fail("invalid number '" + std::string(t) + "' for " + field);
    }
    if (ec == std::errc::result_out_of_range) {
      // Overflow is an error; underflow is a legitimate (tiny) number.
      const std::string copy(b, e);
      v = std::strtod(copy.c_str(), nullptr);
      if (!std::isfinite(v)) {
        fail("value '" + std::string(t) + "' for " + field + " is out of range");
      }
    }
    if (!std::isfinite(v)) fail("non-finite value '" + std::string(t) + "' for " + field);
    return v;
  }

  // Field k as a 64-bit id.
  std::int64_t id(std::size_t k, const char* kind) const {
    const std::string_view t = tok_[k];
    const char* b = t.data();
    const char* e = b + t.size();
    if (e - b > 1 && *b == '+' && b[1] != '-' && b[1] != '+') ++b;
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(b, e, v);
    if (ec == std::errc::result_out_of_range && p == e) {
      fail(std::string(kind) + " id '" + std::string(t) + "' does not fit in a 64-bit integer");
    }
    if (ec != std::errc() || p != e) fail("invalid " + std::string(kind) + " id '" + std::string(t) + "'");
    return v;
  }

  // EDGE_SE2 i j dx dy dth I11 I12 I13 I22 I23 I33, or TORO's
  // EDGE2 i j dx dy dth Ixx Ixy Iyy Itt Ixt Iyt.
  void pose_edge(std::string_view tag, bool toro) {
    expect_fields(tag, 11);
    static const char* const kG2o[6] = {"I11", "I12", "I13", "I22", "I23", "I33"};
    static const char* const kToro[6] = {"Ixx", "Ixy", "Iyy", "Itt", "Ixt", "Iyt"};
    const PoseId from = id(1, "pose");
    const PoseId to = id(2, "pose");
    const double dx = number(3, "dx"), dy = number(4, "dy"), dth = number(5, "dtheta");
    std::array<double, 6> raw{};
    for (std::size_t k = 0; k < 6; ++k) raw[k] = number(6 + k, toro ? kToro[k] : kG2o[k]);
    // Into g2o's upper-triangular (xx, xy, xt, yy, yt, tt) order.
    const std::array<double, 6> info =
        toro ? std::array<double, 6>{raw[0], raw[1], raw[4], raw[2], raw[5], raw[3]} : raw;
    try {
      graph_.add_pose_measurement(make_pose_measurement(from, to, dx, dy, dth, info));
    } catch (const InvalidMeasurementError& e) {
      fail(e.what());
    }
  }

  // LANDMARK2 / EDGE_SE2_XY pose lm dx dy I11 I12 I22.
  void landmark_edge(std::string_view tag) {
    expect_fields(tag, 7);
    const PoseId pose = id(1, "pose");
    const LandmarkId lm = id(2, "landmark");
    const double dx = number(3, "dx"), dy = number(4, "dy");
    const std::array<double, 3> info{number(5, "I11"), number(6, "I12"), number(7, "I22")};
    try {
      graph_.add_landmark_measurement(make_landmark_measurement(pose, lm, dx, dy, info));
    } catch (const InvalidMeasurementError& e) {
      fail(e.what());
    }
  }

  // VERTEX_SE2 / VERTEX2 id x y th.
  void pose_vertex(std::string_view tag) {
    expect_fields(tag, 4);
    const PoseId pid = id(1, "pose");
    const Pose2 pose{number(2, "x"), number(3, "y"), number(4, "theta")};
    if (graph_.pose_guesses().count(pid)) {
      fail("duplicate " + std::string(tag) + " for pose " + std::to_string(pid) +
           " (first defined on line " + std::to_string(first_line(pose_vertices_, pid)) + ")");
    }
    try {
      graph_.set_pose_guess(pid, pose);
    } catch (const InvalidMeasurementError& e) {
      fail(e.what());
    }
    pose_vertices_.push_back({pid, line_no_});
  }

  // VERTEX_XY id x y.
  void landmark_vertex(std::string_view tag) {
    expect_fields(tag, 3);
    const LandmarkId lid = id(1, "landmark");
    const Point2 p{number(2, "x"), number(3, "y")};
    if (graph_.landmark_guesses().count(lid)) {
      fail("duplicate " + std::string(tag) + " for landmark " + std::to_string(lid) +
           " (first defined on line " + std::to_string(first_line(landmark_vertices_, lid)) +
           ")");
    }
    try {
      graph_.set_landmark_guess(lid, p);
    } catch (const InvalidMeasurementError& e) {
      fail(e.what());
    }
    landmark_vertices_.push_back({lid, line_no_});
  }

  // A VERTEX without any measurement is not part of the graph (and so not of
  // the solution): say so rather than drop it silently.
  void warn_unused_vertices() const {
    auto report = [this](const std::vector<Vertex>& vertices, auto index_of, const char* kind) {
      std::size_t unused = 0;
      const Vertex* first = nullptr;  // vertices are in line order
      for (const Vertex& v : vertices) {
        if (index_of(v.id)) continue;
        ++unused;
        if (!first) first = &v;
      }
      if (unused > 0) {
        *options_.warnings << name_ << ":" << first->line << ": " << kind << " " << first->id
                           << " has an initial guess but no measurement; ignored";
        if (unused > 1) *options_.warnings << " (" << unused << " such " << kind << "s)";
        *options_.warnings << "\n";
      }
    };
    report(pose_vertices_, [this](PoseId i) { return graph_.pose_index(i).has_value(); }, "pose");
    report(landmark_vertices_,
           [this](LandmarkId i) { return graph_.landmark_index(i).has_value(); }, "landmark");
  }

  void unknown_tag(std::string_view tag) {
    if (!options_.skip_unknown_tags) fail("unknown tag '" + std::string(tag) + "'");
    const std::size_t n = ++skipped_[std::string(tag)];
    if (n <= kMaxWarningsPerTag && options_.warnings) {
      *options_.warnings << name_ << ":" << line_no_ << ": skipped unknown tag " << tag << "\n";
    }
  }

  const std::string& name_;
  const ReadOptions& options_;
  MeasurementGraph graph_;
  std::size_t line_no_ = 0;
  std::array<std::string_view, kMaxTokens> tok_{};
  std::size_t count_ = 0;  // tokens on the current line, possibly > kMaxTokens
  // VERTEX lines in file order; the graph's guess maps detect duplicates, these
  // give their line numbers.
  std::vector<Vertex> pose_vertices_;
  std::vector<Vertex> landmark_vertices_;
  std::map<std::string, std::size_t> skipped_;  // ordered: deterministic summary
};

}  // namespace

MeasurementGraph read_graph(std::istream& in, const std::string& name, const ReadOptions& options) {
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw ParseError(name, 0, "cannot read input");
  return Reader(name, options).parse(text);
}

MeasurementGraph read_graph_file(const std::string& path, const ReadOptions& options) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw ParseError(path, 0, "cannot open file");
  std::string text;
  struct stat st {};
  if (::fstat(::fileno(f), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      std::fclose(f);
      throw ParseError(path, 0, "cannot read file (is a directory)");
    }
    // Size hint for regular files only; reading itself stops at EOF.
    if (S_ISREG(st.st_mode) && st.st_size > 0) text.reserve(static_cast<std::size_t>(st.st_size));
  }
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  const bool failed = std::ferror(f) != 0;  // e.g. EISDIR on a directory
  std::fclose(f);
  if (failed) throw ParseError(path, 0, "cannot read file");
  return Reader(path, options).parse(text);
}

}  // namespace cplslam
