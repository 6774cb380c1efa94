// cplslamd: see `cplslamd --help`.
#include <pthread.h>
#include <signal.h>

#include <cerrno>
#include <chrono>
#include <ctime>
#include <exception>
#include <future>
#include <iostream>
#include <string>
#include <vector>

#include "daemon/allocator_tuning.h"
#include "daemon/daemon.h"
#include "daemon/options.h"

int main(int argc, char** argv) {
  using namespace cplslam::daemon;
  keep_freed_memory_mapped();
  CommandLine cl;
  try {
    cl = parse_command_line(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::cerr << "cplslamd: " << e.what() << '\n';
    return 2;
  }
  if (cl.help) {
    std::cout << usage();
    return 0;
  }

  // Block the stop signals before any thread starts, so every thread inherits
  // the mask and only sigtimedwait() below sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  try {
    Daemon daemon(cl.options);
    daemon.start();
    std::cerr << "cplslamd: running (map on " << cl.options.channels.map << ", status on "
              << cl.options.channels.status << ")\n";

    // Wait for the first signal.
    int sig = -1;
    while (sig < 0) {
      if (daemon.failed()) {
        std::cerr << "cplslamd: stopping: the journal cannot be written\n";
        daemon.stop(/*abandon=*/true);
        return 3;
      }
      const timespec timeout{1, 0};
      sig = sigtimedwait(&stop_signals, nullptr, &timeout);
      if (sig < 0 && errno != EAGAIN && errno != EINTR) {
        std::cerr << "cplslamd: sigtimedwait failed\n";
        break;
      }
    }
    std::cerr << "cplslamd: stopping (signal " << sig << ")\n";
    auto stopped = std::async(std::launch::async, [&daemon] { daemon.stop(); });
    // A second signal while stopping: skip the final drain.
    while (stopped.wait_for(std::chrono::milliseconds(0)) != std::future_status::ready) {
      const timespec poll{0, 100 * 1000 * 1000};
      if (sigtimedwait(&stop_signals, nullptr, &poll) >= 0) {
        std::cerr << "cplslamd: second signal, abandoning queued measurements\n";
        daemon.abandon();
      }
    }
    stopped.get();
    const StatsSnapshot s = daemon.stats();
    std::cerr << "cplslamd: stopped; accepted " << s.accepted << ", rejected " << s.rejected
              << ", maps " << s.maps_certified + s.maps_uncertified << " (certified "
              << s.maps_certified << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "cplslamd: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
