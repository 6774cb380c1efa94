// cplslam-replay: turns a dataset (g2o / TORO, MRPT rawlog, or the City/Tree
// simulator) into the stream a live front-end would produce, over LCM.
// Run with --help for the flags; see replay/README.md.
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cplslam/errors.h"
#include "cplslam/graph_reader.h"
#include "graph_writer.h"
#include "online_order.h"
#include "simulator.h"

#ifdef CPLSLAM_REPLAY_HAVE_MRPT
#include "rawlog_loader.h"
#endif
#ifdef CPLSLAM_REPLAY_HAVE_LCM
#include "lcm_stream.h"
#endif

namespace {

using namespace cplslam;
using namespace cplslam::replay;

const char* kUsage = R"(usage: cplslam-replay [INPUT] [options]

Input (one of):
  FILE.g2o | FILE.toro     graph file, read by the core parser (--input FILE too)
  --rawlog FILE            MRPT rawlog (FILE.rawlog as INPUT is detected too)
  --simulate city|tree     the paper's Section VII simulator

Simulator (defaults are the paper's, per world):
  --n N                    poses                     (city 3000, tree 5000)
  --landmarks N            trees placed (n')         (city 0,    tree 250)
  --p-loop P               loop closure prob. (p_C)  (city 0.1,  tree 0)
  --p-landmark P           sighting prob. (p_L)      (city 0,    tree 0.2)
  --sigma-t M              translational RMSE [m]    (city 0.15, tree 0.05)
  --sigma-r RAD            angular RMSE [rad]        (city 0.05 pi, tree 0.015 pi)
  --sigma-l M              landmark RMSE [m]         (0.05)
  --tau W --kappa W --nu W weights directly (override the sigmas)
  --seed S                 (1)
  --grid N --cell M        grid squares per side (25), square side (1 m)
  --landmark-range M       trees seen within this distance (1 m)
  --output FILE.g2o        write the dataset (and then stop, unless --stream); with a
                           graph file or a rawlog: write its graph as g2o
  --ground-truth FILE      TUM ground truth     (default: FILE.g2o -> FILE.tum)
  --landmarks-truth FILE   true tree positions  (default: FILE.landmarks.txt)
  --stream                 stream even though --output was given

Rawlog:
  --odometry-sigma-xy M --odometry-sigma-theta RAD   when the rawlog has no covariance
  --range-sigma M --yaw-sigma RAD                    when the sensor declares none
  --first-pose-id ID

Stream:
  --lcm-url URL            live LCM (default udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304;
                           'none' = no live stream, e.g. only --write-log). Keep a
                           recv_buf_size of a few MB (<= net.core.rmem_max) with udpm:
                           maps larger than the socket buffer are dropped silently
                           (victoriaPark's exceed the ~208 kB default after ~6000 poses)
  --rate HZ                steps per second (default: as fast as possible)
  --lockstep               send a step, wait for the certified_map_t that includes it
  --timeout S              lockstep timeout per step, reported, not fatal (10)
  --batch K                K steps per measurement_batch_t (default: one message each)
  --source ID              source id of every message (1)
  --first-sequence N       sequence number of the first measurement (0)
  --order id|file          pose order: ascending id (default) or first appearance
  --steps N                send only the first N steps of that order (the graph of
                           its first N poses, as cplslam-solve --first-poses N)
  --drain S                after the last step, wait up to S s for maps (5)
  --wait-refined           drain also until a refined map arrives (cplslamd refines
                           --refine-idle-ms after the stream pauses): --final-map is
                           then at the batch solver's accuracy
  --write-log FILE         also write the stream as an LCM log (file:// provider)
  --latency FILE           per-step JSON Lines of end-to-end latency
  --final-map FILE         write the last map received (VERTEX_SE2 / VERTEX_XY lines,
                           certificate in '#' lines); exit code 3 if none arrived
  --channel-pose / --channel-landmark / --channel-batch / --channel-map NAME
  --channel-gaps NAME      gap_report_t from the daemon (CPLSLAM_GAPS): what it reports
                           missing is resent (--no-resend to switch off)
  --drop P                 testing: skip the live first transmission of a message with
                           probability P (seeded by --seed); resending repairs it
  --quiet                  no progress lines
  --dry-run                load, print the online order's counts, send nothing

Exit code: 0 done (lock-step timeouts are reported, not fatal), 1 bad input or
I/O error (file:line: reason), 2 bad usage, 3 --final-map but no map arrived.
)";

struct Args {
  std::map<std::string, std::string> values;
  std::vector<std::string> flags;
  std::vector<std::string> positional;
  bool has(const std::string& f) const {
    return values.count(f) || std::find(flags.begin(), flags.end(), f) != flags.end();
  }
  std::optional<std::string> get(const std::string& k) const {
    auto it = values.find(k);
    if (it == values.end()) return std::nullopt;
    return it->second;
  }
};

[[noreturn]] void usage_error(const std::string& m) {
  std::cerr << "cplslam-replay: " << m << "\n(run with --help for usage)\n";
  std::exit(2);
}

const std::vector<std::string> kBoolFlags = {"--lockstep", "--stream", "--quiet", "--dry-run", "--no-resend",
                                             "--wait-refined", "--help", "-h"};
const std::vector<std::string> kValueFlags = {
    "--input", "--rawlog", "--simulate", "--n", "--landmarks", "--p-loop", "--p-landmark", "--sigma-t",
    "--sigma-r", "--sigma-l", "--tau", "--kappa", "--nu", "--seed", "--grid", "--cell",
    "--landmark-range", "--output", "--ground-truth", "--landmarks-truth", "--odometry-sigma-xy",
    "--odometry-sigma-theta", "--range-sigma", "--yaw-sigma", "--first-pose-id", "--lcm-url", "--rate",
    "--timeout", "--batch", "--source", "--first-sequence", "--order", "--steps", "--drain", "--write-log",
    "--latency", "--final-map", "--channel-pose", "--channel-landmark", "--channel-batch", "--channel-map", "--channel-gaps", "--drop"};

Args parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) == 0 || s == "-h") {
      std::string value;
      bool inline_value = false;
      if (auto eq = s.find('='); eq != std::string::npos) {
        value = s.substr(eq + 1);
        s = s.substr(0, eq);
        inline_value = true;
      }
      if (std::find(kBoolFlags.begin(), kBoolFlags.end(), s) != kBoolFlags.end()) {
        if (inline_value) usage_error(s + " takes no value");
        a.flags.push_back(s);
      } else if (std::find(kValueFlags.begin(), kValueFlags.end(), s) != kValueFlags.end()) {
        if (!inline_value) {
          if (i + 1 >= argc) usage_error(s + " needs a value");
          value = argv[++i];
        }
        a.values[s] = value;
      } else {
        usage_error("unknown option " + s);
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

double to_double(const std::string& flag, const std::string& v) {
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0) usage_error(flag + ": not a number: '" + v + "'");
  return d;
}

long long to_int(const std::string& flag, const std::string& v) {
  errno = 0;
  char* end = nullptr;
  const long long d = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno != 0) usage_error(flag + ": not an integer: '" + v + "'");
  return d;
}

std::size_t to_count(const std::string& flag, const std::string& v) {
  const long long d = to_int(flag, v);
  if (d < 0) usage_error(flag + " must be >= 0");
  return static_cast<std::size_t>(d);
}

// Distinct landmarks sighted in `steps` (all of the graph's, unless --steps cut them).
std::size_t landmarks_seen(const std::vector<Step>& steps) {
  std::set<LandmarkId> seen;
  for (const Step& step : steps)
    for (const auto& m : step.landmarks) seen.insert(m.landmark);
  return seen.size();
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string stem_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) return path.substr(0, dot);
  return path;
}

SimulatorConfig simulator_config(const Args& a, const std::string& world) {
  SimulatorConfig c = SimulatorConfig::defaults(parse_world(world));
  if (auto v = a.get("--n")) c.num_poses = to_count("--n", *v);
  if (auto v = a.get("--landmarks")) c.num_landmarks = to_count("--landmarks", *v);
  if (auto v = a.get("--p-loop")) c.p_loop = to_double("--p-loop", *v);
  if (auto v = a.get("--p-landmark")) c.p_landmark = to_double("--p-landmark", *v);
  if (auto v = a.get("--sigma-t")) c.sigma_t = to_double("--sigma-t", *v);
  if (auto v = a.get("--sigma-r")) c.sigma_r = to_double("--sigma-r", *v);
  if (auto v = a.get("--sigma-l")) c.sigma_l = to_double("--sigma-l", *v);
  if (auto v = a.get("--tau")) c.tau = to_double("--tau", *v);
  if (auto v = a.get("--kappa")) c.kappa = to_double("--kappa", *v);
  if (auto v = a.get("--nu")) c.nu = to_double("--nu", *v);
  if (auto v = a.get("--seed")) c.seed = static_cast<std::uint64_t>(to_int("--seed", *v));
  if (auto v = a.get("--grid")) c.grid_size = static_cast<int>(to_int("--grid", *v));
  if (auto v = a.get("--cell")) c.cell_size = to_double("--cell", *v);
  if (auto v = a.get("--landmark-range")) c.landmark_range = to_double("--landmark-range", *v);
  // A tree world without a landmark count would have no landmarks to see.
  return c;
}

int run(int argc, char** argv) {
  const Args a = parse_args(argc, argv);
  if (a.has("--help") || a.has("-h")) {
    std::cout << kUsage;
    return 0;
  }
  if (a.positional.size() > 1) usage_error("more than one input given");
  std::optional<std::string> input = a.get("--input");
  if (!a.positional.empty()) {
    if (input) usage_error("input given twice");
    input = a.positional[0];
  }
  std::optional<std::string> rawlog = a.get("--rawlog");
  if (input && ends_with(*input, ".rawlog")) {
    rawlog = input;
    input.reset();
  }
  const std::optional<std::string> world = a.get("--simulate");
  if ((input ? 1 : 0) + (rawlog ? 1 : 0) + (world ? 1 : 0) != 1)
    usage_error("give exactly one input: a graph file, --rawlog FILE or --simulate city|tree");
  const bool quiet = a.has("--quiet");

  MeasurementGraph graph;
  std::string what;
  if (world) {
    const SimulatorConfig config = simulator_config(a, *world);
    const SimulatedDataset data = simulate(config);
    what = "simulated " + *world + " (seed " + std::to_string(config.seed) + ")";
    if (auto out = a.get("--output")) {
      const std::string stem = stem_of(*out);
      const std::string tum = a.get("--ground-truth").value_or(stem + ".tum");
      const std::string lms = a.get("--landmarks-truth").value_or(config.num_landmarks > 0 ? stem + ".landmarks.txt" : "");
      write_files(data, *out, tum, lms);
      std::cerr << "cplslam-replay: wrote " << *out << " (" << data.poses.size() << " poses, "
                << data.num_odometry << " odometry, " << data.num_loop_closures << " loop closures, "
                << data.landmark_measurements.size() << " sightings of "
                << std::count(data.landmark_seen.begin(), data.landmark_seen.end(), true) << " landmarks), "
                << tum << (lms.empty() ? "" : ", " + lms) << "\n";
      if (!a.has("--stream") && !a.has("--dry-run")) return 0;
    } else {
      if (a.get("--ground-truth") || a.get("--landmarks-truth")) {
        const std::string tum = a.get("--ground-truth").value_or("");
        const std::string lms = a.get("--landmarks-truth").value_or("");
        write_files(data, "", tum, lms);
      }
    }
    graph = to_graph(data);
  } else if (rawlog) {
#ifdef CPLSLAM_REPLAY_HAVE_MRPT
    RawlogOptions ro;
    if (auto v = a.get("--odometry-sigma-xy")) ro.odometry_sigma_xy = to_double("--odometry-sigma-xy", *v);
    if (auto v = a.get("--odometry-sigma-theta")) ro.odometry_sigma_theta = to_double("--odometry-sigma-theta", *v);
    if (auto v = a.get("--range-sigma")) ro.range_sigma = to_double("--range-sigma", *v);
    if (auto v = a.get("--yaw-sigma")) ro.yaw_sigma = to_double("--yaw-sigma", *v);
    if (auto v = a.get("--first-pose-id")) ro.first_pose_id = to_int("--first-pose-id", *v);
    RawlogData data = load_rawlog(*rawlog, ro);
    const RawlogStats& st = data.stats;
    std::cerr << "cplslam-replay: " << *rawlog << ": " << st.entries << " entries, " << st.odometry
              << " odometry (" << st.odometry_default_covariance << " with default covariance), "
              << st.sightings << " sightings (" << st.sightings_without_id << " without id skipped), "
              << st.other_observations << " other observations ignored\n";
    graph = std::move(data.graph);
    what = *rawlog;
#else
    throw std::runtime_error("this cplslam-replay was built without MRPT: rawlogs unsupported");
#endif
  } else {
    ReadOptions ro;
    graph = read_graph_file(*input, ro);
    what = *input;
  }

  if (auto out = a.get("--output"); out && !world) {
    // A parsed file or a rawlog written as g2o (e.g. for cplslam-solve).
    std::ofstream file(*out);
    write_graph_g2o(file, graph);
    if (!file) throw std::runtime_error("cannot write " + *out);
    std::cerr << "cplslam-replay: wrote " << *out << " (" << graph.pose_measurements().size()
              << " pose and " << graph.landmark_measurements().size() << " landmark measurements)\n";
    if (!a.has("--stream") && !a.has("--dry-run")) return 0;
  }

  PoseOrder order = PoseOrder::ById;
  if (auto v = a.get("--order")) {
    if (*v == "id") order = PoseOrder::ById;
    else if (*v == "file") order = PoseOrder::ByFirstAppearance;
    else usage_error("--order must be id or file");
  }
  std::vector<Step> steps = online_order(graph, order);
  if (auto v = a.get("--steps")) {
    const std::size_t n = to_count("--steps", *v);
    if (n == 0) usage_error("--steps must be at least 1");
    if (n < steps.size()) steps.resize(n);
  }
  const OrderStats os = stats_of(steps);
  if (!quiet || a.has("--dry-run"))
    std::cerr << "cplslam-replay: " << what << ": " << os.steps << " steps, " << os.odometry
              << " odometry, " << os.loop_closures << " loop closures, " << os.landmark_sightings
              << " landmark sightings of " << landmarks_seen(steps) << " landmarks"
              << (os.steps_without_odometry ? ", " + std::to_string(os.steps_without_odometry) +
                                                  " steps without odometry"
                                            : std::string())
              << "\n";
  if (a.has("--dry-run")) return 0;

#ifdef CPLSLAM_REPLAY_HAVE_LCM
  StreamOptions so;
  if (auto v = a.get("--rate")) so.rate_hz = to_double("--rate", *v);
  so.lockstep = a.has("--lockstep");
  if (auto v = a.get("--timeout")) so.lockstep_timeout_s = to_double("--timeout", *v);
  if (auto v = a.get("--batch")) so.batch = to_count("--batch", *v);
  if (auto v = a.get("--source")) so.source = to_int("--source", *v);
  if (auto v = a.get("--first-sequence")) so.first_sequence = to_int("--first-sequence", *v);
  if (auto v = a.get("--drain")) so.drain_s = to_double("--drain", *v);
  so.wait_refined = a.has("--wait-refined");
  if (auto v = a.get("--channel-pose")) so.channels.pose = *v;
  if (auto v = a.get("--channel-landmark")) so.channels.landmark = *v;
  if (auto v = a.get("--channel-batch")) so.channels.batch = *v;
  if (auto v = a.get("--channel-map")) so.channels.map = *v;
  if (auto v = a.get("--channel-gaps")) so.channels.gaps = *v;
  so.resend = !a.has("--no-resend");
  if (auto v = a.get("--drop")) {
    so.drop = to_double("--drop", *v);
    if (!(so.drop >= 0 && so.drop < 1)) usage_error("--drop must be in [0, 1)");
  }
  if (auto v = a.get("--seed")) so.drop_seed = static_cast<std::uint64_t>(to_int("--seed", *v));
  so.progress = !quiet;
  if (so.rate_hz < 0) usage_error("--rate must be >= 0");
  if (so.lockstep_timeout_s <= 0) usage_error("--timeout must be > 0");

  // A 4 MiB receive buffer: maps of large graphs are hundreds of kB of UDP
  // fragments, which the kernel's default (~208 kB) silently drops.
  const std::string url =
      a.get("--lcm-url").value_or("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
  std::unique_ptr<lcm::LCM> live, log;
  if (url != "none") {
    live = std::make_unique<lcm::LCM>(url);
    if (!live->good()) throw std::runtime_error("cannot open LCM '" + url + "'");
  }
  if (auto path = a.get("--write-log")) {
    log = std::make_unique<lcm::LCM>("file://" + *path + "?mode=w");
    if (!log->good()) throw std::runtime_error(*path + ": cannot open LCM log for writing");
  }
  if (!live && !log) usage_error("--lcm-url none without --write-log: nowhere to send");
  std::ofstream latency;
  if (auto path = a.get("--latency")) {
    latency.open(*path);
    if (!latency) throw std::runtime_error(*path + ": cannot open for writing");
  }
  Streamer streamer(live.get(), log.get(), so);
  const StreamSummary summary = streamer.run(steps);
  if (latency.is_open()) {
    streamer.write_latency_jsonl(latency);
    latency.flush();
    if (!latency) throw std::runtime_error(*a.get("--latency") + ": write failed");
  }
  Streamer::print_summary(std::cerr, summary);
  if (auto path = a.get("--final-map")) {
    if (!streamer.last_map()) {
      std::cerr << "cplslam-replay: no map received, " << *path << " not written\n";
      return 3;
    }
    std::ofstream f(*path);
    if (!f) throw std::runtime_error(*path + ": cannot open for writing");
    write_map_g2o(f, *streamer.last_map());
    f.flush();
    if (!f) throw std::runtime_error(*path + ": write failed");
  }
  return 0;
#else
  throw std::runtime_error("this cplslam-replay was built without lcmtypes: streaming unsupported "
                           "(use --simulate ... --output FILE or --dry-run)");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const cplslam::InputError& e) {
    std::cerr << "cplslam-replay: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cplslam-replay: " << e.what() << "\n";
    return 1;
  }
}
