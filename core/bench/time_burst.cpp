// time_burst: streams the first poses of a g2o file pose by pose through
// IncrementalSolver (solving and prepare()-ing after each, as cplslamd does
// when idle), then adds all the rest at once and times that one solve: a
// front-end that sends a backlog in one go. The solve extends the kept
// elimination order unless that would fill the factor beyond
// SolverOptions::max_extended_fill_growth; then it orders with AMD itself.
// Usage: time_burst [--from K] [--growth G] FILE [FILE...]
//        (K: poses streamed first, default 1000; G: max_extended_fill_growth)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cplslam/graph_reader.h"
#include "cplslam/incremental_solver.h"
#include "online_steps.h"
#include "cplslam/solver.h"

int main(int argc, char** argv) {
  std::size_t from = 1000;
  cplslam::SolverOptions options;
  std::vector<std::string> files;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--from") == 0 && a + 1 < argc) {
      from = static_cast<std::size_t>(std::atol(argv[++a]));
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
    std::fprintf(stderr, "usage: time_burst [--from K] [--growth G] FILE [FILE...]\n");
    return 2;
  }
  std::printf("%-16s %6s %6s %10s %9s %9s %5s %14s %14s %8s\n", "dataset", "n", "from", "burst ms", "build ms",
              "reordered", "cert", "burst F", "batch F", "rel dF");
  for (const std::string& file : files) {
    const cplslam::MeasurementGraph g = cplslam::read_graph_file(file);
    const std::vector<cplslam::bench::OnlineStep> steps = cplslam::bench::online_steps(g);
    cplslam::IncrementalSolver inc(options);
    const std::size_t streamed = std::min(from, g.num_poses());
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
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double batch = cplslam::solve(g).certificate.objective;
    std::string name = file.substr(file.find_last_of('/') + 1);
    std::printf("%-16s %6zu %6zu %10.1f %9.1f %9s %5s %14.8g %14.8g %8.1e\n", name.c_str(), g.num_poses(), streamed,
                ms, 1e3 * s.stats.time_build, s.stats.reordered ? "AMD" : "extended",
                s.certificate.certified ? "yes" : "no", s.certificate.objective, batch,
                (s.certificate.objective - batch) / batch);
  }
  return 0;
}
