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
  std::string maxMemoryText;  // and the cap: "" for "--max-memory 1.0 GiB" (defaultRebuildMemoryText)
  std::function<void(const char* stage, double fraction)> progress;
};

// The cap on a rebuild's memory when the user sets none (eodmc verify, and --full): the larger of
// kRebuildMemoryFloor and kRebuildBytesPerMapByte per byte of the map, never above a build's
// default (half the physical memory). The rebuild is a function of the file, and an honest map's
// grows with it; a file's header can claim far more (a 960-byte file claiming a 65536^3 world's
// rebuild), which is refused before anything is allocated. The real scans' verify peaks at 7.0 to
// 10.3 times their map, and their rebuilds are estimated (~1 KiB per obstacle node, the check
// before allocating) at up to 40.8 times it (geb079): 96 is over twice the largest (docs/cli.md,
// "verify", has the figures).
//
// A packed file is capped by its bytes on disk, kRebuildBytesPerPackedByte per byte, and is
// unpacked only within that cap: otherwise a few kilobytes of zstd could claim gigabytes of map.
// Honest maps pack 3.4 to 3.8 to 1, so their rebuilds' estimates reach about 155 bytes per packed
// byte (geb079's 40.8 times 3.8); 240 leaves half as much again.
inline constexpr uint64_t kRebuildMemoryFloor = uint64_t{256} << 20;
inline constexpr uint64_t kRebuildBytesPerMapByte = 96;
inline constexpr uint64_t kRebuildBytesPerPackedByte = 240;
uint64_t defaultRebuildMemory(uint64_t fileBytes, bool packed = false);
// What the messages call that cap: "256.0 MiB, the default cap for a map of 960 bytes (...)".
std::string defaultRebuildMemoryText(uint64_t fileBytes, bool packed = false);

// `data` holds a map that passed eodm::Verify::Full (so its sections are where the header says,
// and its boxes lie in the world). Throws std::runtime_error naming `name` when the map cannot be
// rebuilt: a format 2.0 file (no Build section), boxes that decompose into more octree nodes
// than the header's black leaves (a rebuild of those could never match, and would be unbounded),
// or into more than options.maxMemory allows.
RebuildComparison rebuildAndCompare(const unsigned char* data, size_t size, const std::string& name,
                                    const RebuildOptions& options = {});

}  // namespace eodmc
