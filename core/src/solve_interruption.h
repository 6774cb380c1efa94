// Stopping a solve part way: IncrementalSolver::refine() gives way to an
// arriving measurement (cplslamd asks "is a measurement queued?").
#pragma once

#include <functional>
#include <stdexcept>

namespace cplslam {

// Thrown out of a solve once its `interrupted` returned true. Whatever the
// solve had computed is dropped; IncrementalSolver keeps the solution it had.
class SolveInterrupted : public std::runtime_error {
 public:
  SolveInterrupted() : std::runtime_error("the solve was interrupted") {}
};

// Asks `interrupted` (none: never) and throws SolveInterrupted once it
// returns true.
inline void stop_if_interrupted(const std::function<bool()>* interrupted) {
  if (interrupted != nullptr && *interrupted && (*interrupted)()) throw SolveInterrupted();
}

}  // namespace cplslam
