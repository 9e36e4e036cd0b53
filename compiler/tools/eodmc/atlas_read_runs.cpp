// eodmc atlas info and query: an atlas's manifest printed, and sphere queries answered from it.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "atlas_directory.hpp"
#include "atlas_runs.hpp"
#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/content_hash.hpp"
#include "number_text.hpp"
#include "sphere_query.hpp"

namespace eodmc::cli {

namespace fmt = eodm::format;

int runAtlasInfo(const std::string& dir, bool json) {
  const eodm::Atlas atlas = eodm::Atlas::open(dir);
  const fmt::AtlasHeader& h = atlas.header();
  const int d = h.dimension;
  auto vec = [d](const auto* v) {
    std::string s;
    for (int a = 0; a < d; ++a) s += (a ? ", " : "") + shortest(static_cast<double>(v[a]));
    return s;
  };
  std::string kept;  // the generations gc would know of
  for (const uint64_t g : storedGenerations(dir)) kept += (kept.empty() ? "" : ", ") + std::to_string(g);
  if (json) {
    std::printf("{\"version\": \"%u.%u\", \"dimension\": %d, \"levels\": %u, \"origin\": [%s], \"voxelSize\": %s,\n",
                h.versionMajor, h.versionMinor, d, h.levels, vec(h.origin).c_str(), shortest(h.voxelSize).c_str());
    std::printf(" \"extentLo\": [%s], \"extentHi\": [%s], \"tileLevels\": %u, \"halo\": %u, \"tileLo\": [%s], "
                "\"tileDims\": [%s], \"generation\": %llu, \"generations\": [%s],\n \"tiles\": [",
                vec(h.extentLo).c_str(), vec(h.extentHi).c_str(), h.tileLevels, h.halo, vec(h.tileLo).c_str(),
                vec(h.tileDims).c_str(), static_cast<unsigned long long>(h.generation), kept.c_str());
    for (size_t i = 0; i < atlas.tileCount(); ++i) {
      const fmt::TileRecord& t = atlas.tile(i);
      std::printf("%s\n  {\"index\": [%s], \"file\": \"tiles/%s.eodm\", \"bytes\": %llu", i ? "," : "", vec(t.index).c_str(),
                  fmt::toHex({t.hashLo, t.hashHi}).c_str(), static_cast<unsigned long long>(t.byteSize));
      if (t.flags & fmt::kTileHasObstacles) std::printf(", \"ownLo\": [%s], \"ownHi\": [%s]", vec(t.ownLo).c_str(), vec(t.ownHi).c_str());
      std::printf("}");
    }
    std::printf("]}\n");
    return 0;
  }
  std::printf("atlas %s (manifest version %u.%u, generation %llu)\n", dir.c_str(), h.versionMajor, h.versionMinor,
              static_cast<unsigned long long>(h.generation));
  std::printf("  generations     %s kept in %s/generations\n", kept.empty() ? "none" : kept.c_str(), dir.c_str());
  std::printf("  dimension       %d\n  levels          %u\n", d, h.levels);
  std::printf("  origin          %s\n  voxel size      %s\n", vec(h.origin).c_str(), shortest(h.voxelSize).c_str());
  std::printf("  extent          [%s] .. [%s] voxels\n", vec(h.extentLo).c_str(), vec(h.extentHi).c_str());
  std::printf("  tiles           %u of %s voxels (grid %s from %s), halo %u voxels\n", h.tileCount,
              shortest(std::ldexp(1.0, h.tileLevels)).c_str(), gridText(h.tileDims, d).c_str(), gridText(h.tileLo, d).c_str(), h.halo);
  std::printf("  %-12s %-43s %12s  %s\n", "tile", "file", "bytes", "own obstacles (voxels)");
  for (size_t i = 0; i < atlas.tileCount(); ++i) {
    const fmt::TileRecord& t = atlas.tile(i);
    const std::string own = t.flags & fmt::kTileHasObstacles ? "[" + vec(t.ownLo) + "] .. [" + vec(t.ownHi) + "]" : "none";
    std::printf("  %-12s tiles/%s.eodm %12llu  %s\n", gridText(t.index, d).c_str(), fmt::toHex({t.hashLo, t.hashHi}).c_str(),
                static_cast<unsigned long long>(t.byteSize), own.c_str());
  }
  return 0;
}

// eodmc atlas query: the rows of eodmc query DIR --in (sphere_query.cpp).
int runAtlasQuery(const AtlasQueryArgs& o) {
  SphereQueryArgs spheres;
  spheres.in = o.in, spheres.out = o.out, spheres.closest = o.closest;
  spheres.metric = o.metric == "euclidean" ? eodm::Metric::Euclidean : eodm::Metric::L1;
  return runSphereQuery(eodm::Atlas::open(o.dir), spheres);
}

}  // namespace eodmc::cli
