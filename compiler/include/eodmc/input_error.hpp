// What every function of the compiler throws for input it cannot compile: a malformed file, a
// node outside its world, a grid of the wrong size (docs/cli.md, "Hostile input").
#pragma once

#include <stdexcept>

namespace eodmc {

// Input that cannot be compiled. what() names the file and line (or byte offset), or the
// in-memory input, and the reason.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An option the source does not take (a --bbox for a .lin file), or a value it cannot have.
// A std::invalid_argument, so that Python raises ValueError for it.
class OptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace eodmc
