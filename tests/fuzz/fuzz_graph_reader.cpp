// libFuzzer target: any bytes as a g2o/TORO file. The reader (and the
// solvability check) must either return a graph or throw cplslam::InputError
// with a message naming the input; anything else (crash, other exception,
// sanitizer report) is a finding. The first byte picks the reader options.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "cplslam/errors.h"
#include "cplslam/graph_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  cplslam::ReadOptions options;
  std::ostringstream warnings;
  options.skip_unknown_tags = (data[0] & 1) != 0;
  options.warnings = (data[0] & 2) != 0 ? &warnings : nullptr;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  try {
    const cplslam::MeasurementGraph graph = cplslam::read_graph(in, "fuzz.g2o", options);
    graph.check_solvable();
  } catch (const cplslam::ParseError& e) {
    if (std::string(e.what()).rfind("fuzz.g2o:", 0) != 0) std::abort();  // must name the input
  } catch (const cplslam::InputError& e) {
    if (std::string(e.what()).empty()) std::abort();
  }
  return 0;
}
