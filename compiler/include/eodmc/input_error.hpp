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

}  // namespace eodmc
