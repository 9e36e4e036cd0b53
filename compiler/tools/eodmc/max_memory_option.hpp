// --max-memory, as `eodmc build` and `eodmc verify` (whose rebuild is a build) take it, and
// install, pack, unpack and view for the rebuild of --full (map_proof.hpp): a hard
// cap in bytes or K/M/G/T, default half the physical memory (for a rebuild, a cap bounded by the
// map's size: defaultRebuildMemory, map_rebuild.hpp), 0 no limit (memory_budget.hpp).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "memory_budget.hpp"

namespace eodmc::cli {

class MaxMemoryOption {
 public:
  // `what` says what the cap applies to and how it is enforced, `byDefault` what it is when not
  // given, for --help.
  CLI::Option* add(CLI::App& cmd, const std::string& what, const std::string& byDefault = "half the physical memory") {
    return cmd.add_option("--max-memory", text_, what + "; bytes or K/M/G/T; default " + byDefault + ", 0 no limit");
  }

  // Whether the user set it: verify's rebuild, without it, is capped by the map's size instead.
  bool given() const { return !text_.empty(); }

  uint64_t bytes() const {
    if (text_.empty()) return defaultMemoryBudget();
    try {
      return parseByteSize(text_);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--max-memory ") + e.what());
    }
  }

 private:
  std::string text_;
};

}  // namespace eodmc::cli
