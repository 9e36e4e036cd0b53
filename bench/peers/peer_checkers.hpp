// Today's peers of EODM, answering EODM's sphere query on the same box world,
// for benchmark harnesses. Link eodm_bench_peers; each adapter is there only when its Debian
// package was found, and its macro says so:
//   EODM_HAVE_OCTOMAP       buildBoxWorldOcTree, OctomapSphereChecker  (liboctomap-dev)
//   EODM_HAVE_FCL           FclSphereChecker                           (libfcl-dev 0.7)
//   EODM_HAVE_DYNAMICEDT3D  DynamicEdtChecker                          (libdynamicedt3d-dev)
// The oracle and the disagreement count need nothing. No third-party header is included from
// here: the adapters take and share the OcTree as std::shared_ptr<octomap::OcTree>.
//
//   auto tree = eodm::bench::buildBoxWorldOcTree(levels, world.boxes);
//   eodm::bench::OctomapSphereChecker octomap(tree);
//   eodm::bench::FclSphereChecker fcl(tree);
//   eodm::bench::DynamicEdtChecker edt(tree, levels);
//   bool hit = fcl.collides(p, r);
//
// All three are Euclidean; EODM is L1. peer_query_bench.cpp measures them side by side.
#pragma once

#include "euclidean_box_oracle.hpp"
#include "peer_exactness.hpp"

#ifdef EODM_HAVE_OCTOMAP
#include "box_world_octree.hpp"
#include "octomap_sphere_checker.hpp"
#endif
#ifdef EODM_HAVE_FCL
#include "fcl_sphere_checker.hpp"
#endif
#ifdef EODM_HAVE_DYNAMICEDT3D
#include "dynamic_edt_checker.hpp"
#endif
