// Reading pose/landmark graphs from g2o and TORO text files.
#pragma once

#include <istream>
#include <ostream>
#include <string>

#include "cplslam/measurement_graph.h"

namespace cplslam {

struct ReadOptions {
  // Unknown tags are an error by default; with this set, they are skipped and
  // a warning "file:line: skipped unknown tag X" is written to `warnings`.
  bool skip_unknown_tags = false;
  std::ostream* warnings = nullptr;
};

// Tags understood:
//   g2o:  EDGE_SE2 i j dx dy dth I11 I12 I13 I22 I23 I33
//         VERTEX_SE2 id x y th          (optional initial guess)
//         LANDMARK2 pose lm dx dy I11 I12 I22
//         EDGE_SE2_XY pose lm dx dy I11 I12 I22
//         VERTEX_XY id x y              (optional initial guess)
//   TORO: EDGE2 i j dx dy dth Ixx Ixy Iyy Itt Ixt Iyt
//         VERTEX2 id x y th
// Blank lines and comments ('#' to end of line) are skipped. Any malformed line
// throws ParseError naming name:line and the reason. The graph's connectivity
// is not checked here (see MeasurementGraph::check_solvable).
MeasurementGraph read_graph(std::istream& in, const std::string& name,
                            const ReadOptions& options = {});
// Opens `path` (ParseError "path:0: cannot open" if it cannot) and reads it.
MeasurementGraph read_graph_file(const std::string& path, const ReadOptions& options = {});

}  // namespace cplslam
