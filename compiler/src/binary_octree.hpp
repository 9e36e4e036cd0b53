// A .bt file's node stream decoded into one array, as an OccupancyTreeView: the tree that
// liboctomap's readBinary builds from it, leaf for leaf and value for value, without a heap
// allocation per node (the library's tree of a large scan costs most of reading it).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "eodmc/occupancy_tree_view.hpp"
#include "octomap_file.hpp"

namespace eodmc {

class BinaryOctree final : public OccupancyTreeView {
 public:
  // `file`: a binary (.bt) file whose stream parseOctomapFile walked; `threshold`: the
  // occupancy probability that replaces the tree's default, as setOccupancyThres would.
  BinaryOctree(const OctomapFile& file, std::optional<double> threshold);

  std::string treeType() const override { return "OcTree"; }
  double resolution() const override { return resolution_; }
  size_t size() const override { return nodes_.size(); }
  double occupancyThreshold() const override;
  float occupancyThresholdLogOdds() const override { return thresholdLogOdds_; }
  double keyToCoord(uint16_t key) const override;
  void metricBounds(double lo[3], double hi[3]) const override;
  Node root() const override { return nodes_.empty() ? nullptr : &nodes_[0]; }
  bool hasChildren(Node node) const override { return of(node).mask != 0; }
  Node child(Node node, unsigned i) const override;
  float logOdds(Node node) const override { return of(node).logOdds; }

 private:
  // A node's children are consecutive, in child order, from `first`; `mask` has bit i for child i.
  struct Flat {
    uint32_t first = 0;
    uint8_t mask = 0;
    float logOdds = 0;
  };
  static const Flat& of(Node node) { return *static_cast<const Flat*>(node); }
  void decode(const std::string& bytes, size_t& at, uint32_t node);

  double resolution_;
  float thresholdLogOdds_, clampMin_, clampMax_;
  std::vector<Flat> nodes_;
};

}  // namespace eodmc
