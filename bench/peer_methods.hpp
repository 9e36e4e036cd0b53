// Today's peers of EODM (bench/peers/) as methods of the thesis harness
// (comparison_method.hpp), so that they answer the same queries on the standard 3D
// environments beside the thesis' four. Each is there only when its Debian package was found
// (EODM_HAVE_* from eodm_bench_peers); peerMethods() lists those built.
//
// Every peer builds its own map from the environment's boxes: the OcTree at resolution 1 with
// free space explicit, as a sensor's map (box_world_octree.hpp), then its own structure on it.
// Their creation times therefore start from the boxes, where the thesis' methods' start from
// the canonical octree (which the harness times once per environment).
//
// They are Euclidean: a sphere of radius r is the Euclidean ball, which holds the L1 ball of
// radius r, so they answer a different (larger) question than EODM and are judged against the
// Euclidean oracle (peers/euclidean_box_oracle.hpp).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "comparison_method.hpp"
#include "peer_checkers.hpp"

namespace eodm::bench {

#ifdef EODM_HAVE_OCTOMAP

inline std::shared_ptr<octomap::OcTree> peerOcTree(const BuildInput& in) {
  return buildBoxWorldOcTree(in.environment.levels, in.environment.boxes);
}

// OcTree::search: is p's voxel occupied? A point query (r = 0), and for the voxel: a point on a
// box's upper face lies in the next, free voxel, so it is not exact even at r = 0.
class OctomapSearchMethod final : public TimedMethod<OctomapSearchMethod> {
 public:
  const char* name() const override { return "OctoMap search"; }
  bool exact() const override { return false; }
  Metric metric() const override { return Metric::Euclidean; }
  bool pointQuery() const override { return true; }
  void build(const BuildInput& in) override {
    octomap_.reset();
    octomap_.emplace(peerOcTree(in));
  }
  size_t memoryBytes() const override { return octomap_->memoryBytes(); }
  bool collides(const double* p, double) const override { return octomap_->occupied(p); }

 private:
  std::optional<OctomapSphereChecker> octomap_;
};

// The sphere test over the leaves in the ball's bounding box (begin_leafs_bbx), exact.
class OctomapBbxMethod final : public TimedMethod<OctomapBbxMethod> {
 public:
  const char* name() const override { return "OctoMap bbx"; }
  bool exact() const override { return true; }
  Metric metric() const override { return Metric::Euclidean; }
  void build(const BuildInput& in) override {
    octomap_.reset();
    octomap_.emplace(peerOcTree(in));
  }
  size_t memoryBytes() const override { return octomap_->memoryBytes(); }
  bool collides(const double* p, double r) const override { return octomap_->collides(p, r); }

 private:
  std::optional<OctomapSphereChecker> octomap_;
};

#ifdef EODM_HAVE_FCL
// fcl::collide of an fcl::Sphere against the fcl::OcTree wrapping the OcTree, as MoveIt asks;
// exact. Memory: the OcTree it traverses plus the wrapper.
class FclMethod final : public TimedMethod<FclMethod> {
 public:
  const char* name() const override { return "FCL"; }
  bool exact() const override { return true; }
  Metric metric() const override { return Metric::Euclidean; }
  void build(const BuildInput& in) override {
    fcl_.reset();
    octomap_.reset();
    const auto tree = peerOcTree(in);
    octomap_.emplace(tree);
    fcl_.emplace(tree);
  }
  size_t memoryBytes() const override { return octomap_->memoryBytes() + fcl_->wrapperBytes(); }
  bool collides(const double* p, double r) const override { return fcl_->collides(p, r); }

 private:
  std::optional<OctomapSphereChecker> octomap_;  // its memory count
  std::optional<FclSphereChecker> fcl_;
};
#endif

#ifdef EODM_HAVE_DYNAMICEDT3D
// DynamicEDT3D's getDistance(p) <= r: the distance between voxel centres, so not exact (it
// misses collisions near obstacles; dynamic_edt_checker.hpp). Memory: its grid, the estimate of
// DynamicEdtChecker::gridBytes (the OcTree it is updated from is not counted: queries do not
// read it).
class DynamicEdtMethod final : public TimedMethod<DynamicEdtMethod> {
 public:
  const char* name() const override { return "DynamicEDT3D"; }
  bool exact() const override { return false; }
  Metric metric() const override { return Metric::Euclidean; }
  void build(const BuildInput& in) override {
    edt_.reset();
    edt_.emplace(peerOcTree(in), in.environment.levels);
  }
  size_t memoryBytes() const override { return edt_->gridBytes(); }
  bool collides(const double* p, double r) const override { return edt_->collides(p, r); }

 private:
  std::optional<DynamicEdtChecker> edt_;
};
#endif

#endif  // EODM_HAVE_OCTOMAP

// The peers built into this binary (none without OctoMap), in the order the tables list them.
inline std::vector<std::unique_ptr<Method>> peerMethods() {
  std::vector<std::unique_ptr<Method>> m;
#ifdef EODM_HAVE_OCTOMAP
  m.push_back(std::make_unique<OctomapSearchMethod>());
  m.push_back(std::make_unique<OctomapBbxMethod>());
#endif
#ifdef EODM_HAVE_FCL
  m.push_back(std::make_unique<FclMethod>());
#endif
#ifdef EODM_HAVE_DYNAMICEDT3D
  m.push_back(std::make_unique<DynamicEdtMethod>());
#endif
  return m;
}

// What is missing from peerMethods(), for the harness to say so ("" when all are there).
inline const char* missingPeers() {
#if !defined(EODM_HAVE_OCTOMAP)
  return "OctoMap, FCL and DynamicEDT3D (liboctomap-dev not found)";
#elif !defined(EODM_HAVE_FCL) && !defined(EODM_HAVE_DYNAMICEDT3D)
  return "FCL and DynamicEDT3D (libfcl-dev, libdynamicedt3d-dev not found)";
#elif !defined(EODM_HAVE_FCL)
  return "FCL (libfcl-dev not found)";
#elif !defined(EODM_HAVE_DYNAMICEDT3D)
  return "DynamicEDT3D (libdynamicedt3d-dev not found)";
#else
  return "";
#endif
}

}  // namespace eodm::bench
