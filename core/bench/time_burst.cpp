// time_burst: streams the first poses of a g2o file pose by pose through
// IncrementalSolver (solving and prepare()-ing after each, as cplslamd does
// when idle), then adds all the rest at once and times that one solve: a
// front-end that sends a backlog in one go. The solve extends the kept
// elimination order unless that would fill the factor beyond
// SolverOptions::max_extended_fill_growth; then it orders with AMD itself.
// Usage: time_burst [--from K] [--growth G] [--runs R] FILE [FILE...]
//        (K: poses streamed first, default 1000; G: max_extended_fill_growth;
//        R: runs per file, default 3, each from a fresh solver: the times are
//        their medians, with the fastest and slowest run beside them)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cplslam/graph_reader.h"
#include "cplslam/incremental_solver.h"
#include "online_steps.h"
#include "percentile.h"
#include "cplslam/solver.h"

int main(int argc, char** argv) {
  std::size_t from = 1000;
  int runs = 3;
  cplslam::SolverOptions options;
  std::vector<std::string> files;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--from") == 0 && a + 1 < argc) {
      from = static_cast<std::size_t>(std::atol(argv[++a]));
    } else if (std::strcmp(argv[a], "--runs") == 0 && a + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++a]));
    } else if (std::strcmp(argv[a], "--growth") == 0 && a + 1 < argc) {
      options.max_extended_fill_growth = std::atof(argv[++a]);
    } else if (argv[a][0] == '-') {
      std::fprintf(stderr, "time_burst: unknown option %s\n", argv[a]);
      return 2;
    } else {
      files.emplace_back(argv[a]);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: time_burst [--from K] [--growth G] [--runs R] FILE [FILE...]\n");
    return 2;
  }
  std::printf("%-16s %6s %6s %20s %20s %9s %5s %14s %14s %8s\n", "dataset", "n", "from", "burst ms (min-max)",
              "build ms (min-max)", "reordered", "cert", "burst F", "batch F", "rel dF");
  for (const std::string& file : files) {
    const cplslam::MeasurementGraph g = cplslam::read_graph_file(file);
    const std::vector<cplslam::bench::OnlineStep> steps = cplslam::bench::online_steps(g);
    const std::size_t streamed = std::min(from, g.num_poses());
    std::vector<double> burst_ms, build_ms;
    // Every run is the same computation from a fresh solver: said if they differ.
    int reordered = 0, certified = 0;
    double objective = -std::numeric_limits<double>::infinity();
    double lowest = std::numeric_limits<double>::infinity();
    for (int run = 0; run < runs; ++run) {
      cplslam::IncrementalSolver inc(options);
      for (std::size_t k = 0; k < g.num_poses(); ++k) {
        for (const auto* m : steps[k].poses) inc.add(*m);
        for (const auto* m : steps[k].landmarks) inc.add(*m);
        if (k < streamed && inc.num_unsolved() > 0) {
          inc.solve();
          inc.prepare();
        }
      }
      const auto t0 = std::chrono::steady_clock::now();
      const cplslam::Solution& s = inc.solve();
      burst_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      build_ms.push_back(1e3 * s.stats.time_build);
      reordered += s.stats.reordered ? 1 : 0;
      certified += s.certificate.certified ? 1 : 0;
      objective = std::max(objective, s.certificate.objective);
      lowest = std::min(lowest, s.certificate.objective);
    }
    const double batch = cplslam::solve(g).certificate.objective;
    auto summary = [](const std::vector<double>& v) {
      using cplslam::bench::percentile;
      char text[64];
      std::snprintf(text, sizeof text, "%.1f (%.1f-%.1f)", percentile(v, 0.5), percentile(v, 0), percentile(v, 1));
      return std::string(text);
    };
    const std::string name = file.substr(file.find_last_of('/') + 1);
    const auto in_all = [runs](int k, const char* all, const char* none) {
      return k == runs ? all : k == 0 ? none : "mixed";
    };
    if (lowest != objective)
      std::fprintf(stderr, "%s: the runs' burst F differ (%.10g to %.10g): the highest is shown\n", name.c_str(),
                   lowest, objective);
    std::printf("%-16s %6zu %6zu %20s %20s %9s %5s %14.8g %14.8g %8.1e\n", name.c_str(), g.num_poses(), streamed,
                summary(burst_ms).c_str(), summary(build_ms).c_str(), in_all(reordered, "AMD", "extended"),
                in_all(certified, "yes", "no"), objective, batch, (objective - batch) / batch);
  }
  return 0;
}
