// OctoMap input (.bt and .ot files) through liboctomap, as a NodeList in world units.
//
// What is an obstacle: every occupied leaf (the library's isNodeOccupied, i.e. the tree's
// occupancy threshold, or --occupied-threshold), plus, with UnknownSpace::Occupied, every
// unmapped node (a child the tree does not have) inside the crop region.
//
// The world: a cube of 2^levels voxels of the tree's resolution, its low corner on the OctoMap
// key grid at a multiple of the largest occupied leaf, so that every occupied leaf is exactly
// one node of our octree (depth levels - (16 - its OctoMap depth)) and the tree's own
// aggregation carries over. (Aligning the cube to its own size instead would make every map
// that crosses a world coordinate of 0 - the key space's centre, 2^15 - a 2^16 cube.)
//
// The crop: by default the bounding box of the occupied leaves, padded by `margin` voxels;
// the whole cube around it is the map (with unknown space occupied, unmapped space anywhere in
// the cube is black). With `bbox` (world units), exactly the voxels that box touches: leaves
// partly outside are clipped to it, and the rest of the cube is free padding.
//
// liboctomap is linked into the compiler library only; this header does not include it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "eodmc/compile_options.hpp"
#include "eodmc/node_list.hpp"
#include "eodmc/occupancy_tree_view.hpp"

namespace octomap {
class OcTree;
}

namespace eodmc {

// What the reader found and decided, for the build summary.
struct OctomapSummary {
  std::string treeType;         // "OcTree", "ColorOcTree", ...
  bool binary = true;           // .bt encoding (occupied/free only) rather than .ot
  double resolution = 0;
  uint64_t treeNodes = 0;
  uint64_t occupiedLeaves = 0;  // in the whole tree
  uint64_t unknownNodes = 0;    // unmapped nodes made black (UnknownSpace::Occupied only)
  double threshold = 0;         // the occupancy probability threshold applied
  bool thresholdOverridden = false;
  uint32_t cropLo[3] = {0, 0, 0}, cropHi[3] = {0, 0, 0};  // the crop box, in voxels of the cube
};

class OctomapReader {
 public:
  // maxMemory: bytes the tree's nodes may take (memory_budget.hpp); 0 = no limit.
  explicit OctomapReader(OccupancyOptions options = {}, uint64_t maxMemory = 0)
      : options_(options), maxMemory_(maxMemory) {}

  // Throws InputError naming the file.
  NodeList readFile(const std::string& path, OctomapSummary* summary = nullptr) const;

  // A tree the caller holds (a mapping node's live map), read the same way without changing it;
  // `name` is what errors call it. The caller links liboctomap for the tree it made.
  NodeList readTree(const octomap::OcTree& tree, const std::string& name = "<OcTree>",
                    OctomapSummary* summary = nullptr) const;
  // Any other occupancy tree (ColorOcTree, OcTreeStamped, ...): OccupancyTreeAdapter<Tree>(tree).
  NodeList readTree(const OccupancyTreeView& tree, const std::string& name, OctomapSummary* summary = nullptr) const;

 private:
  void checkThreshold(const std::string& name) const;
  NodeList fromTree(const OccupancyTreeView& tree, const std::string& name, OctomapSummary summary,
                    OctomapSummary* summaryOut) const;

  OccupancyOptions options_;
  uint64_t maxMemory_;
};

}  // namespace eodmc
