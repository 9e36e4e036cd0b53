#include "octomap_reader.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/AbstractOccupancyOcTree.h>
#include <octomap/OcTree.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "binary_octree.hpp"
#include "box_nodes.hpp"
#include "input_checks.hpp"
#include "memory_budget.hpp"
#include "octomap_file.hpp"
#include "stderr_silence.hpp"
#include "eodmc/input_error.hpp"

namespace eodmc {

namespace {

constexpr int kKeyBits = 16;                        // OctoMap keys: 16 bits per axis
constexpr uint32_t kKeySpace = 1u << kKeyBits;      // keys 0 .. 65535
constexpr uint32_t kKeyCentre = kKeySpace / 2;      // the key of world coordinate 0

// An OctoMap node in key space: the keys [lo, lo + 2^(16 - depth)) along each axis.
struct KeyNode {
  uint32_t lo[3];
  int depth;
  uint32_t size() const { return 1u << (kKeyBits - depth); }
};

struct KeyBox {
  uint32_t lo[3], hi[3];  // [lo, hi), hi <= 2^16
};

// liboctomap reports on std::cerr (debug chatter included); captured while it runs, so that
// eodmc's output stays its own and a failure can quote what the library said.
class CerrCapture {
 public:
  CerrCapture() : old_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(old_); }
  CerrCapture(const CerrCapture&) = delete;
  CerrCapture& operator=(const CerrCapture&) = delete;

  std::string text() const {
    std::string s = text_.str();
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s.empty() ? "" : " (liboctomap: " + s + ")";
  }

 private:
  std::ostringstream text_;
  std::streambuf* old_;
};

[[noreturn]] void fail(const std::string& name, const std::string& why) { throw InputError(name + ": " + why); }

// The file's tree as an OcTree, its leaves classified by `threshold` (or the tree's own).
// Other occupancy tree types (ColorOcTree, OcTreeStamped, any registered id) go through the
// library's own binary encoding: it writes each leaf as occupied or free by the tree's
// isNodeOccupied, keeping the structure, which is all the compiler needs.
std::unique_ptr<octomap::OcTree> loadTree(const OctomapFile& file, std::optional<double> threshold,
                                          OctomapSummary& summary) {
  std::istringstream in(file.bytes);
  if (file.encoding == OctomapEncoding::Binary) {
    auto tree = std::make_unique<octomap::OcTree>(file.resolution);
    CerrCapture cerr;
    if (!tree->readBinary(in)) fail(file.name, "liboctomap cannot read this .bt file" + cerr.text());
    if (threshold) tree->setOccupancyThres(*threshold);
    summary.threshold = tree->getOccupancyThres();
    return tree;
  }

  CerrCapture cerr;
  std::unique_ptr<octomap::AbstractOcTree> any;
  {
    StderrSilence quiet;  // an unknown type is reported on the C stream too ("ERROR: Could not create ...")
    any.reset(octomap::AbstractOcTree::read(in));
  }
  if (!any) fail(file.name, "liboctomap cannot read tree type '" + file.id + "'" + cerr.text());
  if (any->size() != file.nodes)
    fail(file.name, "truncated or corrupt: the header declares " + std::to_string(file.nodes) +
                        " nodes but liboctomap read " + std::to_string(any->size()));
  auto* occupancy = dynamic_cast<octomap::AbstractOccupancyOcTree*>(any.get());
  if (occupancy == nullptr) fail(file.name, "tree type '" + file.id + "' holds no occupancy");
  if (threshold) occupancy->setOccupancyThres(*threshold);
  summary.threshold = occupancy->getOccupancyThres();
  if (dynamic_cast<octomap::OcTree*>(any.get()) != nullptr)
    return std::unique_ptr<octomap::OcTree>(static_cast<octomap::OcTree*>(any.release()));

  std::stringstream binary;
  {
    StderrSilence quiet;
    occupancy->writeBinaryConst(binary);
  }
  auto tree = std::make_unique<octomap::OcTree>(file.resolution);
  if (!tree->readBinary(binary)) fail(file.name, "cannot convert tree type '" + file.id + "'" + cerr.text());
  return tree;
}

struct Collected {
  std::vector<KeyNode> occupied;
  std::vector<KeyNode> unknown;  // children the tree does not have
};

// `occupiedLogOdds`: the threshold as the tree keeps it (isNodeOccupied compares the same float),
// so that a caller's threshold applies without changing the tree.
void collect(const OccupancyTreeView& tree, OccupancyTreeView::Node node, const KeyNode& at, bool wantUnknown,
             float occupiedLogOdds, Collected& out) {
  if (!tree.hasChildren(node)) {
    if (tree.logOdds(node) >= occupiedLogOdds) out.occupied.push_back(at);
    return;
  }
  const uint32_t half = at.size() / 2;
  for (unsigned i = 0; i < 8; ++i) {
    // OctoMap's child index: bit 0 is x, bit 1 y, bit 2 z (as in our Morton order).
    KeyNode child{{at.lo[0] + (i & 1) * half, at.lo[1] + ((i >> 1) & 1) * half, at.lo[2] + ((i >> 2) & 1) * half},
                  at.depth + 1};
    if (const OccupancyTreeView::Node c = tree.child(node, i))
      collect(tree, c, child, wantUnknown, occupiedLogOdds, out);
    else if (wantUnknown) out.unknown.push_back(child);
  }
}

bool intersects(const KeyNode& n, const KeyBox& b) {
  for (int a = 0; a < 3; ++a)
    if (n.lo[a] >= b.hi[a] || n.lo[a] + n.size() <= b.lo[a]) return false;
  return true;
}

// The occupied leaves' bounding box, padded by `margin` voxels (clamped to the key space).
KeyBox occupiedBounds(const std::vector<KeyNode>& occupied, uint32_t margin) {
  KeyBox b{{kKeySpace, kKeySpace, kKeySpace}, {0, 0, 0}};
  for (const KeyNode& n : occupied)
    for (int a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], n.lo[a]), b.hi[a] = std::max(b.hi[a], n.lo[a] + n.size());
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = b.lo[a] > margin ? b.lo[a] - margin : 0;
    b.hi[a] = std::min<uint64_t>(uint64_t{b.hi[a]} + margin, kKeySpace);
  }
  return b;
}

// The voxels a world box [min, max] touches, as keys (the library's coordToKey: floor).
KeyBox bboxKeys(const std::string& name, const std::array<double, 6>& box, double resolution) {
  KeyBox b{};
  static const char* const kAxis = "xyz";
  for (int a = 0; a < 3; ++a) {
    const double lo = box[a], hi = box[a + 3];
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
      fail(name, std::string("--bbox: need ") + kAxis[a] + "min < " + kAxis[a] + "max");
    const double kLo = std::floor(lo / resolution) + kKeyCentre, kHi = std::ceil(hi / resolution) + kKeyCentre;
    if (kHi <= 0 || kLo >= kKeySpace) fail(name, std::string("--bbox lies outside the tree's key space along ") + kAxis[a]);
    b.lo[a] = static_cast<uint32_t>(std::max(kLo, 0.0));
    b.hi[a] = static_cast<uint32_t>(std::min(kHi, double{kKeySpace}));
  }
  return b;
}

// A --bbox that misses every node the scan has would make a map of padding alone (all free, or
// all black with unknown space occupied): a mistyped box, most likely, so it is refused.
void checkBboxMeetsScan(const std::string& name, const std::array<double, 6>& box, const OccupancyTreeView& tree) {
  if (tree.root() == nullptr) return;  // no scan to meet: the box is the whole world chosen
  double lo[3], hi[3];
  tree.metricBounds(lo, hi);
  for (int a = 0; a < 3; ++a)
    if (box[a + 3] <= lo[a] || box[a] >= hi[a]) {
      char bounds[160];
      std::snprintf(bounds, sizeof bounds, "x [%.6g, %.6g], y [%.6g, %.6g], z [%.6g, %.6g]", lo[0], hi[0], lo[1], hi[1],
                    lo[2], hi[2]);
      fail(name, std::string("--bbox lies wholly outside the scan along ") + "xyz"[a] + "; the scan spans " + bounds);
    }
}

int log2Ceil(uint64_t v) {
  int l = 0;
  while ((uint64_t{1} << l) < v) ++l;
  return l;
}


// The world cube around the crop: its low corner at a multiple of the largest occupied leaf in
// the crop, so that leaf and every smaller one is one node of our tree; its edge the least power
// of two that reaches.
struct Cube {
  uint32_t corner[3];
  int levels;
  uint64_t edge;
};

Cube cubeAround(const std::vector<KeyNode>& occupied, const KeyBox& crop) {
  uint32_t align = 1;
  for (const KeyNode& n : occupied)
    if (intersects(n, crop)) align = std::max(align, n.size());
  Cube cube;
  uint64_t reach = 2;  // at least 2 voxels: levels >= 1
  for (int a = 0; a < 3; ++a) {
    cube.corner[a] = crop.lo[a] / align * align;
    reach = std::max<uint64_t>(reach, crop.hi[a] - cube.corner[a]);
  }
  cube.levels = std::max(log2Ceil(reach), log2Ceil(align));
  cube.edge = uint64_t{1} << cube.levels;
  return cube;
}

// The crop in voxels of the cube, clipped to it (a --bbox may reach past the key space).
Extent extentIn(const Cube& cube, const KeyBox& crop) {
  Extent extent;
  for (int a = 0; a < 3; ++a) {
    extent.lo[a] = static_cast<uint32_t>(std::max<int64_t>(int64_t{crop.lo[a]} - cube.corner[a], 0));
    extent.hi[a] = static_cast<uint32_t>(std::min<int64_t>(int64_t{crop.hi[a]} - cube.corner[a], int64_t(cube.edge)));
  }
  return extent;
}

// Appends the part of key node `n` inside `region` to the list, in voxels of the cube: the node
// itself where it lies whole and aligned, else the boxes that tile the part. Fails when the list
// would pass `nodeLimit` nodes (maxMemory bytes at ~1 KiB each).
void appendKeyNode(NodeList& list, const KeyNode& n, const KeyBox& region, const Cube& cube, uint64_t nodeLimit,
                   uint64_t maxMemory, const std::string& path) {
  uint32_t lo[3], hi[3];
  bool whole = true;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(n.lo[a], region.lo[a]);
    hi[a] = std::min(n.lo[a] + n.size(), region.hi[a]);
    if (lo[a] >= hi[a]) return;
    whole &= lo[a] == n.lo[a] && hi[a] == n.lo[a] + n.size() && (n.lo[a] - cube.corner[a]) % n.size() == 0;
    lo[a] -= cube.corner[a];
    hi[a] -= cube.corner[a];
  }
  // Unknown space cut by the crop splits into O(surface) nodes, far more than the tree has:
  // the budget stops it as the nodes are made, not after.
  const bool fits = whole ? list.nodes.size() < nodeLimit : appendBoxNodes(list, lo, hi, nodeLimit);
  if (!fits)
    fail(path, "the crop makes more than " + std::to_string(nodeLimit) + " black nodes, which at ~1 KiB each need more "
               "than --max-memory " + formatBytes(maxMemory) + "; crop it with --bbox or raise --max-memory");
  if (whole) list.nodes.push_back({eodm::morton::encode<3>(lo), cube.levels - (kKeyBits - n.depth)});
}

// The occupied leaves at the threshold in force and, with unknown space occupied, the unmapped
// nodes.
Collected collectLeaves(const OccupancyTreeView& tree, const OccupancyOptions& options) {
  const float occupiedLogOdds = options.occupiedThreshold ? octomap::logodds(*options.occupiedThreshold)
                                                           : tree.occupancyThresholdLogOdds();
  Collected found;
  const bool wantUnknown = options.unknown == UnknownSpace::Occupied;
  if (tree.root() != nullptr) collect(tree, tree.root(), KeyNode{{0, 0, 0}, 0}, wantUnknown, occupiedLogOdds, found);
  else if (wantUnknown) found.unknown.push_back(KeyNode{{0, 0, 0}, 0});
  return found;
}

// The crop, in keys: the --bbox, or the occupied leaves' bounding box and the margin.
KeyBox cropOf(const OccupancyTreeView& tree, const Collected& found, const std::string& path, double threshold,
              const OccupancyOptions& options) {
  if (!options.bbox && found.occupied.empty())
    fail(path, "no occupied voxels at occupancy threshold " + std::to_string(threshold) +
                   ": nothing to crop to (give --bbox to choose the region)");
  const KeyBox crop = options.bbox ? bboxKeys(path, *options.bbox, tree.resolution())
                                    : occupiedBounds(found.occupied, options.margin.value_or(kDefaultMargin));
  if (options.bbox) checkBboxMeetsScan(path, *options.bbox, tree);
  return crop;
}

}  // namespace

void OctomapReader::checkThreshold(const std::string& name) const {
  if (options_.occupiedThreshold && !(*options_.occupiedThreshold > 0 && *options_.occupiedThreshold < 1))
    fail(name, "--occupied-threshold must be a probability strictly between 0 and 1");
}

NodeList OctomapReader::readFile(const std::string& path, OctomapSummary* summaryOut) const {
  checkThreshold(path);
  const OctomapFile file = readOctomapFile(path);
  // Before the library allocates the tree: its nodes are the first cost.
  checkMemoryBudget(path, file.nodes, "OctoMap tree nodes", maxMemory_);

  OctomapSummary summary;
  summary.treeType = file.id;
  summary.binary = file.encoding == OctomapEncoding::Binary;
  if (summary.binary && file.walked) {  // the stream checked: decoded without the library's tree
    const BinaryOctree tree(file, options_.occupiedThreshold);
    summary.threshold = tree.occupancyThreshold();
    return fromTree(tree, path, summary, summaryOut);
  }
  const std::unique_ptr<octomap::OcTree> tree = loadTree(file, options_.occupiedThreshold, summary);
  return fromTree(OccupancyTreeAdapter<octomap::OcTree>(*tree), path, summary, summaryOut);
}

NodeList OctomapReader::readTree(const octomap::OcTree& tree, const std::string& name, OctomapSummary* summary) const {
  return readTree(OccupancyTreeAdapter<octomap::OcTree>(tree), name, summary);
}

NodeList OctomapReader::readTree(const OccupancyTreeView& tree, const std::string& name, OctomapSummary* summaryOut) const {
  checkThreshold(name);
  OctomapSummary summary;
  summary.treeType = tree.treeType();
  summary.binary = false;
  // As the tree would report it after setOccupancyThres: the library keeps a float log-odds.
  summary.threshold = options_.occupiedThreshold ? octomap::probability(octomap::logodds(*options_.occupiedThreshold))
                                                 : tree.occupancyThreshold();
  return fromTree(tree, name, summary, summaryOut);
}

NodeList OctomapReader::fromTree(const OccupancyTreeView& tree, const std::string& path, OctomapSummary summary,
                                 OctomapSummary* summaryOut) const {
  summary.resolution = tree.resolution();
  summary.treeNodes = tree.size();
  summary.thresholdOverridden = options_.occupiedThreshold.has_value();
  // The world's corners lie up to 2^15 resolutions from 0, and the runtime divides by the
  // resolution: both must stay finite.
  const double res = summary.resolution;
  const double zero[3] = {0, 0, 0};
  checkWorldUnits(path, res, zero, 3);
  const Collected found = collectLeaves(tree, options_);
  summary.occupiedLeaves = found.occupied.size();
  const KeyBox crop = cropOf(tree, found, path, summary.threshold, options_);
  const Cube cube = cubeAround(found.occupied, crop);

  // Where obstacles may be: the crop box for --bbox, else the whole cube (clipped to the key
  // space, outside of which OctoMap has no voxels).
  KeyBox region = crop;
  if (!options_.bbox)
    for (int a = 0; a < 3; ++a)
      region.lo[a] = cube.corner[a], region.hi[a] = std::min<uint64_t>(cube.corner[a] + cube.edge, kKeySpace);

  NodeList list;
  list.dimension = 3;
  list.levels = cube.levels;
  list.voxelSize = res;
  for (int a = 0; a < 3; ++a)
    list.origin[a] = tree.keyToCoord(static_cast<uint16_t>(cube.corner[a])) - res / 2;
  list.sourceFlags = eodm::format::kSourceHasUnknown |
                     (options_.unknown == UnknownSpace::Occupied ? eodm::format::kSourceUnknownOccupied : 0);
  list.occupiedThreshold = summary.threshold;

  const uint64_t nodeLimit = maxMemory_ ? maxMemory_ / kBytesPerInputNode : UINT64_MAX;
  for (const KeyNode& n : found.occupied) appendKeyNode(list, n, region, cube, nodeLimit, maxMemory_, path);
  const size_t beforeUnknown = list.nodes.size();
  for (const KeyNode& n : found.unknown) appendKeyNode(list, n, region, cube, nodeLimit, maxMemory_, path);
  summary.unknownNodes = list.nodes.size() - beforeUnknown;
  list.extent = extentIn(cube, crop);
  for (int a = 0; a < 3; ++a) summary.cropLo[a] = crop.lo[a] - cube.corner[a], summary.cropHi[a] = crop.hi[a] - cube.corner[a];

  if (summaryOut) *summaryOut = summary;
  return list;
}

}  // namespace eodmc
