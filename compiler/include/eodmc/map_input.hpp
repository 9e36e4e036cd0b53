// Every input eodmc build reads, chosen by the file's extension, as a NodeList plus what the
// build summary should say about how it was read.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "eodmc/lin_reader.hpp"
#include "eodmc/node_list.hpp"
#include "eodmc/octomap_reader.hpp"

namespace eodmc {

enum class InputFormat {
  Lin,      // .lin octree list, voxel units (origin 0, voxel size 1)
  Octomap,  // .bt / .ot, world units (OctomapReader)
  MovingAi, // .map grid, voxel units (occupancy_grid.hpp)
  RosMap,   // .yaml + .pgm/.png, world units (occupancy_grid.hpp)
};

// The extensions below, as messages list them: ".lin, .bt, .ot, .map (MovingAI) and .yaml (ROS map_server)".
const char* sourceMapExtensions();

// By extension, case-insensitively. Throws InputError naming the file for any other.
InputFormat inputFormatOf(const std::string& path);
// The same, nullopt for an extension no reader takes.
std::optional<InputFormat> sourceFormatOf(const std::string& path);
// A compiled map's name: .eodm, or .eodm.zst (packed), any case.
bool isCompiledMapName(const std::string& path);
const char* inputFormatName(InputFormat format);

struct InputOptions {
  LevelConvention convention = LevelConvention::Depth;  // .lin
  // .lin and MovingAI maps are in voxels: world units per voxel, and the world coordinates of
  // voxel corner (0, 0, 0), recorded in the header as an OctoMap's or a ROS map's are.
  std::optional<double> resolution;
  std::optional<std::array<double, 3>> origin;
  // OctoMap files (--unknown, --occupied-threshold, --margin, --bbox); `unknown` decides a ROS
  // map's unknown pixels too.
  OccupancyOptions occupancy;
  uint64_t maxMemory = 0;  // bytes, 0 = no limit; checked on the nodes handed to the builder
};

struct SummaryLine {
  std::string label, value;
};

struct MapInput {
  NodeList list;
  std::vector<SummaryLine> notes;  // format-specific lines for the build summary
};

MapInput readMapInput(const std::string& path, InputFormat format, const InputOptions& options);

}  // namespace eodmc
