// JSON text for the tools' and cplslamd's output (cplslam-solve --json, the
// daemon's JSON Lines log): one escaping and one number format for both.
#pragma once

#include <string>

namespace cplslam {

// A quoted JSON string: quotes, backslashes and control characters escaped.
std::string json_string(const std::string& s);
// A JSON number that round-trips the double (%.17g), or null when not finite.
std::string json_number(double v);

}  // namespace cplslam
