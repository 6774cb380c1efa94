// The bad-input corpus (tests/corpus/README.md): every g2o/TORO file through
// the parser and the cplslam-solve CLI, every raw LCM message through the
// daemon's decoder/validator (and, when its sidecar says so, the solver
// worker). Each must give exactly the error its sidecar names; none may
// crash or throw anything else.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "cplslam/errors.h"
#include "cplslam/graph_reader.h"
#include "daemon/daemon_stats.h"
#include "daemon/measurement_queue.h"
#include "daemon/message_validator.h"
#include "daemon/solver_worker.h"
#include "daemon/update_log.h"

namespace cplslam {
namespace {

namespace fs = std::filesystem;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<fs::path> corpus_files(const std::string& sub, const std::string& ext) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(CPLSLAM_CORPUS_DIR) / sub)) {
    if (e.path().extension() == ext) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The sidecar's single line, with {file} replaced by the input's path.
std::string expected_error(const fs::path& input) {
  std::string text = read_bytes(input.string() + ".expected");
  while (!text.empty() && text.back() == '\n') text.pop_back();
  const std::string placeholder = "{file}";
  const auto at = text.find(placeholder);
  if (at != std::string::npos) text.replace(at, placeholder.size(), input.string());
  return text;
}

// What parsing and the solvability check say about a file: the error, or "".
std::string parse_error(const fs::path& input) {
  try {
    const MeasurementGraph g = read_graph_file(input.string());
    g.check_solvable();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Corpus, HasAtLeastThirtyInputs) {
  const std::size_t n = corpus_files("g2o", ".g2o").size() + corpus_files("lcm", ".lcm").size();
  EXPECT_GE(n, 30u);
  for (const auto& f : corpus_files("g2o", ".g2o")) {
    EXPECT_TRUE(fs::exists(f.string() + ".expected")) << f;
  }
  for (const auto& f : corpus_files("lcm", ".lcm")) {
    EXPECT_TRUE(fs::exists(f.string() + ".expected")) << f;
  }
}

TEST(Corpus, G2oParserGivesTheExpectedError) {
  const auto files = corpus_files("g2o", ".g2o");
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const std::string want = expected_error(f);
    ASSERT_FALSE(want.empty());
    EXPECT_EQ(parse_error(f), want);
  }
}

TEST(Corpus, SolveCliExitsTwoWithTheMessage) {
  for (const auto& f : corpus_files("g2o", ".g2o")) {
    SCOPED_TRACE(f.filename().string());
    const std::string cmd = "'" + std::string(CPLSLAM_SOLVE_BIN) + "' '" + f.string() +
                            "' 2>&1 >/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int status = pclose(p);
    ASSERT_TRUE(WIFEXITED(status)) << "cplslam-solve did not exit normally: " << out;
    EXPECT_EQ(WEXITSTATUS(status), 2) << out;
    const std::string want = "cplslam-solve: " + expected_error(f) + "\n";
    EXPECT_NE(out.find(want), std::string::npos) << "stderr: " << out << "\nwant: " << want;
  }
}

// --- LCM messages ---------------------------------------------------------

daemon::MessageKind kind_of(const fs::path& f) {
  const std::string name = f.filename().string();
  if (name.rfind("pose_", 0) == 0) return daemon::MessageKind::kPose;
  if (name.rfind("landmark_", 0) == 0) return daemon::MessageKind::kLandmark;
  if (name.rfind("batch_", 0) == 0) return daemon::MessageKind::kBatch;
  ADD_FAILURE() << "corpus file without a pose_/landmark_/batch_ prefix: " << name;
  return daemon::MessageKind::kPose;
}

// The outcome in the sidecar's format:
//   accepted: N
//   rejected: REASON: MESSAGE        (one line per rejection, in order)
//   pending: N, map: yes|no          (only when the sidecar has the line)
std::string lcm_outcome(const fs::path& f, bool with_worker) {
  const std::string bytes = read_bytes(f);
  daemon::MessageValidator validator;
  daemon::ValidationResult r = validator.decode_and_validate(
      kind_of(f), bytes.data(), bytes.size(), daemon::Clock::now());
  std::ostringstream out;
  out << "accepted: " << r.accepted.size() << "\n";
  for (const auto& rej : r.rejected) {
    out << "rejected: " << daemon::reason_name(rej.reason) << ": " << rej.message << "\n";
  }
  if (with_worker) {
    daemon::MeasurementQueue queue;
    daemon::DaemonStats stats;
    daemon::UpdateLog log;
    daemon::SolverWorker worker(SolverOptions{}, queue, stats, log, nullptr);
    const bool published = worker.update(std::move(r.accepted));
    out << "pending: " << worker.solver().num_pending() << ", map: " << (published ? "yes" : "no")
        << "\n";
  }
  return out.str();
}

TEST(Corpus, LcmMessagesGiveTheExpectedOutcome) {
  const auto files = corpus_files("lcm", ".lcm");
  ASSERT_FALSE(files.empty());
  const bool write = std::getenv("CPLSLAM_CORPUS_WRITE") != nullptr;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const fs::path sidecar = f.string() + ".expected";
    std::string want = read_bytes(sidecar);
    const bool with_worker = want.find("\npending: ") != std::string::npos;
    std::string got;
    ASSERT_NO_THROW(got = lcm_outcome(f, with_worker));
    if (write && want.empty()) {
      // Bootstrapping a new case: write what happens, for review.
      std::ofstream(sidecar, std::ios::binary) << got;
      continue;
    }
    EXPECT_EQ(got, want);
  }
}

}  // namespace
}  // namespace cplslam
