// Command line of cplslamd.
#pragma once

#include <string>
#include <vector>

#include "daemon/daemon.h"

namespace cplslam::daemon {

struct CommandLine {
  DaemonOptions options;
  bool help = false;
};

// Parses argv[1..]. Throws std::invalid_argument naming the bad flag or value.
CommandLine parse_command_line(const std::vector<std::string>& args);

// The --help text (flags, defaults, channel names).
std::string usage();

}  // namespace cplslam::daemon
