// The compiler library's one entry point: a source map in, a .eodm map out, with the options of
// `eodmc build` (docs/cli.md), which calls it, as does Python's eodm.build.
//
//   #include <eodmc/eodmc.hpp>        // CMake: find_package(eodm CONFIG COMPONENTS compiler)
//   eodmc::CompileOptions options;                                // target eodm::compiler
//   options.occupancy.unknown = eodmc::UnknownSpace::Occupied;   // --unknown occupied
//   eodmc::compileFile("scan.bt", "scan.eodm", options);         // eodmc build scan.bt -o scan.eodm
//   eodmc::AlignedBytes bytes = eodmc::compile(tree, options);    // a live octomap::OcTree
//   eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
//
// The sources: a file (.lin, OctoMap .bt/.ot, MovingAI .map, ROS map_server .yaml, PCD point
// cloud .pcd, by its extension), a live octomap tree (OcTree, ColorOcTree, any OccupancyOcTreeBase<NODE>), a node
// list (a .lin file's content: what a caller that cuts its own sub-regions hands in), or an
// occupancy grid. docs/embedding.md, "Compiling in-process", describes them.
//
// Errors: eodmc::InputError (a std::runtime_error) for input that cannot be compiled, naming what
// was wrong; eodmc::OptionError (a std::invalid_argument) for an option that does not apply to
// the source or has no valid value; std::runtime_error when a file cannot be written. A failed
// compileFile or compileToFile leaves no file and keeps an existing one untouched.
#pragma once

#include <string>
#include <vector>

#include "eodmc/aligned_bytes.hpp"
#include "eodmc/build_summary.hpp"
#include "eodmc/compile_options.hpp"
#include "eodmc/input_error.hpp"
#include "eodmc/node_list.hpp"
#include "eodmc/occupancy_grid.hpp"
#include "eodmc/occupancy_tree_view.hpp"

namespace octomap {
class OcTree;
template <class NODE>
class OccupancyOcTreeBase;
}  // namespace octomap

namespace eodmc {

// A source file to a .eodm file (packed with options.zstd), written atomically: what
// `eodmc build INPUT -o OUTPUT` does, returning what its summary prints.
BuildSummary compileFile(const std::string& input, const std::string& output, const CompileOptions& options = {});

// A source file to the map's bytes, in memory.
AlignedBytes compile(const std::string& input, const CompileOptions& options = {});

// A source file read as compileFile reads it, for a caller that compiles parts of it itself
// (compile(NodeList) of each sub-region it cuts); `notes` gets the summary's lines about it.
NodeList readSource(const std::string& input, const CompileOptions& options = {},
                    std::vector<SummaryLine>* notes = nullptr);

// A live tree, read as its .ot file would be (same crop, threshold and unknown-space rules) and
// never changed. Any occupancy tree other than an OcTree is read through OccupancyTreeAdapter.
AlignedBytes compile(const octomap::OcTree& tree, const CompileOptions& options = {});
AlignedBytes compile(const OccupancyTreeView& tree, const CompileOptions& options = {});
template <class NODE>
AlignedBytes compile(const octomap::OccupancyOcTreeBase<NODE>& tree, const CompileOptions& options = {}) {
  return compile(OccupancyTreeAdapter<octomap::OccupancyOcTreeBase<NODE>>(tree), options);
}

// Black nodes in a world of 2^levels voxels, as a .lin file lists them; checked like one
// (checkNodeList).
AlignedBytes compile(const NodeList& nodes, const CompileOptions& options = {});

// A 2D grid, row y at world y = origin[1] + y * resolution (rows up, as a ROS map's world is).
AlignedBytes compile(const OccupancyGrid& grid, const CompileOptions& options = {});

// The same, written to `path` atomically (packed with options.zstd).
BuildSummary compileToFile(const octomap::OcTree& tree, const std::string& path, const CompileOptions& options = {});
BuildSummary compileToFile(const OccupancyTreeView& tree, const std::string& path, const CompileOptions& options = {});
template <class NODE>
BuildSummary compileToFile(const octomap::OccupancyOcTreeBase<NODE>& tree, const std::string& path,
                           const CompileOptions& options = {}) {
  return compileToFile(OccupancyTreeAdapter<octomap::OccupancyOcTreeBase<NODE>>(tree), path, options);
}
BuildSummary compileToFile(const NodeList& nodes, const std::string& path, const CompileOptions& options = {});
BuildSummary compileToFile(const OccupancyGrid& grid, const std::string& path, const CompileOptions& options = {});

// Throws InputError unless the list is one compile(NodeList) takes: dimension 2 or 3,
// 1 <= levels <= 16, each node inside the world and aligned to its depth, the extent inside the
// world, a positive voxel size, a finite origin.
void checkNodeList(const NodeList& nodes);

}  // namespace eodmc
