// Compiling a map in-process: what `eodmc build` does, from data a program already holds — a
// live octomap tree (OcTree, ColorOcTree, any OccupancyOcTreeBase<NODE>), a node list (the .lin
// file's content), or an occupancy grid. The result is the .eodm file's bytes, ready for
// eodm::Map::view, or the file itself, written atomically.
//
//   #include <eodmc/compile.hpp>               // CMake: find_package(eodm CONFIG COMPONENTS compiler)
//   eodmc::AlignedBytes bytes = eodmc::compile(tree);           // target eodm::compiler
//   eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
//   eodmc::compileToFile(tree, "office.eodm");
//
// docs/embedding.md, "Compiling in-process", describes the options; they mean what the
// command's options of the same names mean (docs/cli.md). Every function throws
// eodmc::InputError (a std::runtime_error) for input it cannot compile, naming what was wrong,
// and std::runtime_error when a file cannot be written; a failed compileToFile leaves no file
// and keeps an existing one untouched.
#pragma once

#include <string>

#include "eodmc/eodm_builder.hpp"
#include "eodmc/input_error.hpp"
#include "eodmc/compiled_map.hpp"
#include "eodmc/node_list.hpp"
#include "eodmc/occupancy_grid.hpp"
#include "eodmc/octomap_reader.hpp"

namespace octomap {
template <class NODE>
class OccupancyOcTreeBase;
}

namespace eodmc {

struct CompileOptions {
  // OcTree input: unknown space, occupancy threshold, crop (--unknown, --occupied-threshold,
  // --bbox, the one-voxel margin). The tree itself is never changed.
  OccupancyOptions occupancy;
  // The encoding (--max-list-length ..., --threads) and an optional progress callback.
  BuildOptions build;
};

AlignedBytes compile(const octomap::OcTree& tree, const CompileOptions& options = {});
// Any other occupancy tree, octomap::OccupancyOcTreeBase<NODE> for any NODE (ColorOcTree,
// OcTreeStamped, a caller's own): read through OccupancyTreeAdapter, exactly as an OcTree is.
AlignedBytes compile(const OccupancyTreeView& tree, const CompileOptions& options = {});
template <class NODE>
AlignedBytes compile(const octomap::OccupancyOcTreeBase<NODE>& tree, const CompileOptions& options = {}) {
  return compile(OccupancyTreeAdapter<octomap::OccupancyOcTreeBase<NODE>>(tree), options);
}

// Black nodes in a world of 2^levels voxels, as a .lin file lists them; checked like one
// (dimension 2 or 3, 1 <= levels <= 16, each node inside the world and aligned to its depth, the
// extent inside the world, a positive voxel size, a finite origin).
AlignedBytes compile(const NodeList& nodes, const CompileOptions& options = {});

// A 2D grid, row y at world y = origin[1] + y * resolution (rows up, as a ROS map's world is).
AlignedBytes compile(const OccupancyGrid& grid, const CompileOptions& options = {});

void compileToFile(const octomap::OcTree& tree, const std::string& path, const CompileOptions& options = {});
void compileToFile(const OccupancyTreeView& tree, const std::string& path, const CompileOptions& options = {});
template <class NODE>
void compileToFile(const octomap::OccupancyOcTreeBase<NODE>& tree, const std::string& path,
                   const CompileOptions& options = {}) {
  compileToFile(OccupancyTreeAdapter<octomap::OccupancyOcTreeBase<NODE>>(tree), path, options);
}
void compileToFile(const NodeList& nodes, const std::string& path, const CompileOptions& options = {});
void compileToFile(const OccupancyGrid& grid, const std::string& path, const CompileOptions& options = {});

// Checks a node list as compile(NodeList) does; throws InputError saying what is wrong.
void checkNodeList(const NodeList& nodes);

}  // namespace eodmc
