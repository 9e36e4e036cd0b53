// The four methods of thesis chapter 4 as comparison methods (bench/comparison_method.hpp):
// the dense distance map (DM), the octree, Jung's ODM and EODM. Every build starts from the
// environment's canonical octree, as the thesis' creation times do ("to create the EODM from an
// octree"); making that octree from the node list is timed once per environment by the harness.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "comparison_method.hpp"
#include "dense_distance_map.hpp"
#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "flat_octree.hpp"
#include "octree_distance_map.hpp"

namespace eodm::bench {

// DM: rasterises the octree's black leaves, then the L1 distance transform.
template <int D>
class DenseMethod final : public TimedMethod<DenseMethod<D>> {
 public:
  const char* name() const override { return "DM"; }
  bool exact() const override { return false; }
  void build(const BuildInput& in) override {
    dm_.reset();
    dm_.emplace(in.octree);
  }
  size_t memoryBytes() const override { return dm_->bytes(); }
  bool collides(const double* p, double r) const override { return dm_->collides(p, r); }

 private:
  std::optional<DenseDistanceMap<D>> dm_;
};

// Octree: the flat octree and the thesis' depth-first search.
template <int D>
class OctreeMethod final : public TimedMethod<OctreeMethod<D>> {
 public:
  const char* name() const override { return "Octree"; }
  bool exact() const override { return true; }
  void build(const BuildInput& in) override {
    tree_.reset();
    tree_.emplace(in.octree);
  }
  size_t memoryBytes() const override { return tree_->bytes(); }
  bool collides(const double* p, double r) const override { return tree_->collides(p, r); }

 private:
  std::optional<FlatOctree<D>> tree_;
};

// ODM: the flat octree plus min/max NSI per white node.
template <int D>
class OdmMethod final : public TimedMethod<OdmMethod<D>> {
 public:
  const char* name() const override { return "ODM"; }
  bool exact() const override { return true; }
  void build(const BuildInput& in) override {
    odm_.reset();
    odm_.emplace(in.octree);
  }
  size_t memoryBytes() const override { return odm_->bytes(); }
  bool collides(const double* p, double r) const override { return odm_->collides(p, r); }

 private:
  std::optional<OctreeDistanceMap<D>> odm_;
};

// EODM: eodmc's build from the canonical octree, serialised to the bytes of a .eodm file
// (memoryBytes is the file's size), queried through eodm::Map over those bytes in metric M (L1,
// the thesis', or Euclidean). Batches go through the runtime's batch API.
template <eodm::Metric M>
class EodmMethodOf final : public TimedMethod<EodmMethodOf<M>> {
 public:
  const char* name() const override { return M == eodm::Metric::L1 ? "EODM" : "EODM L2"; }
  bool exact() const override { return true; }
  Metric metric() const override { return M == eodm::Metric::L1 ? Metric::L1 : Metric::Euclidean; }
  void build(const BuildInput& in) override {
    map_.reset();
    bytes_ = eodmc::AlignedBytes();
    bytes_ = eodmc::serialize(eodmc::buildEodm(in.octree, in.nodes));
    map_.emplace(eodm::Map::view(bytes_.data(), bytes_.size()));
  }
  size_t memoryBytes() const override { return bytes_.size(); }
  bool collides(const double* p, double r) const override {
    if constexpr (M == eodm::Metric::L1) return map_->collides(p, r);
    else return map_->collides(p, r, M);
  }
  void collidesBatch(const QuerySet& q, size_t first, size_t n, bool* out) const override {
    if constexpr (M == eodm::Metric::L1) map_->collides(q.point(first), q.radii.data() + first, n, out);
    else map_->collides(q.point(first), q.radii.data() + first, n, out, M);
  }

 private:
  eodmc::AlignedBytes bytes_;
  std::optional<eodm::Map> map_;
};
using EodmMethod = EodmMethodOf<eodm::Metric::L1>;
// Its exact Euclidean check (docs/math.md §8), for the Euclidean questions the peers answer.
using EodmEuclideanMethod = EodmMethodOf<eodm::Metric::Euclidean>;

// The thesis' four, baseline first (ratios are to the DM).
template <int D>
std::vector<std::unique_ptr<Method>> thesisMethods() {
  std::vector<std::unique_ptr<Method>> m;
  m.push_back(std::make_unique<DenseMethod<D>>());
  m.push_back(std::make_unique<OctreeMethod<D>>());
  m.push_back(std::make_unique<OdmMethod<D>>());
  m.push_back(std::make_unique<EodmMethod>());
  return m;
}

}  // namespace eodm::bench
