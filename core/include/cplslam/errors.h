// Typed exceptions thrown by the core library. Every message names what is
// wrong and where (file:line for parsers), so a caller can show it as is.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace cplslam {

// Base class of every error the library throws on bad input.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A malformed line of a g2o / TORO file. what() is "file:line: reason".
class ParseError : public InputError {
 public:
  ParseError(const std::string& file, std::size_t line, const std::string& reason)
      : InputError(file + ":" + std::to_string(line) + ": " + reason),
        file_(file), line_(line), reason_(reason) {}
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string reason_;
};

// A measurement whose values cannot be used (non-finite, information not
// positive definite, self-loop, ...). Thrown by MeasurementGraph::add_*.
class InvalidMeasurementError : public InputError {
 public:
  using InputError::InputError;
};

// The pose/landmark graph is not connected: the problem is under-constrained
// (each component floats freely). component_sizes() lists sizes, largest first.
class DisconnectedGraphError : public InputError {
 public:
  DisconnectedGraphError(const std::string& message, std::vector<std::size_t> sizes)
      : InputError(message), sizes_(std::move(sizes)) {}
  const std::vector<std::size_t>& component_sizes() const { return sizes_; }

 private:
  std::vector<std::size_t> sizes_;
};

// SolverOptions that cannot give a meaningful solve (a tolerance that is not
// positive, an eta that leaves no room for a certified gap, ...). what() names
// the field, its value and the allowed range.
class InvalidOptionsError : public InputError {
 public:
  using InputError::InputError;
};

// The graph is connected but its translation block is singular in double
// precision: its measurements' weights are too far apart (the largest and
// the median diagonal entry of Gamma~ are in the message).
class IllConditionedGraphError : public InputError {
 public:
  using InputError::InputError;
};

// The graph is empty or otherwise has nothing to solve.
class EmptyGraphError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace cplslam
