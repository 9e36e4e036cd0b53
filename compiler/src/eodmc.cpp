// The front door (eodmc.hpp): every source goes to a NodeList, checked against the options once,
// then through the one build (buildEodm) and, for a file, the one writer (writeMapFile).
#include "eodmc/eodmc.hpp"

#include <chrono>

#include "compiled_map.hpp"
#include "eodm/format.hpp"
#include "eodm_builder.hpp"
#include "grid_input.hpp"
#include "input_checks.hpp"
#include "map_file_io.hpp"
#include "map_input.hpp"
#include "memory_budget.hpp"
#include "octomap_reader.hpp"
#include "option_table.hpp"
#include "temporary_file.hpp"

namespace eodmc {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

[[noreturn]] void refuse(const std::string& what, const std::string& why) { throw InputError(what + ": " + why); }

// What messages call a source handed in from memory.
constexpr const char* kInMemory = "in memory";

uint64_t memoryBudgetOf(const CompileOptions& options) { return options.maxMemory.value_or(defaultMemoryBudget()); }

// compile() returns the bytes Map::view reads: a packed map is only ever a file.
void refuseZstdInMemory(const CompileOptions& options) {
  if (options.zstd) throw OptionError("--zstd packs a file: compile() returns the map's bytes unpacked");
}

NodeList treeNodes(const OccupancyTreeView& tree, const CompileOptions& options) {
  const std::string name = "<" + tree.treeType() + ">";
  checkOptionsApply(options, SourceKind::OccupancyTree, name);
  return OctomapReader(options.occupancy, memoryBudgetOf(options)).readTree(tree, name);
}

NodeList treeNodes(const octomap::OcTree& tree, const CompileOptions& options) {
  checkOptionsApply(options, SourceKind::OccupancyTree, "<OcTree>");
  return OctomapReader(options.occupancy, memoryBudgetOf(options)).readTree(tree);
}

NodeList listNodes(const NodeList& nodes, const CompileOptions& options) {
  checkOptionsApply(options, SourceKind::NodeList, kInMemory);
  checkNodeList(nodes);
  checkMemoryBudget("node list", nodes.nodes.size(), "black nodes", memoryBudgetOf(options));
  return nodes;
}

NodeList gridNodes(const OccupancyGrid& grid, const CompileOptions& options) {
  checkOptionsApply(options, SourceKind::Grid, kInMemory);
  const std::string what = "occupancy grid";
  constexpr int kMaxEdge = 1 << eodm::format::kMaxLevels;
  if (grid.width < 1 || grid.height < 1 || grid.width > kMaxEdge || grid.height > kMaxEdge)
    refuse(what, "width and height must be between 1 and " + std::to_string(kMaxEdge));
  if (grid.blocked.size() != static_cast<size_t>(grid.width) * static_cast<size_t>(grid.height))
    refuse(what, "blocked holds " + std::to_string(grid.blocked.size()) + " cells, not width x height = " +
                     std::to_string(static_cast<size_t>(grid.width) * static_cast<size_t>(grid.height)));
  checkWorldUnits(what, grid.resolution, grid.origin, 2);
  NodeList list = gridToNodeList(grid);
  list.occupiedThreshold = grid.occupiedThreshold;
  checkMemoryBudget(what, list.nodes.size(), "black nodes", memoryBudgetOf(options));
  return list;
}

AlignedBytes bytesOf(const NodeList& list, const CompileOptions& options) {
  refuseZstdInMemory(options);
  return serialize(buildEodm(list, nullptr, options.build));
}

BuildSummary summaryOf(const CompiledMap& map, const BuildStats& stats) {
  BuildSummary s;
  s.dimension = map.dimension;
  s.levels = map.levels;
  for (int a = 0; a < 3; ++a) s.origin[a] = map.origin[a];
  s.voxelSize = map.voxelSize;
  s.leaves = map.leafCount;
  s.blackLeaves = map.blackCount;
  s.nodes = map.nodes.size();
  s.stats = stats;
  for (const SectionBytes& section : sectionBytes(map)) s.sections.push_back({section.info->name, section.bytes});
  return s;
}

// Builds `list` and writes it to `path`; `start` is when reading the source began.
BuildSummary buildFile(const NodeList& list, std::vector<SummaryLine> notes, const std::string& path,
                       const CompileOptions& options, Clock::time_point start) {
  const double readSeconds = secondsSince(start);
  BuildStats stats;
  const CompiledMap map = buildEodm(list, &stats, options.build);
  if (options.build.progress) options.build.progress("writing", 0.0);
  const Clock::time_point writeStart = Clock::now();
  const size_t fileBytes = writeMapFile(path, map, options.zstd);
  BuildSummary summary = summaryOf(map, stats);
  summary.notes = std::move(notes);
  summary.fileBytes = fileBytes;
  summary.readSeconds = readSeconds;
  summary.writeSeconds = secondsSince(writeStart);
  summary.totalSeconds = secondsSince(start);
  return summary;
}

}  // namespace

namespace {

// The source file read with the options that apply to it, and the files it was read from.
MapInput readChecked(const std::string& input, const CompileOptions& options) {
  const InputFormat format = inputFormatOf(input);
  checkOptionsApply(options, sourceKindOf(format), input);
  MapInput in = readMapInput(input, format, options, memoryBudgetOf(options));
  // A z for a 2D map would be dropped without a word (known only once a .lin is read).
  if (in.list.dimension == 2 && options.origin.size() == 3)
    throw OptionError("--origin X,Y,Z: " + input + " is a 2D map, give X,Y");
  return in;
}

}  // namespace

NodeList readSource(const std::string& input, const CompileOptions& options, std::vector<SummaryLine>* notes) {
  MapInput in = readChecked(input, options);
  if (notes) *notes = std::move(in.notes);
  return std::move(in.list);
}

BuildSummary compileFile(const std::string& input, const std::string& output, const CompileOptions& options) {
  const Clock::time_point start = Clock::now();
  MapInput in = readChecked(input, options);
  refuseOutputOverInputs(in.files, output);
  return buildFile(in.list, std::move(in.notes), output, options, start);
}

AlignedBytes compile(const std::string& input, const CompileOptions& options) {
  refuseZstdInMemory(options);
  return bytesOf(readSource(input, options), options);
}

AlignedBytes compile(const octomap::OcTree& tree, const CompileOptions& options) {
  return bytesOf(treeNodes(tree, options), options);
}

AlignedBytes compile(const OccupancyTreeView& tree, const CompileOptions& options) {
  return bytesOf(treeNodes(tree, options), options);
}

AlignedBytes compile(const NodeList& nodes, const CompileOptions& options) {
  return bytesOf(listNodes(nodes, options), options);
}

AlignedBytes compile(const OccupancyGrid& grid, const CompileOptions& options) {
  return bytesOf(gridNodes(grid, options), options);
}

BuildSummary compileToFile(const octomap::OcTree& tree, const std::string& path, const CompileOptions& options) {
  const Clock::time_point start = Clock::now();
  return buildFile(treeNodes(tree, options), {}, path, options, start);
}

BuildSummary compileToFile(const OccupancyTreeView& tree, const std::string& path, const CompileOptions& options) {
  const Clock::time_point start = Clock::now();
  return buildFile(treeNodes(tree, options), {}, path, options, start);
}

BuildSummary compileToFile(const NodeList& nodes, const std::string& path, const CompileOptions& options) {
  const Clock::time_point start = Clock::now();
  return buildFile(listNodes(nodes, options), {}, path, options, start);
}

BuildSummary compileToFile(const OccupancyGrid& grid, const std::string& path, const CompileOptions& options) {
  const Clock::time_point start = Clock::now();
  return buildFile(gridNodes(grid, options), {}, path, options, start);
}

void checkNodeList(const NodeList& list) {
  const std::string what = "node list";
  if (list.dimension != 2 && list.dimension != 3) refuse(what, "dimension must be 2 or 3");
  if (list.levels < 1 || list.levels > static_cast<int>(eodm::format::kMaxLevels))
    refuse(what, "levels must be between 1 and " + std::to_string(eodm::format::kMaxLevels));
  checkWorldUnits(what, list.voxelSize, list.origin, list.dimension);
  const int bits = list.dimension * list.levels;
  for (size_t i = 0; i < list.nodes.size(); ++i) {
    const BlackNode& n = list.nodes[i];
    const std::string node = "node " + std::to_string(i);
    if (n.depth < 0 || n.depth > list.levels)
      refuse(what, node + ": depth " + std::to_string(n.depth) + " is outside 0.." + std::to_string(list.levels));
    if (bits < 64 && (n.morton >> bits) != 0) refuse(what, node + ": its Morton code lies outside the world");
    const int below = list.dimension * (list.levels - n.depth);
    if (below < 64 && (n.morton & ((uint64_t{1} << below) - 1)) != 0)
      refuse(what, node + ": its Morton code is not the base voxel of a node at depth " + std::to_string(n.depth));
  }
  if (list.extent) {
    const uint32_t edge = uint32_t{1} << list.levels;
    for (int a = 0; a < list.dimension; ++a)
      if (!(list.extent->lo[a] < list.extent->hi[a] && list.extent->hi[a] <= edge))
        refuse(what, "the extent along axis " + std::to_string(a) + " is empty or leaves the world");
  }
}

}  // namespace eodmc
