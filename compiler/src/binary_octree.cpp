#include "binary_octree.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <limits>
#include <memory>

namespace eodmc {

namespace {

// The library's own numbers for a tree of this resolution: an empty OcTree holds them (its
// default thresholds and clamping, its key arithmetic), so that none is restated here.
const octomap::OcTree& emptyTree(double resolution) {
  thread_local std::unique_ptr<octomap::OcTree> tree;
  if (!tree || tree->getResolution() != resolution) tree = std::make_unique<octomap::OcTree>(resolution);
  return *tree;
}

}  // namespace

BinaryOctree::BinaryOctree(const OctomapFile& file, std::optional<double> threshold) : resolution_(file.resolution) {
  const octomap::OcTree& library = emptyTree(resolution_);
  thresholdLogOdds_ = threshold ? octomap::logodds(*threshold) : library.getOccupancyThresLog();
  clampMin_ = library.getClampingThresMinLog();
  clampMax_ = library.getClampingThresMaxLog();
  nodes_.reserve(file.nodes);  // the count the walk checked against the stream
  nodes_.emplace_back();
  size_t at = file.dataOffset;
  decode(file.bytes, at, 0);
}

// As OccupancyOcTreeBase::readBinaryNode: two bytes of two bits per child (bit 2i set and 2i+1
// clear: a free leaf; the reverse: an occupied leaf; both: a node whose own two bytes follow,
// depth first), the node itself at the clamping maximum until its children set it to the
// largest of theirs.
void BinaryOctree::decode(const std::string& bytes, size_t& at, uint32_t node) {
  const unsigned bits = static_cast<unsigned char>(bytes[at]) | static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 1])) << 8;
  at += 2;
  uint8_t mask = 0, inner = 0;
  for (unsigned i = 0; i < 8; ++i) {
    const unsigned pair = bits >> (2 * i) & 3;
    if (pair != 0) mask |= static_cast<uint8_t>(1u << i);
    if (pair == 3) inner |= static_cast<uint8_t>(1u << i);
  }
  const uint32_t first = static_cast<uint32_t>(nodes_.size());
  nodes_[node].first = first, nodes_[node].mask = mask, nodes_[node].logOdds = clampMax_;
  for (unsigned i = 0; i < 8; ++i)
    if (mask >> i & 1) {
      Flat child;
      child.logOdds = (bits >> (2 * i) & 3) == 1 ? clampMin_ : clampMax_;
      nodes_.push_back(child);
    }
  uint32_t k = first;
  for (unsigned i = 0; i < 8; ++i) {
    if (!(mask >> i & 1)) continue;
    if (inner >> i & 1) {
      decode(bytes, at, k);
      float largest = -std::numeric_limits<float>::max();  // OcTreeNode::getMaxChildLogOdds
      const Flat& c = nodes_[k];
      for (uint32_t j = c.first; j < c.first + static_cast<uint32_t>(__builtin_popcount(c.mask)); ++j)
        largest = std::max(largest, nodes_[j].logOdds);
      nodes_[k].logOdds = largest;
    }
    ++k;
  }
}

double BinaryOctree::occupancyThreshold() const { return octomap::probability(thresholdLogOdds_); }

double BinaryOctree::keyToCoord(uint16_t key) const { return emptyTree(resolution_).keyToCoord(key); }

OccupancyTreeView::Node BinaryOctree::child(Node node, unsigned i) const {
  const Flat& n = of(node);
  if (!(n.mask >> i & 1)) return nullptr;
  return &nodes_[n.first + static_cast<uint32_t>(__builtin_popcount(n.mask & ((1u << i) - 1)))];
}

// As OcTreeBaseImpl's const getMetricMin and getMetricMax: the corners of every leaf's cube,
// its centre (from its key and depth, as the leaf iterator finds them) less and plus half its size.
void BinaryOctree::metricBounds(double lo[3], double hi[3]) const {
  const octomap::OcTree& library = emptyTree(resolution_);
  for (int a = 0; a < 3; ++a) lo[a] = std::numeric_limits<double>::max(), hi[a] = -std::numeric_limits<double>::max();
  struct At {
    uint32_t node;
    octomap::OcTreeKey key;
    unsigned depth;
  };
  const octomap::key_type top = library.coordToKey(0.0);  // the root's key, tree_max_val
  std::vector<At> stack{{0, octomap::OcTreeKey(top, top, top), 0}};
  while (!stack.empty()) {
    const At at = stack.back();
    stack.pop_back();
    const Flat& n = nodes_[at.node];
    if (n.mask == 0) {
      const double half = library.getNodeSize(at.depth) / 2.0;
      for (int a = 0; a < 3; ++a) {
        const double c = library.keyToCoord(at.key[a], at.depth);
        lo[a] = std::min(lo[a], c - half), hi[a] = std::max(hi[a], c + half);
      }
      continue;
    }
    const octomap::key_type offset = static_cast<octomap::key_type>(top >> (at.depth + 1));
    uint32_t k = n.first;
    for (unsigned i = 0; i < 8; ++i) {
      if (!(n.mask >> i & 1)) continue;
      At c{k++, {}, at.depth + 1};
      octomap::computeChildKey(i, offset, at.key, c.key);
      stack.push_back(c);
    }
  }
}

}  // namespace eodmc
