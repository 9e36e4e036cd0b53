// Every input eodmc build reads, chosen by the file's extension, as a NodeList plus what the
// build summary should say about how it was read.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "eodmc/build_summary.hpp"
#include "eodmc/compile_options.hpp"
#include "lin_reader.hpp"
#include "eodmc/node_list.hpp"
#include "octomap_reader.hpp"

namespace eodmc {

enum class InputFormat {
  Lin,      // .lin octree list, voxel units (origin 0, voxel size 1)
  Octomap,  // .bt / .ot, world units (OctomapReader)
  MovingAi, // .map grid, voxel units (grid_input.hpp)
  RosMap,   // .yaml + .pgm/.png, world units (grid_input.hpp)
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

struct MapInput {
  NodeList list;
  std::vector<SummaryLine> notes;  // format-specific lines for the build summary
  std::vector<std::string> files;  // every file read: the input, and a ROS map's image
};

// Reads the file with the options that apply to its format (the caller has checked that no other
// is set: checkOptionsApply); maxMemory bounds what it may take (memory_budget.hpp), 0 = no limit.
MapInput readMapInput(const std::string& path, InputFormat format, const CompileOptions& options, uint64_t maxMemory = 0);

}  // namespace eodmc
