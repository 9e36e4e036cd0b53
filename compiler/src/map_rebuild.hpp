// The proof that a map is sound: rebuild it from its own obstacle boxes, with the options its
// Build section records, and compare the result with it byte for byte. The builder is exact
// (docs/math.md, and the oracle tests), so a file equal to its own rebuild answers exactly;
// docs/format.md, "What verify proves", gives the argument in full.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace eodmc {

struct RebuildComparison {
  bool identical = false;
  std::string difference;  // where the file and the rebuild first differ, when they do
  uint64_t obstacleNodes = 0;  // the octree nodes the boxes decompose into
  double seconds = 0;
};

struct RebuildOptions {
  int threads = 0;  // 0: one per core
  // Bytes, 0 = no limit: a rebuild estimated (~1 KiB per obstacle node, counted before any is
  // stored) to need more is refused with InputError, as a build is.
  uint64_t maxMemory = 0;
  std::string task = "eodmc verify's rebuild";  // what the memory messages call it
  std::function<void(const char* stage, double fraction)> progress;
};

// `data` holds a map that passed eodm::Verify::Full (so its sections are where the header says,
// and its boxes lie in the world). Throws std::runtime_error naming `name` when the map cannot be
// rebuilt: a format 2.0 file (no Build section), boxes that decompose into more octree nodes
// than the header's black leaves (a rebuild of those could never match, and would be unbounded),
// or into more than options.maxMemory allows.
RebuildComparison rebuildAndCompare(const unsigned char* data, size_t size, const std::string& name,
                                    const RebuildOptions& options = {});

}  // namespace eodmc
