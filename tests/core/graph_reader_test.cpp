// g2o / TORO reader: accepted syntax, every error class with its message, id
// conventions of the public datasets, and counts for all 20 benchmark files.
#include "cplslam/graph_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "cplslam/errors.h"

namespace cplslam {
namespace {

namespace fs = std::filesystem;

MeasurementGraph parse(const std::string& text, const ReadOptions& options = {}) {
  std::istringstream in(text);
  return read_graph(in, "in.g2o", options);
}

// what() of the ParseError for `text` ("" and a failure if it parses).
std::string parse_error(const std::string& text, const ReadOptions& options = {}) {
  try {
    parse(text, options);
  } catch (const ParseError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ParseError for:\n" << text;
  return "";
}

const char* const kEdge = "EDGE_SE2 0 1 1 2 0.5 4 1 0.5 3 -0.2 10\n";

// --- accepted input ---------------------------------------------------------

TEST(GraphReader, ParsesG2oPoseGraph) {
  const MeasurementGraph g = parse(
      "VERTEX_SE2 0 0 0 0\n"
      "VERTEX_SE2 1 1.5 -2 0.25\n"
      "EDGE_SE2 0 1 1.5 -2 0.25 100 0 0 500 0 250\n"
      "EDGE_SE2 1 2 1 0 -3.1 100 0 0 500 0 250\n");
  ASSERT_EQ(g.num_poses(), 3u);
  EXPECT_EQ(g.num_landmarks(), 0u);
  ASSERT_EQ(g.pose_measurements().size(), 2u);
  const PoseMeasurement& m = g.pose_measurements()[0];
  EXPECT_EQ(m.from, 0);
  EXPECT_EQ(m.to, 1);
  EXPECT_EQ(m.dx, 1.5);
  EXPECT_EQ(m.dy, -2);
  EXPECT_EQ(m.dtheta, 0.25);
  EXPECT_DOUBLE_EQ(m.kappa, 500);
  EXPECT_DOUBLE_EQ(m.tau, 2.0 / (1.0 / 100 + 1.0 / 500));
  EXPECT_EQ(g.pose_measurements()[1].dtheta, -3.1);
  ASSERT_EQ(g.pose_guesses().size(), 2u);
  EXPECT_EQ(g.pose_guesses().at(1).x, 1.5);
  EXPECT_EQ(g.pose_guesses().at(1).y, -2);
  EXPECT_EQ(g.pose_guesses().at(1).theta, 0.25);
}

TEST(GraphReader, ParsesLandmarksBothTags) {
  const MeasurementGraph g = parse(
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
      "LANDMARK2 0 5 2 3 4 0 4\n"
      "EDGE_SE2_XY 1 0 -1 0.5 5 -1.5 2\n"
      "VERTEX_XY 5 2 3\n");
  ASSERT_EQ(g.num_landmarks(), 2u);
  EXPECT_EQ(g.landmark_ids(), (std::vector<LandmarkId>{5, 0}));
  ASSERT_EQ(g.landmark_measurements().size(), 2u);
  const LandmarkMeasurement& a = g.landmark_measurements()[0];
  EXPECT_EQ(a.pose, 0);
  EXPECT_EQ(a.landmark, 5);
  EXPECT_EQ(a.dx, 2);
  EXPECT_EQ(a.dy, 3);
  EXPECT_DOUBLE_EQ(a.nu, 4);
  const LandmarkMeasurement& b = g.landmark_measurements()[1];
  EXPECT_EQ(b.pose, 1);
  EXPECT_EQ(b.landmark, 0);  // landmark 0 is not pose 0
  EXPECT_DOUBLE_EQ(b.nu, landmark_weight_from_information({5, -1.5, 2}));
  EXPECT_EQ(g.landmark_guesses().at(5).x, 2);
  EXPECT_EQ(g.landmark_guesses().at(5).y, 3);
}

TEST(GraphReader, ToroInformationOrderIsConverted) {
  // The same information matrix, I = [[4, 1, 0.5], [1, 3, -0.2], [0.5, -0.2, 10]],
  // in TORO order (xx xy yy tt xt yt) and in g2o order (xx xy xt yy yt tt).
  const MeasurementGraph toro = parse("EDGE2 0 1 1 2 0.5 4 1 3 10 0.5 -0.2\n");
  const MeasurementGraph g2o = parse("EDGE_SE2 0 1 1 2 0.5 4 1 0.5 3 -0.2 10\n");
  ASSERT_EQ(toro.pose_measurements().size(), 1u);
  const PoseMeasurement& t = toro.pose_measurements()[0];
  const PoseMeasurement& g = g2o.pose_measurements()[0];
  EXPECT_DOUBLE_EQ(t.kappa, 20);  // 2 I_tt
  EXPECT_DOUBLE_EQ(t.tau, 2 * (4 * 3 - 1) / 7.0);
  EXPECT_EQ(t.kappa, g.kappa);
  EXPECT_EQ(t.tau, g.tau);
  EXPECT_EQ(t.dx, g.dx);
  EXPECT_EQ(t.dtheta, g.dtheta);
  // Read in g2o order, these TORO numbers would give kappa = 2 * (-0.2).
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 2 0.5 4 1 3 10 0.5 -0.2\n"),
            "in.g2o:1: information matrix is not positive definite");
  // A TORO matrix that is positive definite only when read in TORO order.
  const MeasurementGraph t2 = parse("EDGE2 0 1 0 0 0 2 0 2 5 1.9 0\n");
  EXPECT_DOUBLE_EQ(t2.pose_measurements()[0].kappa, 10);
  const MeasurementGraph v = parse("VERTEX2 3 1 2 0.5\nEDGE2 3 4 1 0 0 1 0 1 1 0 0\n");
  EXPECT_EQ(v.pose_guesses().at(3).theta, 0.5);
  EXPECT_EQ(v.pose_ids(), (std::vector<PoseId>{3, 4}));
}

TEST(GraphReader, BlankLinesAreSkippedNotRepeated) {
  // The reference code repeats the previous edge on a blank line; we must not.
  const MeasurementGraph g = parse(std::string(kEdge) + "\n\n   \t \n" +
                                   "EDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n\n");
  EXPECT_EQ(g.pose_measurements().size(), 2u);
  EXPECT_EQ(g.num_poses(), 3u);
}

TEST(GraphReader, CommentsWhitespaceAndLineEndings) {
  const MeasurementGraph g = parse(
      "\xEF\xBB\xBF# a header comment\n"
      "   # indented comment\n"
      "EDGE_SE2\t0\t1  1 2 0.5   4 1 0.5 3 -0.2 10   # trailing comment\r\n"
      "EDGE_SE2 1 2 +1 -0 .5 1e0 0 0 1E+0 0 1.0\r\n"
      "#EDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 2 3 1 0 0 1 0 0 1 0 1");  // no final newline
  ASSERT_EQ(g.pose_measurements().size(), 3u);
  EXPECT_EQ(g.pose_measurements()[1].dx, 1);
  EXPECT_EQ(g.pose_measurements()[1].dtheta, 0.5);
  EXPECT_EQ(g.pose_measurements()[2].to, 3);
}

TEST(GraphReader, IdsAreArbitrary64BitIntegers) {
  const MeasurementGraph g = parse(
      "EDGE_SE2 -9223372036854775808 9223372036854775807 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 9223372036854775807 -42 1 0 0 1 0 0 1 0 1\n"
      "LANDMARK2 -42 9223372036854775807 1 0 1 0 1\n");
  EXPECT_EQ(g.pose_ids(), (std::vector<PoseId>{std::numeric_limits<PoseId>::min(),
                                               std::numeric_limits<PoseId>::max(), -42}));
  EXPECT_EQ(g.landmark_ids(), (std::vector<LandmarkId>{std::numeric_limits<LandmarkId>::max()}));
}

TEST(GraphReader, TinyNumbersUnderflowToZero) {
  const MeasurementGraph g = parse("EDGE_SE2 0 1 1e-400 0 0 1 0 0 1 0 1\n");
  EXPECT_EQ(g.pose_measurements()[0].dx, 0.0);
}

TEST(GraphReader, EmptyInputGivesEmptyGraph) {
  const MeasurementGraph g = parse("\n# nothing here\n\n");
  EXPECT_EQ(g.num_poses(), 0u);
  EXPECT_THROW(g.check_solvable(), EmptyGraphError);
}

// --- errors: each names file:line and the reason ----------------------------

TEST(GraphReaderErrors, WrongFieldCount) {
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 2 3 1 0 0 1\n"), "in.g2o:1: EDGE_SE2 expects 11 fields, got 9");
  EXPECT_EQ(parse_error("EDGE_SE2\n"), "in.g2o:1: EDGE_SE2 expects 11 fields, got 0");
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 2 3 1 0 0 1 0 1 7 8 9 10 11 12 13 14\n"),
            "in.g2o:1: EDGE_SE2 expects 11 fields, got 19");
  EXPECT_EQ(parse_error("EDGE2 0 1 1 2 3 1 0 1 1 0\n"), "in.g2o:1: EDGE2 expects 11 fields, got 10");
  EXPECT_EQ(parse_error("LANDMARK2 0 1 1 2 1 0\n"), "in.g2o:1: LANDMARK2 expects 7 fields, got 6");
  EXPECT_EQ(parse_error("EDGE_SE2_XY 0 1 1 2 1 0 1 5\n"),
            "in.g2o:1: EDGE_SE2_XY expects 7 fields, got 8");
  EXPECT_EQ(parse_error("VERTEX_SE2 0 1 2\n"), "in.g2o:1: VERTEX_SE2 expects 4 fields, got 3");
  EXPECT_EQ(parse_error("VERTEX2 0 1 2 3 4\n"), "in.g2o:1: VERTEX2 expects 4 fields, got 5");
  EXPECT_EQ(parse_error("VERTEX_XY 0 1\n"), "in.g2o:1: VERTEX_XY expects 3 fields, got 2");
  // A comment does not count as fields.
  EXPECT_EQ(parse_error("VERTEX_XY 0 1 # 2\n"), "in.g2o:1: VERTEX_XY expects 3 fields, got 2");
}

TEST(GraphReaderErrors, LineNumbersCountBlankAndCommentLines) {
  try {
    parse(std::string("# header\n") + kEdge + "\n\n" + "EDGE_SE2 1 2 1 0 0 1 0 0 1 0\n");
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "in.g2o");
    EXPECT_EQ(e.line(), 5u);
    EXPECT_EQ(e.reason(), "EDGE_SE2 expects 11 fields, got 10");
    EXPECT_STREQ(e.what(), "in.g2o:5: EDGE_SE2 expects 11 fields, got 10");
  }
  // CRLF files number lines the same way.
  EXPECT_EQ(parse_error(std::string("EDGE_SE2 0 1 1 2 0.5 4 1 0.5 3 -0.2 10\r\n\r\nFOO\r\n")),
            "in.g2o:3: unknown tag 'FOO'");
}

TEST(GraphReaderErrors, BadNumbers) {
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 abc 2 0.5 4 1 0.5 3 -0.2 10\n"),
            "in.g2o:1: invalid number 'abc' for dx");
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 2 0.5 4x 1 0.5 3 -0.2 10\n"),
            "in.g2o:1: invalid number '4x' for I11");
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 2 0.5 4 1 0.5 3 -0.2 1,0\n"),
            "in.g2o:1: invalid number '1,0' for I33");
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 +-2 0.5 4 1 0.5 3 -0.2 10\n"),
            "in.g2o:1: invalid number '+-2' for dy");
  EXPECT_EQ(parse_error("EDGE2 0 1 1 2 0.5 4 1 3 10 0x1 -0.2\n"),
            "in.g2o:1: invalid number '0x1' for Ixt");
  EXPECT_EQ(parse_error("LANDMARK2 0 1 1 2 1 0 -\n"), "in.g2o:1: invalid number '-' for I22");
  EXPECT_EQ(parse_error("VERTEX_SE2 0 1 2 th\n"), "in.g2o:1: invalid number 'th' for theta");
}

TEST(GraphReaderErrors, NonFiniteNumbers) {
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 2 nan 4 1 0.5 3 -0.2 10\n"),
            "in.g2o:1: non-finite value 'nan' for dtheta");
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1 2 0.5 4 1 0.5 3 -0.2 inf\n"),
            "in.g2o:1: non-finite value 'inf' for I33");
  EXPECT_EQ(parse_error("LANDMARK2 0 1 -INF 2 1 0 1\n"), "in.g2o:1: non-finite value '-INF' for dx");
  EXPECT_EQ(parse_error("VERTEX_XY 3 NaN 1\n"), "in.g2o:1: non-finite value 'NaN' for x");
  EXPECT_EQ(parse_error("EDGE_SE2 0 1 1e999 2 0.5 4 1 0.5 3 -0.2 10\n"),
            "in.g2o:1: value '1e999' for dx is out of range");
  EXPECT_EQ(parse_error("VERTEX_SE2 0 1 -2e400 0\n"), "in.g2o:1: value '-2e400' for y is out of range");
}

TEST(GraphReaderErrors, BadIds) {
  EXPECT_EQ(parse_error("EDGE_SE2 0 1.0 1 2 0.5 4 1 0.5 3 -0.2 10\n"),
            "in.g2o:1: invalid pose id '1.0'");
  EXPECT_EQ(parse_error("EDGE_SE2 a 1 1 2 0.5 4 1 0.5 3 -0.2 10\n"), "in.g2o:1: invalid pose id 'a'");
  EXPECT_EQ(parse_error("LANDMARK2 0 x7 1 2 1 0 1\n"), "in.g2o:1: invalid landmark id 'x7'");
  EXPECT_EQ(parse_error("EDGE_SE2 0 9223372036854775808 1 2 0.5 4 1 0.5 3 -0.2 10\n"),
            "in.g2o:1: pose id '9223372036854775808' does not fit in a 64-bit integer");
  EXPECT_EQ(parse_error("VERTEX_XY -99999999999999999999 0 0\n"),
            "in.g2o:1: landmark id '-99999999999999999999' does not fit in a 64-bit integer");
}

TEST(GraphReaderErrors, InformationNotPositiveDefinite) {
  EXPECT_EQ(parse_error(std::string(kEdge) + "EDGE_SE2 1 2 1 0 0 1 0 0.9 1 0.9 1\n"),
            "in.g2o:2: information matrix is not positive definite");
  EXPECT_EQ(parse_error("EDGE_SE2 1 2 1 0 0 0 0 0 0 0 0\n"),
            "in.g2o:1: information matrix is not positive definite");
  EXPECT_EQ(parse_error("LANDMARK2 0 1 1 2 1 2 1\n"),
            "in.g2o:1: information matrix is not positive definite");
  EXPECT_EQ(parse_error("EDGE2 0 1 1 2 0.5 1 0 1 -1 0 0\n"),
            "in.g2o:1: information matrix is not positive definite");
}

TEST(GraphReaderErrors, SelfLoop) {
  EXPECT_EQ(parse_error(std::string(kEdge) + kEdge + "EDGE_SE2 7 7 1 2 0.5 4 1 0.5 3 -0.2 10\n"),
            "in.g2o:3: self-loop on pose 7");
  EXPECT_EQ(parse_error("EDGE2 -3 -3 1 2 0.5 1 0 1 1 0 0\n"), "in.g2o:1: self-loop on pose -3");
  // Pose 7 seeing landmark 7 is not a self-loop (separate key spaces).
  EXPECT_EQ(parse("LANDMARK2 7 7 1 2 1 0 1\n").landmark_measurements().size(), 1u);
}

TEST(GraphReaderErrors, UnknownTag) {
  EXPECT_EQ(parse_error(std::string(kEdge) + "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n"),
            "in.g2o:2: unknown tag 'VERTEX_SE3:QUAT'");
  // Tags are case-sensitive.
  EXPECT_EQ(parse_error("edge_se2 0 1 1 2 0.5 4 1 0.5 3 -0.2 10\n"), "in.g2o:1: unknown tag 'edge_se2'");
}

TEST(GraphReaderErrors, UnknownTagSkippedWithWarning) {
  std::ostringstream warnings;
  ReadOptions options;
  options.skip_unknown_tags = true;
  options.warnings = &warnings;
  const MeasurementGraph g = parse(std::string("FIX 0\n") + kEdge + "PARAMS_SE2OFFSET 0 0 0 0\n", options);
  EXPECT_EQ(g.pose_measurements().size(), 1u);
  EXPECT_EQ(warnings.str(),
            "in.g2o:1: skipped unknown tag FIX\n"
            "in.g2o:3: skipped unknown tag PARAMS_SE2OFFSET\n");

  // Skipping without a warning stream is silent; known tags are still checked.
  ReadOptions silent;
  silent.skip_unknown_tags = true;
  EXPECT_EQ(parse("FIX 0\n", silent).num_poses(), 0u);
  EXPECT_EQ(parse_error("FIX 0\nEDGE_SE2 0 1\n", silent), "in.g2o:2: EDGE_SE2 expects 11 fields, got 2");
}

TEST(GraphReaderErrors, ManyUnknownTagLinesAreSummarized) {
  std::ostringstream warnings;
  ReadOptions options;
  options.skip_unknown_tags = true;
  options.warnings = &warnings;
  std::string text;
  for (int i = 0; i < 13; ++i) text += "FOO\n";
  parse(text, options);
  std::string expected;
  for (int i = 1; i <= 10; ++i) expected += "in.g2o:" + std::to_string(i) + ": skipped unknown tag FOO\n";
  expected += "in.g2o: skipped 3 more lines with unknown tag FOO\n";
  EXPECT_EQ(warnings.str(), expected);
}

TEST(GraphReader, WarnsAboutGuessesWithoutMeasurements) {
  std::ostringstream warnings;
  ReadOptions options;
  options.warnings = &warnings;
  const MeasurementGraph g = parse(
      "VERTEX_SE2 0 0 0 0\n"
      "VERTEX_SE2 1 1 0 0\n"
      "VERTEX_SE2 9 5 0 0\n"
      "VERTEX_XY 3 1 1\n"
      "VERTEX_SE2 8 5 0 0\n"
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n",
      options);
  EXPECT_EQ(g.num_poses(), 2u);
  EXPECT_EQ(g.pose_guesses().size(), 4u);  // kept, but not poses of the graph
  EXPECT_EQ(warnings.str(),
            "in.g2o:3: pose 9 has an initial guess but no measurement; ignored (2 such poses)\n"
            "in.g2o:4: landmark 3 has an initial guess but no measurement; ignored\n");
  warnings.str("");
  parse("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", options);
  EXPECT_EQ(warnings.str(), "");
}

TEST(GraphReaderErrors, DuplicateVertex) {
  EXPECT_EQ(parse_error("VERTEX_SE2 5 0 0 0\n\nVERTEX_SE2 5 1 0 0\n"),
            "in.g2o:3: duplicate VERTEX_SE2 for pose 5 (first defined on line 1)");
  EXPECT_EQ(parse_error("VERTEX_SE2 5 0 0 0\nVERTEX2 5 1 0 0\n"),
            "in.g2o:2: duplicate VERTEX2 for pose 5 (first defined on line 1)");
  EXPECT_EQ(parse_error("VERTEX_XY 2 0 0\nVERTEX_XY 2 0 0\n"),
            "in.g2o:2: duplicate VERTEX_XY for landmark 2 (first defined on line 1)");
  // A pose and a landmark may share an id.
  const MeasurementGraph g = parse("VERTEX_SE2 2 0 0 0\nVERTEX_XY 2 1 1\n");
  EXPECT_EQ(g.pose_guesses().size(), 1u);
  EXPECT_EQ(g.landmark_guesses().size(), 1u);
}

TEST(GraphReaderErrors, FileErrors) {
  const std::string missing = std::string(CPLSLAM_TEST_DATA_DIR) + "/no_such_file.g2o";
  try {
    read_graph_file(missing);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_EQ(e.line(), 0u);
    EXPECT_EQ(e.reason(), "cannot open file");
    EXPECT_EQ(std::string(e.what()), missing + ":0: cannot open file");
  }
  const std::string dir = fs::temp_directory_path().string();
  try {
    read_graph_file(dir);
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 0u);
    EXPECT_EQ(std::string(e.what()), dir + ":0: cannot read file (is a directory)");
  }
}

TEST(GraphReaderErrors, FileNameAppearsInMessages) {
  const fs::path path = fs::temp_directory_path() / ("cplslam_reader_test_" +
                                                     std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                                     ".g2o");
  {
    std::ofstream out(path);
    out << kEdge << "EDGE_SE2 1 2 1 0 0 1 0 0 1 0\n";
  }
  try {
    read_graph_file(path.string());
    FAIL() << "expected ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ":2: EDGE_SE2 expects 11 fields, got 10");
  }
  fs::remove(path);
}

// --- datasets ---------------------------------------------------------------

struct DatasetCounts {
  const char* file;
  std::size_t edge_se2, vertex_se2, landmark2;  // lines per tag (grep -c)
  std::size_t poses, landmarks;                  // distinct ids
};

// Tag-line counts from `awk '{print $1}' FILE | sort | uniq -c`, distinct ids
// from awk over the edges' id columns.
const DatasetCounts kDatasets[] = {
    {"CSAIL.g2o", 1172, 0, 0, 1045, 0},         {"FR079.g2o", 1217, 989, 0, 989, 0},
    {"M3500.g2o", 5453, 3500, 0, 3500, 0},      {"M3500a.g2o", 5453, 3500, 0, 3500, 0},
    {"M3500b.g2o", 5453, 3500, 0, 3500, 0},     {"M3500c.g2o", 5453, 3500, 0, 3500, 0},
    {"MITb.g2o", 827, 808, 0, 808, 0},          {"ais2klinik.g2o", 16727, 15115, 0, 15115, 0},
    {"city10000.g2o", 20687, 10000, 0, 10000, 0}, {"cityTrees10000.g2o", 9999, 0, 4443, 10000, 100},
    {"intel.g2o", 2512, 1728, 0, 1728, 0},      {"kitti_00.g2o", 4677, 0, 0, 4541, 0},
    {"kitti_02.g2o", 4703, 0, 0, 4661, 0},      {"kitti_05.g2o", 2826, 0, 0, 2761, 0},
    {"kitti_06.g2o", 1150, 0, 0, 1101, 0},      {"kitti_07.g2o", 1106, 0, 0, 1101, 0},
    {"kitti_08.g2o", 4070, 0, 0, 4071, 0},      {"kitti_09.g2o", 1592, 0, 0, 1591, 0},
    {"manhattan.g2o", 5453, 0, 0, 3500, 0},     {"victoriaPark.g2o", 6968, 0, 3640, 6969, 151},
};

// Test names show the file, not the struct's bytes.
void PrintTo(const DatasetCounts& d, std::ostream* os) { *os << d.file; }

bool have_datasets() { return fs::is_directory(CPLSLAM_DATASET_DIR); }
std::string dataset(const std::string& file) { return std::string(CPLSLAM_DATASET_DIR) + "/" + file; }

// Lines per first token, counted independently of the reader.
std::map<std::string, std::size_t> count_tags(const std::string& path) {
  std::map<std::string, std::size_t> counts;
  std::ifstream in(path);
  std::string line, tag;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    if (fields >> tag) ++counts[tag];
  }
  return counts;
}

class DatasetTest : public ::testing::TestWithParam<DatasetCounts> {};

TEST_P(DatasetTest, ParsedCountsEqualTagLineCounts) {
  if (!have_datasets()) GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  const DatasetCounts& expected = GetParam();
  const std::string path = dataset(expected.file);
  ASSERT_TRUE(fs::exists(path)) << path;

  std::map<std::string, std::size_t> tags = count_tags(path);
  EXPECT_EQ(tags["EDGE_SE2"], expected.edge_se2);
  EXPECT_EQ(tags["VERTEX_SE2"], expected.vertex_se2);
  EXPECT_EQ(tags["LANDMARK2"], expected.landmark2);

  std::ostringstream warnings;
  ReadOptions options;
  options.warnings = &warnings;
  const MeasurementGraph g = read_graph_file(path, options);
  EXPECT_EQ(warnings.str(), "");
  EXPECT_EQ(g.pose_measurements().size(), tags["EDGE_SE2"] + tags["EDGE2"]);
  EXPECT_EQ(g.landmark_measurements().size(), tags["LANDMARK2"] + tags["EDGE_SE2_XY"]);
  EXPECT_EQ(g.pose_guesses().size(), tags["VERTEX_SE2"] + tags["VERTEX2"]);
  EXPECT_EQ(g.landmark_guesses().size(), tags["VERTEX_XY"]);
  EXPECT_EQ(g.num_poses(), expected.poses);
  EXPECT_EQ(g.num_landmarks(), expected.landmarks);
  EXPECT_EQ(g.component_sizes(), (std::vector<std::size_t>{expected.poses + expected.landmarks}));
  EXPECT_NO_THROW(g.check_solvable());
}

INSTANTIATE_TEST_SUITE_P(AllBenchmarks, DatasetTest, ::testing::ValuesIn(kDatasets),
                         [](const ::testing::TestParamInfo<DatasetCounts>& info) {
                           std::string name = info.param.file;
                           name = name.substr(0, name.find('.'));
                           name.erase(std::remove(name.begin(), name.end(), '_'), name.end());
                           return name;
                         });

TEST(Datasets, EveryFileInTheFolderIsCovered) {
  if (!have_datasets()) GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  std::set<std::string> listed, present;
  for (const DatasetCounts& d : kDatasets) listed.insert(d.file);
  for (const auto& entry : fs::directory_iterator(CPLSLAM_DATASET_DIR)) {
    if (entry.path().extension() == ".g2o") present.insert(entry.path().filename().string());
  }
  EXPECT_EQ(listed.size(), 20u);
  EXPECT_EQ(present, listed);
}

TEST(Datasets, VictoriaParkInterleavesPoseAndLandmarkIds) {
  if (!have_datasets()) GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  const MeasurementGraph g = read_graph_file(dataset("victoriaPark.g2o"));
  ASSERT_EQ(g.num_poses(), 6969u);
  ASSERT_EQ(g.num_landmarks(), 151u);
  EXPECT_EQ(g.pose_measurements().size(), 6968u);
  EXPECT_EQ(g.landmark_measurements().size(), 3640u);
  // One id sequence 0..7119 shared out between poses and landmarks: disjoint,
  // together contiguous, so user ids are not compact indices.
  std::set<std::int64_t> all(g.pose_ids().begin(), g.pose_ids().end());
  for (LandmarkId l : g.landmark_ids()) EXPECT_TRUE(all.insert(l).second) << "landmark " << l;
  EXPECT_EQ(all.size(), 7120u);
  EXPECT_EQ(*all.begin(), 0);
  EXPECT_EQ(*all.rbegin(), 7119);
  // The file's first observation: pose 4 sees landmark 5 (compact index 0).
  EXPECT_EQ(g.landmark_index(5), 0u);
  EXPECT_FALSE(g.pose_index(5).has_value());
  const LandmarkMeasurement& first = g.landmark_measurements()[0];
  EXPECT_EQ(first.pose, 4);
  EXPECT_EQ(first.landmark, 5);
  EXPECT_DOUBLE_EQ(first.dx, 11.5387);
  for (std::size_t k = 0; k < g.num_poses(); ++k) EXPECT_EQ(g.pose_index(g.pose_ids()[k]), k);
  for (std::size_t k = 0; k < g.num_landmarks(); ++k) {
    EXPECT_EQ(g.landmark_index(g.landmark_ids()[k]), k);
  }
}

TEST(Datasets, CityTreesReusesIdsForPosesAndLandmarks) {
  if (!have_datasets()) GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  const MeasurementGraph g = read_graph_file(dataset("cityTrees10000.g2o"));
  ASSERT_EQ(g.num_poses(), 10000u);
  ASSERT_EQ(g.num_landmarks(), 100u);
  EXPECT_EQ(g.pose_measurements().size(), 9999u);
  EXPECT_EQ(g.landmark_measurements().size(), 4443u);
  // Landmark ids are exactly 0..99, every one also a pose id.
  std::vector<LandmarkId> lms = g.landmark_ids();
  std::sort(lms.begin(), lms.end());
  for (LandmarkId l = 0; l < 100; ++l) {
    EXPECT_EQ(lms[static_cast<std::size_t>(l)], l);
    EXPECT_TRUE(g.pose_index(l).has_value());
  }
  // The first observation, "LANDMARK2 5 11 ...", is pose 5 seeing landmark 11,
  // not an edge between poses 5 and 11.
  const LandmarkMeasurement& first = g.landmark_measurements()[0];
  EXPECT_EQ(first.pose, 5);
  EXPECT_EQ(first.landmark, 11);
  EXPECT_EQ(g.landmark_index(11), 0u);
  EXPECT_EQ(g.pose_index(11), 11u);  // poses appear in odometry order 0, 1, 2, ...
  EXPECT_DOUBLE_EQ(first.nu, 10.0);  // I = 10 I2: 2 / (0.1 + 0.1)
}

TEST(Datasets, DisconnectedInputIsReported) {
  // A dataset with its one odometry edge between two halves removed.
  if (!have_datasets()) GTEST_SKIP() << "dataset folder " << CPLSLAM_DATASET_DIR << " not found";
  std::ifstream in(dataset("kitti_08.g2o"));
  std::string text, line;
  std::size_t dropped = 0;
  while (std::getline(in, line)) {
    // kitti_08 has no loop closures: every EDGE_SE2 is odometry i -> i+1.
    if (line.rfind("EDGE_SE2 2000 2001 ", 0) == 0) {
      ++dropped;
      continue;
    }
    text += line + "\n";
  }
  ASSERT_EQ(dropped, 1u);
  const MeasurementGraph g = parse(text);
  try {
    g.check_solvable();
    FAIL() << "expected DisconnectedGraphError";
  } catch (const DisconnectedGraphError& e) {
    EXPECT_STREQ(e.what(),
                 "graph is disconnected: 2 components of sizes 2070, 2001 "
                 "(pose 0 is not connected to pose 2001)");
    EXPECT_EQ(e.component_sizes(), (std::vector<std::size_t>{2070, 2001}));
  }
}

}  // namespace
}  // namespace cplslam
