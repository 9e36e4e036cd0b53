#include "atlas_sources.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>

#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "eodmc/input_error.hpp"

namespace eodmc {

namespace {

// Splitting nodes to fit a frame whose offset is not a multiple of their edge makes
// (edge / alignment)^d pieces of each; past this many the sources are refused instead.
constexpr uint64_t kMaxSplitNodes = uint64_t{1} << 26;

std::string frameText(const NodeList& l) {
  std::ostringstream s;  // six significant digits: enough to tell frames apart in a message
  s << l.dimension << "D, 2^" << l.levels << " voxels of " << l.voxelSize << " from (";
  for (int a = 0; a < l.dimension; ++a) s << (a ? ", " : "") << l.origin[a];
  s << ")";
  return s.str();
}

bool sameFrame(const NodeList& a, const NodeList& b) {
  bool same = a.dimension == b.dimension && a.levels == b.levels && a.voxelSize == b.voxelSize;
  for (int k = 0; k < 3; ++k) same = same && a.origin[k] == b.origin[k];
  return same;
}

int64_t floorMod(int64_t v, int64_t m) { return ((v % m) + m) % m; }

// The exponent of the largest power of two dividing v > 0.
int trailingZeros(uint64_t v) {
  int n = 0;
  while (!(v & 1)) v >>= 1, ++n;
  return n;
}

// The edge of the largest node of l, in voxels (1 for no node): where l's frame moves by a
// multiple of it, every node of l stays an aligned node.
int64_t largestNode(const NodeList& l) {
  int depth = l.levels;
  for (const BlackNode& n : l.nodes) depth = std::min(depth, n.depth);
  return int64_t{1} << (l.levels - depth);
}

// Source k's nodes and extent moved by `shift` voxels into a world of `levels`, nodes larger
// than `alignment` split into aligned pieces of that edge first.
template <int D>
void reframe(NodeList& s, const int64_t* shift, int levels, int64_t alignment, NodeList& out) {
  const int finest = s.levels;
  for (const BlackNode& n : s.nodes) {
    uint32_t base[3] = {0, 0, 0};
    eodm::morton::decode<D>(n.morton, base);
    const int64_t edge = int64_t{1} << (finest - n.depth), piece = std::min(edge, alignment);
    const int depth = levels - (trailingZeros(static_cast<uint64_t>(piece)));
    const int64_t per = edge / piece;
    int64_t count = 1;
    for (int a = 0; a < D; ++a) count *= per;
    for (int64_t i = 0; i < count; ++i) {
      uint32_t at[3] = {0, 0, 0};
      int64_t rest = i;
      for (int a = 0; a < D; ++a, rest /= per)
        at[a] = static_cast<uint32_t>(base[a] + shift[a] + (rest % per) * piece);
      out.nodes.push_back(BlackNode{eodm::morton::encode<D>(at), depth});
    }
  }
  s.nodes = {};
}

// Sources on one lattice (the same dimension and voxel size, origins a whole number of voxels
// apart: OctoMap scans of one resolution, cropped differently) in one frame around them all.
// Its corner is the lowest of theirs, moved down to where every source's largest node stays
// aligned (docs/atlas.md, "Several sources"): OctoMap nodes are aligned in the key space the
// scans share, so for them nothing is split.
NodeList commonFrame(std::vector<NodeList>& sources, const std::vector<std::string>& names) {
  const NodeList& first = sources[0];
  const size_t count = sources.size();
  const int d = first.dimension;
  std::vector<std::array<int64_t, 3>> offset(count);  // voxels from source 0's origin
  for (size_t k = 0; k < count; ++k) {
    const NodeList& s = sources[k];
    if (s.dimension != d || s.voxelSize != first.voxelSize)
      throw InputError(names[k] + ": its world (" + frameText(s) + ") is not on " + names[0] + "'s lattice (" +
                       frameText(first) + "); the sources of one atlas share a dimension and a voxel size");
    for (int a = 0; a < 3; ++a) {
      const double voxels = (s.origin[a] - first.origin[a]) / first.voxelSize, whole = std::nearbyint(voxels);
      if (a >= d ? s.origin[a] != first.origin[a]
                 : !(std::fabs(voxels - whole) <= 1e-6) || std::fabs(whole) > double{int64_t{1} << 20})
        throw InputError(names[k] + ": its world (" + frameText(s) + ") is not on " + names[0] + "'s lattice (" +
                         frameText(first) + "): their origins are not a whole number of voxels apart");
      offset[k][a] = a < d ? static_cast<int64_t>(whole) : 0;
    }
  }
  // The common corner c voxels below source 0's: source k moves by c + offset_k, which keeps
  // its nodes whole when it is a multiple of its largest node. Those are congruences modulo
  // powers of two, solved largest first; a source they cannot all hold is split as little as
  // its move allows.
  std::vector<size_t> order(count);
  std::iota(order.begin(), order.end(), size_t{0});
  std::vector<int64_t> need(count);
  for (size_t k = 0; k < count; ++k) need[k] = largestNode(sources[k]);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return need[x] > need[y]; });
  int64_t modulus = need[order[0]];
  int64_t corner[3];
  for (int a = 0; a < 3; ++a) corner[a] = floorMod(-offset[order[0]][a], modulus);
  // The least such corner that puts every source at or above it.
  for (int a = 0; a < 3; ++a) {
    int64_t least = 0;
    for (size_t k = 0; k < count; ++k) least = std::max(least, -offset[k][a]);
    if (a >= d) corner[a] = 0;
    else if (corner[a] < least) corner[a] += (least - corner[a] + modulus - 1) / modulus * modulus;
  }
  std::vector<int64_t> alignment(count);
  uint64_t pieces = 0;
  int64_t reach = 2;
  for (size_t k = 0; k < count; ++k) {
    const NodeList& s = sources[k];
    int64_t align = need[k], move = 0;
    for (int a = 0; a < d; ++a) {
      move = corner[a] + offset[k][a];
      if (move % align) align = int64_t{1} << trailingZeros(static_cast<uint64_t>(move));
    }
    alignment[k] = align;
    if (align < need[k])
      for (const BlackNode& n : s.nodes) {
        const uint64_t edge = uint64_t{1} << (s.levels - n.depth);
        uint64_t split = 1;
        if (edge > static_cast<uint64_t>(align))
          for (int a = 0; a < d; ++a) split *= edge / static_cast<uint64_t>(align);
        pieces += split;
        if (pieces > kMaxSplitNodes)
          throw InputError(names[k] + ": its frame lies a multiple of only " + std::to_string(align) +
                           " voxels from the common one, which would split its nodes of up to " +
                           std::to_string(need[k]) + " voxels into more than " + std::to_string(kMaxSplitNodes) +
                           " pieces; build it in another source's frame");
      }
    for (int a = 0; a < d; ++a) {
      const int64_t hi = s.extent ? int64_t{s.extent->hi[a]} : int64_t{1} << s.levels;
      reach = std::max(reach, corner[a] + offset[k][a] + hi);
    }
  }
  int levels = 1;
  while ((int64_t{1} << levels) < reach) ++levels;
  for (size_t k = 0; k < count; ++k) levels = std::max(levels, trailingZeros(static_cast<uint64_t>(alignment[k])));
  if (levels > static_cast<int>(eodm::format::kMaxLevels))
    throw InputError(names[0] + " and the other sources span " + std::to_string(reach) +
                     " voxels along an axis, more than one world's 2^" + std::to_string(eodm::format::kMaxLevels));

  NodeList out;
  out.dimension = d;
  out.levels = levels;
  out.voxelSize = first.voxelSize;
  out.sourceFlags = first.sourceFlags;
  out.occupiedThreshold = first.occupiedThreshold;
  // The origin of a source whose corner is the common one, as it was read, so that the world
  // is bit for bit the one a single build of that frame has; else source 0's, moved.
  for (int a = 0; a < 3; ++a) out.origin[a] = first.origin[a] - static_cast<double>(corner[a]) * first.voxelSize;
  for (size_t k = 0; k < count; ++k) {
    bool atCorner = true;
    for (int a = 0; a < d; ++a) atCorner = atCorner && corner[a] + offset[k][a] == 0;
    if (atCorner) std::copy(sources[k].origin, sources[k].origin + 3, out.origin);
  }
  Extent extent{};
  for (int a = 0; a < d; ++a) extent.lo[a] = UINT32_MAX;
  for (size_t k = 0; k < count; ++k) {
    NodeList& s = sources[k];
    int64_t shift[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) shift[a] = corner[a] + offset[k][a];
    for (int a = 0; a < d; ++a) {
      const int64_t lo = s.extent ? int64_t{s.extent->lo[a]} : 0, hi = s.extent ? int64_t{s.extent->hi[a]} : int64_t{1} << s.levels;
      extent.lo[a] = std::min<uint32_t>(extent.lo[a], static_cast<uint32_t>(lo + shift[a]));
      extent.hi[a] = std::max<uint32_t>(extent.hi[a], static_cast<uint32_t>(hi + shift[a]));
    }
    if (d == 2) reframe<2>(s, shift, levels, alignment[k], out);
    else reframe<3>(s, shift, levels, alignment[k], out);
  }
  out.extent = extent;
  return out;
}

}  // namespace

NodeList mergeSources(std::vector<NodeList> sources, const std::vector<std::string>& names) {
  // A plain list of obstacles (a .lin: no unknown space, no threshold) adds to any world; two
  // sources with reading rules must have the same.
  for (size_t k = 1; k < sources.size(); ++k) {
    const NodeList& s = sources[k];
    const bool plain = s.sourceFlags == 0 && s.occupiedThreshold == 0;
    if (!plain && (s.sourceFlags != sources[0].sourceFlags || s.occupiedThreshold != sources[0].occupiedThreshold))
      throw InputError(names[k] + ": read with other occupancy rules (unknown space, threshold) than " + names[0]);
  }
  bool oneFrame = true;
  for (size_t k = 1; k < sources.size(); ++k) oneFrame = oneFrame && sameFrame(sources[k], sources[0]);
  if (!oneFrame) return commonFrame(sources, names);
  NodeList out = std::move(sources.at(0));
  for (size_t k = 1; k < sources.size(); ++k) {
    NodeList& s = sources[k];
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
