#include "daemon/options.h"

#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace cplslam::daemon {
namespace {

double parse_double(const std::string& flag, const std::string& value) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || value.empty() || !std::isfinite(v)) {
    throw std::invalid_argument(flag + ": expected a number, got '" + value + "'");
  }
  return v;
}

int parse_int(const std::string& flag, const std::string& value) {
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || value.empty()) {
    throw std::invalid_argument(flag + ": expected an integer, got '" + value + "'");
  }
  return v;
}

}  // namespace

std::string usage() {
  const Channels c;
  return "Usage: cplslamd [options]\n"
         "\n"
         "Certified incremental planar graph-SLAM back-end. Receives measurements over LCM,\n"
         "re-solves the graph after every coalesced batch, proves the solution globally\n"
         "optimal (or says it could not) and publishes the map with its certificate.\n"
         "\n"
         "Options:\n"
         "  --lcm-url URL            LCM URL (default: $LCM_DEFAULT_URL if set, else\n"
         "                           udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304;\n"
         "                           keep a recv_buf_size of a few MB with udpm, see README)\n"
         "  --pose-channel NAME      pose_measurement_t input      (default " + c.pose + ")\n"
         "  --landmark-channel NAME  landmark_measurement_t input  (default " + c.landmark + ")\n"
         "  --batch-channel NAME     measurement_batch_t input     (default " + c.batch + ")\n"
         "  --map-channel NAME       certified_map_t output        (default " + c.map + ")\n"
         "  --status-channel NAME    status_t heartbeat output     (default " + c.status + ")\n"
         "  --gap-channel NAME       gap_report_t output (missing sequence numbers per source,\n"
         "                           with every heartbeat)         (default " + c.gaps + ")\n"
         "  --log FILE               append a JSON Lines log (one line per update and per\n"
         "                           rejected message); '-' for standard output (default: none)\n"
         "  --journal DIR            append every accepted measurement to DIR/measurements.journal\n"
         "                           (fdatasync before each map that includes it); on start,\n"
         "                           rebuild the graph from it and publish that map first;\n"
         "                           records it skips are compacted away (atomic rewrite)\n"
         "  --status-period SECONDS  heartbeat period; 0 disables it (default 1)\n"
         "  --refine-idle-ms MS      when nothing arrives for MS ms after a map, refine it to\n"
         "                           the batch solver's tolerance and publish it again with\n"
         "                           refined=true; -1 never (the last map is refined at\n"
         "                           shutdown all the same) (default 200)\n"
         "  --exactness-check on|off\n"
         "                           before publishing a refined map that is not certified,\n"
         "                           check whether the SDP relaxation is exact on its graph:\n"
         "                           certified_map_t.relaxation_exactness says NOT_EXACT when\n"
         "                           no relaxation-based certificate exists for it (costs\n"
         "                           S's smallest eigenpairs: M3500c's median 12.5 ms,\n"
         "                           max 40-49 ms; a measurement arriving stops it)\n"
         "                           (default on)\n"
         "  --spin-us US             after each map, poll for the next measurement for US\n"
         "                           microseconds before sleeping: a solve right after the\n"
         "                           core slept runs slower; 0 sleeps at once (default 3000)\n"
         "  --prepare MODE           where the re-ordering the next solve needs runs once the\n"
         "                           queue is empty after a map: 'idle' on the solver thread\n"
         "                           (a measurement arriving meanwhile waits for it), or\n"
         "                           'background' on another thread (nothing waits; solves\n"
         "                           share the cores with it meanwhile) (default idle)\n"
         "  --reorder-fill-growth G  re-order (AMD) once the certificate's factorization has\n"
         "                           grown by this fraction in flops per graph entry since the\n"
         "                           last ordering (default 0.1)\n"
         "  --dissection-flops-per-node F\n"
         "                           from F factorization flops per node of the last ordering\n"
         "                           on, each re-ordering also tries nested dissection on\n"
         "                           another thread at idle priority and keeps it if it needs\n"
         "                           fewer flops than AMD's; 0 never (default 1000)\n"
         "  --threads N              1 or 2: with 2, large factorizations (from ~1000 poses)\n"
         "                           run half of their rows on a second thread; the maps are\n"
         "                           the same numbers either way (default 2, or 1 if\n"
         "                           $CPLSLAM_THREADS is 1)\n"
         "  --r0 R                   initial staircase rank (default 2)\n"
         "  --max-rank R             give up (uncertified) above this rank (default 10)\n"
         "  -h, --help               show this help\n"
         "\n"
         "SIGINT/SIGTERM: stop receiving, finish the current solve, apply what is queued,\n"
         "refine the last map, publish it, flush the log and exit 0. A second signal skips\n"
         "applying what is queued and the refinement (the solve in progress still completes).\n"
         "Exit status: 0 after a signal, 1 on a start-up error (LCM, log, a corrupt or locked\n"
         "journal), 2 on a bad command line, 3 if the journal could not be written.\n";
}

CommandLine parse_command_line(const std::vector<std::string>& args) {
  CommandLine cl;
  DaemonOptions& o = cl.options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    std::string value;
    bool has_inline_value = false;
    if (flag.rfind("--", 0) == 0) {
      const std::size_t eq = flag.find('=');
      if (eq != std::string::npos) {
        value = flag.substr(eq + 1);
        flag = flag.substr(0, eq);
        has_inline_value = true;
      }
    }
    if (flag == "-h" || flag == "--help") {
      cl.help = true;
      continue;
    }
    auto next = [&]() -> std::string {
      if (has_inline_value) return value;
      if (i + 1 >= args.size()) throw std::invalid_argument(flag + ": missing value");
      return args[++i];
    };
    auto channel = [&]() {
      std::string v = next();
      if (v.empty()) throw std::invalid_argument(flag + ": channel name must not be empty");
      return v;
    };
    if (flag == "--lcm-url") {
      o.lcm_url = next();
    } else if (flag == "--pose-channel") {
      o.channels.pose = channel();
    } else if (flag == "--landmark-channel") {
      o.channels.landmark = channel();
    } else if (flag == "--batch-channel") {
      o.channels.batch = channel();
    } else if (flag == "--map-channel") {
      o.channels.map = channel();
    } else if (flag == "--status-channel") {
      o.channels.status = channel();
    } else if (flag == "--gap-channel") {
      o.channels.gaps = channel();
    } else if (flag == "--log") {
      o.log_path = next();
      if (o.log_path.empty()) throw std::invalid_argument("--log: missing file name");
    } else if (flag == "--journal") {
      o.journal_dir = next();
      if (o.journal_dir.empty()) throw std::invalid_argument("--journal: missing directory");
    } else if (flag == "--status-period") {
      o.status_period = parse_double(flag, next());
      if (o.status_period < 0) throw std::invalid_argument("--status-period: must be >= 0");
    } else if (flag == "--refine-idle-ms") {
      const double ms = parse_double(flag, next());
      if (ms < 0 && ms != -1) throw std::invalid_argument("--refine-idle-ms: must be >= 0, or -1 for never");
      o.refine_idle_s = ms < 0 ? -1 : ms / 1e3;
    } else if (flag == "--exactness-check") {
      const std::string v = next();
      if (v != "on" && v != "off")
        throw std::invalid_argument("--exactness-check: must be 'on' or 'off', not '" + v + "'");
      o.check_exactness = v == "on";
    } else if (flag == "--spin-us") {
      const double us = parse_double(flag, next());
      if (!(us >= 0) || us > 1e6) throw std::invalid_argument("--spin-us: must be in [0, 1000000]");
      o.spin_after_update_s = us / 1e6;
    } else if (flag == "--prepare") {
      const std::string mode = next();
      if (mode != "idle" && mode != "background")
        throw std::invalid_argument("--prepare: must be 'idle' or 'background', not '" + mode + "'");
      o.prepare_in_background = mode == "background";
    } else if (flag == "--reorder-fill-growth") {
      o.solver.reorder_fill_growth = parse_double(flag, next());
      if (!(o.solver.reorder_fill_growth > 0) || o.solver.reorder_fill_growth > 1e3)
        throw std::invalid_argument("--reorder-fill-growth: must be in (0, 1000]");
    } else if (flag == "--dissection-flops-per-node") {
      o.solver.dissection_flops_per_node = parse_double(flag, next());
      if (!(o.solver.dissection_flops_per_node >= 0))
        throw std::invalid_argument("--dissection-flops-per-node: must be >= 0");
    } else if (flag == "--threads") {
      o.solver_threads = parse_int(flag, next());
      if (o.solver_threads != 1 && o.solver_threads != 2) throw std::invalid_argument("--threads: must be 1 or 2");
    } else if (flag == "--r0") {
      o.solver.r0 = parse_int(flag, next());
      if (o.solver.r0 < 1) throw std::invalid_argument("--r0: must be >= 1");
    } else if (flag == "--max-rank") {
      o.solver.max_rank = parse_int(flag, next());
      if (o.solver.max_rank < 1) throw std::invalid_argument("--max-rank: must be >= 1");
    } else {
      throw std::invalid_argument("unknown option '" + args[i] + "' (see --help)");
    }
  }
  if (o.solver.max_rank < o.solver.r0) {
    throw std::invalid_argument("--max-rank (" + std::to_string(o.solver.max_rank) +
                                ") must be >= --r0 (" + std::to_string(o.solver.r0) + ")");
  }
  return cl;
}

}  // namespace cplslam::daemon
