#include "eodmc/compile.hpp"

#include "eodm/format.hpp"
#include "eodmc/input_checks.hpp"
#include "eodmc/input_error.hpp"

namespace eodmc {

namespace {

[[noreturn]] void refuse(const std::string& what, const std::string& why) { throw InputError(what + ": " + why); }

AlignedBytes build(const NodeList& list, const CompileOptions& options) {
  return serialize(buildEodm(list, nullptr, options.build));
}

}  // namespace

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

AlignedBytes compile(const octomap::OcTree& tree, const CompileOptions& options) {
  return build(OctomapReader(options.occupancy).readTree(tree), options);
}

AlignedBytes compile(const OccupancyTreeView& tree, const CompileOptions& options) {
  return build(OctomapReader(options.occupancy).readTree(tree, "<" + tree.treeType() + ">"), options);
}

AlignedBytes compile(const NodeList& nodes, const CompileOptions& options) {
  checkNodeList(nodes);
  return build(nodes, options);
}

AlignedBytes compile(const OccupancyGrid& grid, const CompileOptions& options) {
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
  return build(list, options);
}

void compileToFile(const octomap::OcTree& tree, const std::string& path, const CompileOptions& options) {
  const AlignedBytes bytes = compile(tree, options);
  writeFileAtomically(path, bytes.data(), bytes.size());
}

void compileToFile(const OccupancyTreeView& tree, const std::string& path, const CompileOptions& options) {
  const AlignedBytes bytes = compile(tree, options);
  writeFileAtomically(path, bytes.data(), bytes.size());
}

void compileToFile(const NodeList& nodes, const std::string& path, const CompileOptions& options) {
  const AlignedBytes bytes = compile(nodes, options);
  writeFileAtomically(path, bytes.data(), bytes.size());
}

void compileToFile(const OccupancyGrid& grid, const std::string& path, const CompileOptions& options) {
  const AlignedBytes bytes = compile(grid, options);
  writeFileAtomically(path, bytes.data(), bytes.size());
}

}  // namespace eodmc
