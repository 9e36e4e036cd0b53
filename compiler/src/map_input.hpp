// Every input eodmc build reads, chosen by the file's extension, as a NodeList plus what the
// build summary should say about how it was read. The formats are one table (inputKinds):
// each row is all that the readers, the option table and the messages know of a format, so a
// new format is a new row and a reader, never a branch in each of them.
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
  Lin,         // .lin octree list, voxel units (origin 0, voxel size 1)
  Octomap,     // .bt / .ot, world units (OctomapReader)
  MovingAi,    // .map grid, voxel units (grid_input.hpp)
  RosMap,      // .yaml + .pgm/.png, world units (grid_input.hpp)
  PointCloud,  // .pcd (PCD v0.7), world units, voxelized at --resolution (point_cloud_input.hpp)
};

// What a build reads, as the option table tells sources apart (an option applies to some of
// them): a file of each format, or a source handed in from memory.
enum class SourceKind { LinFile, OctomapFile, MovingAiFile, RosMapFile, PointCloudFile, OccupancyTree, NodeList, Grid };

struct MapInput {
  NodeList list;
  std::vector<SummaryLine> notes;  // format-specific lines for the build summary
  std::vector<std::string> files;  // every file read: the input, and a ROS map's image
};

// One input format.
struct InputKind {
  InputFormat format;
  SourceKind source;                      // the option table's kind for its files
  const char* name;                       // what messages call it: "OctoMap"
  std::array<const char*, 2> extensions;  // lower case, with the dot; nullptr for none
  const char* listed;                     // as sourceMapExtensions lists it: ".map (MovingAI)"
  bool voxelUnits;                        // in voxels, placed by --resolution and --origin
  // Reads the file into `in` (its list and notes; `in.files` holds the path already).
  void (*read)(MapInput& in, const std::string& path, const CompileOptions& options, uint64_t maxMemory);
};

const std::vector<InputKind>& inputKinds();
const InputKind& inputKind(InputFormat format);

// The extensions, as messages list them: ".lin, .bt, .ot, .map (MovingAI), ... and .pcd (point clouds)".
const char* sourceMapExtensions();

// By extension, case-insensitively. Throws InputError naming the file for any other.
InputFormat inputFormatOf(const std::string& path);
// The same, nullopt for an extension no reader takes.
std::optional<InputFormat> sourceFormatOf(const std::string& path);
// A compiled map's name: .eodm, or .eodm.zst (packed), any case.
bool isCompiledMapName(const std::string& path);
const char* inputFormatName(InputFormat format);

// Reads the file with the options that apply to its format (the caller has checked that no other
// is set: checkOptionsApply); maxMemory bounds what it may take (memory_budget.hpp), 0 = no limit.
MapInput readMapInput(const std::string& path, InputFormat format, const CompileOptions& options, uint64_t maxMemory = 0);

}  // namespace eodmc
