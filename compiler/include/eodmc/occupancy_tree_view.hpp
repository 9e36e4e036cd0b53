// What OctomapReader needs of a live occupancy octree, whatever its node type: an OcTree, a
// ColorOcTree, an OcTreeStamped or a caller's own octomap::OccupancyOcTreeBase<NODE>. The
// adapter is a template the caller's translation unit instantiates (it has liboctomap's headers
// and links the library for the tree it made); the reader itself walks the view, so the
// compiler library is built once for every node type.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace eodmc {

class OccupancyTreeView {
 public:
  using Node = const void*;  // a node of the tree, nullptr for none

  virtual ~OccupancyTreeView() = default;
  virtual std::string treeType() const = 0;
  virtual double resolution() const = 0;
  virtual size_t size() const = 0;          // nodes in the tree
  virtual double occupancyThreshold() const = 0;        // the tree's own, a probability
  virtual float occupancyThresholdLogOdds() const = 0;  // the same, as the tree keeps it
  virtual double keyToCoord(uint16_t key) const = 0;    // the centre of the voxels of that key
  virtual void metricBounds(double lo[3], double hi[3]) const = 0;  // of every node the tree has
  virtual Node root() const = 0;
  virtual bool hasChildren(Node node) const = 0;
  virtual Node child(Node node, unsigned i) const = 0;  // OctoMap's child order; nullptr when absent
  virtual float logOdds(Node node) const = 0;
};

// Any octomap::OccupancyOcTreeBase<NODE> (or a class derived from one) as a view; it refers to
// `tree`, which must outlive it, and never changes it.
template <class Tree>
class OccupancyTreeAdapter final : public OccupancyTreeView {
 public:
  explicit OccupancyTreeAdapter(const Tree& tree) : tree_(tree) {}

  std::string treeType() const override { return tree_.getTreeType(); }
  double resolution() const override { return tree_.getResolution(); }
  size_t size() const override { return tree_.size(); }
  double occupancyThreshold() const override { return tree_.getOccupancyThres(); }
  float occupancyThresholdLogOdds() const override { return tree_.getOccupancyThresLog(); }
  double keyToCoord(uint16_t key) const override { return tree_.keyToCoord(key); }
  void metricBounds(double lo[3], double hi[3]) const override {
    tree_.getMetricMin(lo[0], lo[1], lo[2]);
    tree_.getMetricMax(hi[0], hi[1], hi[2]);
  }
  Node root() const override { return tree_.getRoot(); }
  bool hasChildren(Node node) const override { return tree_.nodeHasChildren(of(node)); }
  Node child(Node node, unsigned i) const override {
    return tree_.nodeChildExists(of(node), i) ? tree_.getNodeChild(of(node), i) : nullptr;
  }
  float logOdds(Node node) const override { return of(node)->getLogOdds(); }

 private:
  using TreeNode = typename Tree::NodeType;
  static const TreeNode* of(Node node) { return static_cast<const TreeNode*>(node); }

  const Tree& tree_;
};

}  // namespace eodmc
