// What a build made, for `eodmc build`'s summary and the dict eodm.build returns.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace eodmc {

struct BuildStats {
  uint64_t obstacleBoxes = 0;  // after merging black leaves
  uint64_t facesStored = 0;    // faces with a function (others are never the nearest)
  uint64_t facesPruned = 0;
  uint64_t listLeaves = 0;     // white leaves encoded by a candidate list (§6)
  uint64_t splitLeaves = 0;    // white octree leaves stored as several smaller ones
  uint64_t longListLeaves = 0; // of the list leaves, those with a long list (maxLongListLength)
  uint64_t bricks = 0;         // 64-voxel bricks replacing the leaves smaller than them
  uint64_t mixedCells = 0;     // cells of black and white leaves stored as one list node
  uint64_t brickListEntries = 0;  // boxes named by the bricks' lists, before lists are shared
  int threads = 1;             // worker threads the encoding used
  double octreeSeconds = 0, mergeSeconds = 0, facesSeconds = 0;
};

// A line of the summary about how the source was read ("input", "crop", "unknown space", ...).
struct SummaryLine {
  std::string label, value;
};

struct SectionSize {
  std::string name;  // format::SectionInfo::name
  uint64_t bytes;
};

struct BuildSummary {
  std::vector<SummaryLine> notes;  // how the source was read, by its format
  int dimension = 0;
  int levels = 0;
  double origin[3] = {0, 0, 0};
  double voxelSize = 1;
  uint64_t leaves = 0, blackLeaves = 0, nodes = 0;
  BuildStats stats;
  std::vector<SectionSize> sections;  // in the file's order
  uint64_t fileBytes = 0;             // as written: packed, when it was
  double readSeconds = 0, writeSeconds = 0, totalSeconds = 0;
};

}  // namespace eodmc
