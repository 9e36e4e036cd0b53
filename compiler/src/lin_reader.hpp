// Reader for the thesis' .lin octree lists (appendix C):
//   line 1: the number of levels n (optionally written "levels n"), 1 <= n <= 16
//   line 2: "sx sy sz", each 2^n, except sz = 0 for a 2D (quadtree) world
//   then one black node per line: "LC depth", LC the locational code written as an integer
//   (digits 0..3 in 2D, 0..7 in 3D, root first, leading zeros dropped), depth from the root.
// Blank lines and '#' comments are allowed anywhere. Any other content is an InputError with
// "file:line: reason".
//
// The format is in voxels. One comment line before the first node may place it in a world:
//   # eodm-world: origin X Y [Z] voxel-size S
// (one coordinate per axis of the map: the world coordinates of voxel corner 0, and world units
// per voxel), as eodmc convert writes it. Other tools see a comment; this reader sets the
// NodeList's origin and voxelSize from it, and refuses a malformed one.
#pragma once

#include <istream>
#include <string>

#include "eodmc/compile_options.hpp"
#include "eodmc/node_list.hpp"

namespace eodmc {

// How the world line begins (see above).
inline constexpr const char* kLinWorldPrefix = "# eodm-world:";

class LinReader {
 public:
  explicit LinReader(LevelConvention convention = LevelConvention::Depth) : convention_(convention) {}

  NodeList read(std::istream& in, const std::string& name) const;
  NodeList readFile(const std::string& path) const;

 private:
  LevelConvention convention_;
};

}  // namespace eodmc
