// The compiler's input, whatever file it came from: a world of 2^levels voxels per axis and a
// list of black octree nodes (possibly overlapping or repeated; their union is the obstacle set).
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace eodmc {

// A malformed input file. what() names the file and line (or byte offset) and the reason.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The error every reader gives for a file it cannot open, with the system's reason (errno as
// the failed open left it); the runtime's Map::open words it the same way.
inline InputError cannotOpenForReading(const std::string& path) {
  return InputError(path + ": cannot open for reading: " + std::strerror(errno));
}

// A token from an input file as an error message quotes it: at most 40 characters (then
// "...", and how long it was), control bytes shown as '?', so that a hostile 30 MB token or a
// binary blob never floods the terminal.
inline std::string shortened(const std::string& token) {
  constexpr size_t kMax = 40;
  std::string s = token.substr(0, kMax);
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  if (token.size() > kMax) s += "... (" + std::to_string(token.size()) + " bytes)";
  return s;
}

struct BlackNode {
  uint64_t morton;  // Morton code of the node's base voxel at the finest level
  int depth;        // 0 = the whole world, levels = one voxel
};

// The part of the world the source describes, voxels [lo, hi) per axis (unused axes 0): a
// grid's image, an OctoMap crop. Queries outside it answer `outside`; the octree's padding
// beyond it costs nothing in the file.
struct Extent {
  uint32_t lo[3] = {0, 0, 0};
  uint32_t hi[3] = {0, 0, 0};
};

struct NodeList {
  int dimension = 0;  // 2 or 3
  int levels = 0;     // n: 2^n voxels per axis, 1 <= n <= 16
  std::vector<BlackNode> nodes;
  double origin[3] = {0, 0, 0};  // world coordinates of voxel corner (0,0,0)
  double voxelSize = 1.0;        // world units per voxel
  std::optional<Extent> extent;  // none: the whole world
  // How the source was read, recorded in the file (Header::sourceFlags, occupiedThreshold).
  uint32_t sourceFlags = 0;
  double occupiedThreshold = 0;
};

}  // namespace eodmc
