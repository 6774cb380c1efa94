// cplslam-solve: certified batch solve of a g2o / TORO file.
// Exit code: 0 certified, 1 solved but not certified, 2 bad input or usage.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>

#include "cplslam/errors.h"
#include "cplslam/graph_reader.h"
#include "cplslam/relaxation_exactness.h"
#include "cplslam/solver.h"
#include "solution_writer.h"

namespace {

constexpr const char* kUsage =
    "usage: cplslam-solve INPUT [--output SOL] [--tum TRAJ] [--json]\n"
    "                     [--init chordal|odometry] [--r0 R] [--max-rank R]\n"
    "                     [--preconditioner augmented|rotation-block] [--skip-unknown-tags]\n"
    "                     [--first-poses N] [--check-exactness]\n"
    "Solves a planar pose/landmark graph (g2o: EDGE_SE2, VERTEX_SE2, LANDMARK2,\n"
    "EDGE_SE2_XY, VERTEX_XY; TORO: EDGE2, VERTEX2) to global optimality with\n"
    "CPL-SLAM and certifies the result.\n"
    "  --output SOL   write VERTEX_SE2 / VERTEX_XY lines with the input's ids\n"
    "  --tum TRAJ     write the trajectory in TUM format (timestamp = pose id)\n"
    "  --json         print one JSON object instead of the summary\n"
    "  --init I       chordal (default) or odometry initialization\n"
    "  --r0 R         initial staircase rank (default 2)\n"
    "  --max-rank R   highest rank tried before giving up (default 10)\n"
    "  --preconditioner P  tCG preconditioner: augmented (exact M^-1, default)\n"
    "                 or rotation-block (cheaper to factor, more iterations)\n"
    "  --first-poses N  solve only the first N poses (in order of appearance)\n"
    "                 and the measurements among them and their landmarks\n"
    "  --check-exactness  also say whether the SDP relaxation is exact, from\n"
    "                 the optimum's uniqueness and rank (S's 8 smallest eigenpairs)\n"
    "Exit code: 0 certified, 1 solved but not certified, 2 bad input.\n";

int usage_error(const std::string& msg) {
  std::cerr << "cplslam-solve: " << msg << "\n" << kUsage;
  return 2;
}

bool parse_count(const std::string& s, std::size_t* out) {
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || v < 1) return false;
  *out = static_cast<std::size_t>(v);
  return true;
}

void print_exactness(const cplslam::ExactnessReport& r, double seconds) {
  std::printf("SDP relaxation  %s: %s\n", cplslam::to_string(r.verdict), r.reason.c_str());
  std::printf("  singular values of Y:");
  for (const double s : r.y_singular_values) std::printf(" %.4g", s);
  std::printf("\n  smallest eigenvalues of S (units of tr(Lambda)/n):");
  for (const double e : r.s_eigenvalues) std::printf(" %.3g", e);
  std::printf("\n  null(S): dimension %d, gap %.3g; uniqueness conditioning %.3g\n", r.null_dimension, r.null_gap,
              r.uniqueness_conditioning);
  if (!r.optimum_eigenvalues.empty()) {
    std::printf("  the optimum's eigenvalues (sum n):");
    for (const double e : r.optimum_eigenvalues) std::printf(" %.4g", e);
    std::printf(" (rank %d; Y at %.2g of it)\n", r.optimum_rank, r.distance_to_optimum);
  }
  std::printf("  checked in %.3f s, its solve included\n", seconds);
}

bool parse_int(const std::string& s, int* out) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || v < 1 || v > 1000) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  std::string input, output, tum;
  bool json = false, check_exactness = false;
  std::size_t num_first_poses = 0;
  cplslam::SolverOptions options;
  cplslam::ReadOptions read_options;
  read_options.warnings = &std::cerr;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](std::string* out) {
      if (k + 1 >= argc) return false;
      *out = argv[++k];
      return true;
    };
    std::string v;
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--output") {
      if (!value(&output)) return usage_error("--output needs a file");
    } else if (a == "--tum") {
      if (!value(&tum)) return usage_error("--tum needs a file");
    } else if (a == "--json") {
      json = true;
    } else if (a == "--check-exactness") {
      check_exactness = true;
    } else if (a == "--first-poses") {
      if (!value(&v) || !parse_count(v, &num_first_poses)) return usage_error("--first-poses takes a positive integer");
    } else if (a == "--skip-unknown-tags") {
      read_options.skip_unknown_tags = true;
    } else if (a == "--init") {
      if (!value(&v) || (v != "chordal" && v != "odometry"))
        return usage_error("--init takes chordal or odometry");
      options.init = v == "chordal" ? cplslam::Initialization::kChordal : cplslam::Initialization::kOdometry;
    } else if (a == "--preconditioner") {
      if (!value(&v) || (v != "augmented" && v != "rotation-block"))
        return usage_error("--preconditioner takes augmented or rotation-block");
      options.rotation_block_preconditioner = v == "rotation-block";
    } else if (a == "--r0") {
      if (!value(&v) || !parse_int(v, &options.r0)) return usage_error("--r0 takes an integer from 1 to 1000");
    } else if (a == "--max-rank") {
      if (!value(&v) || !parse_int(v, &options.max_rank))
        return usage_error("--max-rank takes an integer from 1 to 1000");
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option " + a);
    } else if (input.empty()) {
      input = a;
    } else {
      return usage_error("more than one input file");
    }
  }
  if (input.empty()) return usage_error("no input file");

  try {
    const cplslam::MeasurementGraph read = cplslam::read_graph_file(input, read_options);
    if (num_first_poses > read.num_poses())
      return usage_error("--first-poses " + std::to_string(num_first_poses) + ": " + input + " has " +
                         std::to_string(read.num_poses()) + " poses");
    const cplslam::MeasurementGraph graph = num_first_poses > 0 ? cplslam::first_poses(read, num_first_poses) : read;
    const double t_parse = std::chrono::duration<double>(Clock::now() - t_start).count();
    // With --check-exactness the check's own batch solve is the one reported.
    cplslam::ExactnessReport exactness;
    double t_check = 0;
    if (check_exactness) {
      const auto t0 = Clock::now();
      exactness = cplslam::check_relaxation_exactness(graph, options);
      t_check = std::chrono::duration<double>(Clock::now() - t0).count();
    }
    cplslam::Solution solved;
    if (!check_exactness) solved = cplslam::solve(graph, options);
    const cplslam::Solution& sol = check_exactness ? exactness.solution : solved;
    if (!output.empty()) {
      std::ofstream out(output);
      cplslam::write_g2o_vertices(out, sol);
      if (!out) throw std::runtime_error("cannot write " + output);
    }
    if (!tum.empty()) {
      std::ofstream out(tum);
      cplslam::write_tum_trajectory(out, sol);
      if (!out) throw std::runtime_error("cannot write " + tum);
    }
    const double t_total = std::chrono::duration<double>(Clock::now() - t_start).count();
    const cplslam::Certificate& c = sol.certificate;
    if (json) {
      cplslam::write_json_summary(std::cout, graph, sol, t_parse, t_total, check_exactness ? &exactness : nullptr,
                                  t_check);
    } else {
      std::printf("%s: %zu poses, %zu landmarks, %zu pose and %zu landmark measurements\n",
                  input.c_str(), graph.num_poses(), graph.num_landmarks(),
                  graph.pose_measurements().size(), graph.landmark_measurements().size());
      std::printf("objective F     %.10g\nlower bound     %.10g\nrelative gap    %.3g\n", c.objective,
                  c.lower_bound, c.relative_gap);
      std::printf("eta             %.3g   lambda_min(S) ~ %.3g   rank %d (%d escalations)\n", c.eta,
                  c.lambda_min, c.rank, sol.stats.rank_escalations);
      std::printf("%s\n", c.certified ? "CERTIFIED globally optimal" : "NOT certified");
      std::printf("time: parse %.3f s, build %.3f s, init %.3f s, optimize %.3f s, certify %.3f s, "
                  "recover %.3f s, total %.3f s\n",
                  t_parse, sol.stats.time_build, sol.stats.time_init, sol.stats.time_optimize,
                  sol.stats.time_certify, sol.stats.time_recover, t_total);
    }
    if (check_exactness && !json) print_exactness(exactness, t_check);
    return c.certified ? 0 : 1;
  } catch (const cplslam::InputError& e) {
    std::cerr << "cplslam-solve: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cplslam-solve: error: " << e.what() << "\n";
    return 2;
  }
}
