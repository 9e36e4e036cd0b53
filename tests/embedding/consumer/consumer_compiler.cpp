// A mapping node's use of the compiler library: it holds a live octomap::OcTree, compiles it
// in-process and hands the map to its planners, without writing a .bt or running eodmc.
//   consumer_compiler OUT.eodm  -> prints one line per check; exit 0 when all hold
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <exception>

#include "eodm/eodm.hpp"
#include "eodm/morton.hpp"
#include "eodmc/eodmc.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  try {
    // A 10 cm tree holding one occupied voxel, the one around (1.05, 0.05, 0.05).
    octomap::OcTree tree(0.1);
    tree.updateNode(octomap::point3d(1.05f, 0.05f, 0.05f), true);
    tree.updateInnerOccupancy();

    const eodmc::AlignedBytes bytes = eodmc::compile(tree);
    const eodm::Map inMemory = eodm::Map::view(bytes.data(), bytes.size());
    eodmc::compileToFile(tree, argv[1]);
    const eodm::Map onDisk = eodm::Map::open(argv[1]);

    // Inside the voxel, and half a voxel before its face along x, in both maps (the crop's
    // one-voxel margin keeps that point inside the extent).
    const double inside[3] = {1.05, 0.05, 0.05}, before[3] = {0.95, 0.05, 0.05};
    bool ok = true;
    for (const eodm::Map* m : {&inMemory, &onDisk}) {
      const double d = m->distance(before, eodm::Metric::Euclidean);
      std::printf("inside %s, distance %.6g\n", m->collides(inside, 0.0) ? "collides" : "free", d);
      ok = ok && m->collides(inside, 0.0) && std::fabs(d - 0.05) < 1e-9;
    }

    // The same from a node list in memory: one black voxel at the centre of an 8^3 world.
    eodmc::NodeList nodes;
    nodes.dimension = 3;
    nodes.levels = 3;
    const uint32_t voxel[3] = {4, 4, 4};
    nodes.nodes.push_back({eodm::morton::encode<3>(voxel), 3});
    const eodmc::AlignedBytes small = eodmc::compile(nodes);
    const eodm::Map fromList = eodm::Map::view(small.data(), small.size());
    const double corner[3] = {0.5, 0.5, 0.5};
    std::printf("node list: distance %.6g\n", fromList.distance(corner));
    ok = ok && fromList.distance(corner) == 10.5;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
