// Writes the standard environments of the thesis experiments (bench/standard_environments.hpp)
// as thesis .lin files, so that eodmc (and the thesis' own tools) can compile them:
//
//   eodm_environments OUT_DIR            the five 256^2 and five 256^3 worlds
//   eodm_environments OUT_DIR --scale    also the 3D scale series (64^3 ... 65536^3)
//   eodm_environments OUT_DIR --bt       also the five 256^3 worlds as OctoMap .bt files: the
//                                        OcTree the peers query (bench/peers/box_world_octree.hpp),
//                                        which eodmc compiles to the same map as the .lin
//
// Each file is the canonical octree's black leaves (eodmc::writeLin), preceded by a comment
// naming the world; `eodmc build OUT_DIR/3d-4-cluttered.lin -o x.eodm` compiles one. The
// worlds are deterministic: running it again writes the same bytes.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#ifdef EODM_HAVE_OCTOMAP
#include <octomap/OcTree.h>

#include "peers/box_world_octree.hpp"
#endif
#include "lin_writer.hpp"
#include "octree.hpp"
#include "standard_environments.hpp"

int main(int argc, char** argv) {
  const bool scale = argc == 3 && std::strcmp(argv[2], "--scale") == 0;
  const bool bt = argc == 3 && std::strcmp(argv[2], "--bt") == 0;
  if (argc < 2 || argc > 3 || (argc == 3 && !scale && !bt)) {
    std::fprintf(stderr, "usage: %s OUT_DIR [--scale | --bt]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  std::vector<eodm::bench::Environment> envs = eodm::bench::standardEnvironments(2);
  for (auto& e : eodm::bench::standardEnvironments(3)) envs.push_back(std::move(e));
  if (scale)
    for (auto& e : eodm::bench::scaleSeries()) envs.push_back(std::move(e));
  for (const auto& e : envs) {
    const eodmc::NodeList nodes = e.nodes();
    const eodmc::LeafSet leaves = eodmc::buildOctree(nodes);
    const std::string path = dir + "/" + e.name + ".lin";
    std::ofstream out(path);
    out << "# " << e.name << ": " << e.description << " (bench/standard_environments.hpp)\n";
    eodmc::writeLin(leaves, nodes, out);
    out.close();
    if (!out) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      return 1;
    }
    std::printf("%s: %dD, %u^%d voxels, %zu boxes, %llu black leaves\n", path.c_str(), e.dimension, 1u << e.levels,
                e.dimension, e.boxes.size(), static_cast<unsigned long long>(leaves.blackCount));
    if (bt && e.dimension == 3) {
#ifdef EODM_HAVE_OCTOMAP
      const std::string btPath = dir + "/" + e.name + ".bt";
      if (!eodm::bench::buildBoxWorldOcTree(e.levels, e.boxes)->writeBinaryConst(btPath)) {
        std::fprintf(stderr, "cannot write %s\n", btPath.c_str());
        return 1;
      }
      std::printf("%s: the same world as an OctoMap tree\n", btPath.c_str());
#else
      std::fprintf(stderr, "%s.bt skipped: built without liboctomap\n", e.name.c_str());
#endif
    }
  }
  return 0;
}
