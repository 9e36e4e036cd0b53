#include "atlas_sources.hpp"

#include <algorithm>
#include <sstream>

#include "eodmc/input_error.hpp"

namespace eodmc {

namespace {

std::string frameText(const NodeList& l) {
  std::ostringstream s;  // six significant digits: enough to tell frames apart in a message
  s << l.dimension << "D, 2^" << l.levels << " voxels of " << l.voxelSize << " from (";
  for (int a = 0; a < l.dimension; ++a) s << (a ? ", " : "") << l.origin[a];
  s << ")";
  return s.str();
}

}  // namespace

NodeList mergeSources(std::vector<NodeList> sources, const std::vector<std::string>& names) {
  NodeList out = std::move(sources.at(0));
  for (size_t k = 1; k < sources.size(); ++k) {
    NodeList& s = sources[k];
    bool same = s.dimension == out.dimension && s.levels == out.levels && s.voxelSize == out.voxelSize;
    for (int a = 0; a < 3; ++a) same = same && s.origin[a] == out.origin[a];
    if (!same)
      throw InputError(names[k] + ": its world (" + frameText(s) + ") is not " + names[0] + "'s (" + frameText(out) +
                       "); the sources of one atlas share one frame");
    // A plain list of obstacles (a .lin: no unknown space, no threshold) adds to any world;
    // two sources with reading rules must have the same.
    const bool plain = s.sourceFlags == 0 && s.occupiedThreshold == 0;
    if (!plain && (s.sourceFlags != out.sourceFlags || s.occupiedThreshold != out.occupiedThreshold))
      throw InputError(names[k] + ": read with other occupancy rules (unknown space, threshold) than " + names[0]);
    if (!s.extent) out.extent.reset();
    else if (out.extent)
      for (int a = 0; a < out.dimension; ++a) {
        out.extent->lo[a] = std::min(out.extent->lo[a], s.extent->lo[a]);
        out.extent->hi[a] = std::max(out.extent->hi[a], s.extent->hi[a]);
      }
    out.nodes.insert(out.nodes.end(), s.nodes.begin(), s.nodes.end());
    s.nodes = {};
  }
  return out;
}

}  // namespace eodmc
