#include "lin_writer.hpp"

#include <charconv>
#include <string>

#include "lin_reader.hpp"

namespace eodmc {

namespace {

// The shortest text that reads back as the same double, so the world line round-trips exactly.
std::string exact(double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

void writeLin(const LeafSet& leaves, const NodeList& placement, std::ostream& out) {
  const int d = leaves.dimension, n = leaves.levels;
  const long size = 1L << n;
  out << "# written by eodmc convert: " << leaves.blackCount << " black nodes of the canonical octree\n";
  // The format is in voxels; the world frame rides in a comment that eodmc build reads back and
  // other readers skip (lin_reader.hpp).
  out << kLinWorldPrefix << " origin";
  for (int a = 0; a < d; ++a) out << " " << exact(placement.origin[a]);
  out << " voxel-size " << exact(placement.voxelSize) << "\n";
  // The extent from 0 (the .lin format has no low corner: a crop's margin below is kept).
  long hi[3] = {size, size, d == 3 ? size : 0};
  if (placement.extent)
    for (int a = 0; a < d; ++a) hi[a] = placement.extent->hi[a];
  out << n << "\n" << hi[0] << " " << hi[1] << " " << hi[2] << "\n";
  std::string digits;
  for (const Leaf& leaf : leaves.leaves) {
    if (!leaf.black) continue;
    const int depth = n - leaf.height;
    digits.clear();
    for (int j = 0; j < depth; ++j) {
      const int shift = d * (n - 1 - j);
      const int digit = static_cast<int>((leaf.morton >> shift) & ((1u << d) - 1));
      if (!digits.empty() || digit != 0) digits.push_back(static_cast<char>('0' + digit));
    }
    out << (digits.empty() ? "0" : digits) << " " << depth << "\n";
  }
}

}  // namespace eodmc
