// Build cost against world size: proof that it follows the leaves, not the volume.
//
//   build/bench/eodm_build_scaling CONFIG     (one configuration per process, so that the peak
//                                              resident memory reported is that build's own)
// CONFIGs:
//   256-500     256^3, 500 boxes, sides 2-16
//   1024-4000   1024^3, 4000 boxes, sides 2-32
//   4096-20     4096^3, 20 boxes, sides 8-200
//   65536-20    65536^3, the same 20 boxes with every coordinate times 16
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "eodm_builder.hpp"
#include "random_box_world.hpp"

int main(int argc, char** argv) {
  struct Config {
    const char* name;
    int levels, boxes;
    uint32_t minSide, maxSide, scale;
  };
  const Config configs[] = {{"256-500", 8, 500, 2, 16, 1},
                            {"1024-4000", 10, 4000, 2, 32, 1},
                            {"4096-20", 12, 20, 8, 200, 1},
                            {"65536-20", 16, 20, 8, 200, 16}};
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s 256-500|1024-4000|4096-20|65536-20\n", argv[0]);
    return 2;
  }
  for (const Config& c : configs) {
    if (std::strcmp(argv[1], c.name) != 0) continue;
    const auto world = eodm::bench::randomBoxWorld(3, c.levels, c.boxes, c.minSide, c.maxSide, 1, c.scale);
    const auto t0 = std::chrono::steady_clock::now();
    eodmc::BuildStats stats;
    const eodmc::CompiledMap image = eodmc::buildEodm(world.nodes, &stats);
    const eodmc::AlignedBytes bytes = eodmc::serialize(image);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double dense = std::ldexp(2.0, 3 * c.levels);  // uint16 per voxel
    std::printf("%s: %zu input nodes, %llu leaves (%llu white), %zu nodes (%llu bricks), %llu obstacle boxes\n", c.name,
                world.nodes.nodes.size(), (unsigned long long)image.leafCount, (unsigned long long)image.whiteCount(),
                image.nodes.size(), (unsigned long long)stats.bricks, (unsigned long long)stats.obstacleBoxes);
    std::printf("  build %.2f s (octree %.2f, merge %.2f, leaves %.2f), peak RSS %.0f MiB\n", seconds,
                stats.octreeSeconds, stats.mergeSeconds, stats.facesSeconds, ru.ru_maxrss / 1024.0);
    std::printf("  file %.2f MiB = %.4f%% of a dense uint16 map (%.0f MiB)\n", bytes.size() / 1048576.0,
                100.0 * bytes.size() / dense, dense / 1048576.0);
    return 0;
  }
  std::fprintf(stderr, "unknown configuration %s\n", argv[1]);
  return 2;
}
