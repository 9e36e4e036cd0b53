// eodmc atlas diff, pull and gc: what one atlas lacks of another, copying a generation over, and
// removing what no kept generation names (eodmc/atlas_sync.hpp).
#include <cstdio>
#include <string>

#include "atlas_runs.hpp"
#include "eodm/content_hash.hpp"
#include "eodmc/atlas_sync.hpp"

namespace eodmc::cli {

namespace {

namespace fmt = eodm::format;

unsigned long long ull(uint64_t v) { return static_cast<unsigned long long>(v); }

std::string generationText(uint64_t g) { return g == 0 ? "no atlas" : "generation " + std::to_string(g); }

}  // namespace

int runAtlasDiff(const std::string& a, const std::string& b, bool json) {
  const AtlasDiff diff = diffAtlases(a, b);
  const int d = diff.dimension;
  if (json) {
    std::printf("{\"from\": %llu, \"to\": %llu, \"same\": %s, \"tiles\": %zu, \"removedTiles\": %zu, \"shipFiles\": %zu, \"shipBytes\": %llu, "
                "\"manifestBytes\": %llu,\n \"changed\": [",
                ull(diff.fromGeneration), ull(diff.toGeneration), diff.same ? "true" : "false", diff.tileCount, diff.removedTiles, diff.shipFiles,
                ull(diff.shipBytes), ull(diff.manifestBytes));
    for (size_t i = 0; i < diff.changed.size(); ++i) {
      const AtlasTileChange& c = diff.changed[i];
      std::printf("%s\n  {\"index\": [%s], \"file\": \"tiles/%s.eodm\", \"bytes\": %llu, \"ship\": %s", i ? "," : "",
                  gridText(c.index, d).c_str(), fmt::toHex(c.to).c_str(), ull(c.bytes), c.ship ? "true" : "false");
      if (!c.added) std::printf(", \"was\": \"tiles/%s.eodm\"", fmt::toHex(c.from).c_str());
      std::printf("}");
    }
    std::printf("]}\n");
    return 0;
  }
  std::printf("atlas diff %s (%s) -> %s (generation %llu): %zu of %zu tiles changed\n", a.c_str(),
              generationText(diff.fromGeneration).c_str(), b.c_str(), ull(diff.toGeneration), diff.changed.size(), diff.tileCount);
  for (const AtlasTileChange& c : diff.changed)
    std::printf("  %-12s tiles/%s.eodm %12llu  %s\n", gridText(c.index, d).c_str(), fmt::toHex(c.to).c_str(), ull(c.bytes),
                c.added ? (c.ship ? "new, ships" : "new, present") : (c.ship ? "ships" : "present"));
  if (diff.removedTiles) std::printf("  %zu tiles of %s are not in %s's grid\n", diff.removedTiles, a.c_str(), b.c_str());
  if (diff.same && diff.shipFiles == 0) std::printf("  to ship         nothing: %s already is that generation\n", a.c_str());
  else
    std::printf("  to ship         %zu files, %llu bytes, then the manifest (%llu bytes)\n", diff.shipFiles, ull(diff.shipBytes),
                ull(diff.manifestBytes));
  return 0;
}

int runAtlasPull(const std::string& src, const std::string& dst, bool quiet) {
  const AtlasPullResult r = pullAtlas(src, dst);
  if (quiet) return 0;
  if (!r.published) {
    std::printf("atlas %s already is %s's generation %llu\n", dst.c_str(), src.c_str(), ull(r.generation));
    return 0;
  }
  std::printf("pulled %s into %s: %s -> generation %llu\n", src.c_str(), dst.c_str(), generationText(r.previousGeneration).c_str(),
              ull(r.generation));
  std::printf("  copied          %zu files, %llu bytes, then the manifest\n", r.copiedFiles, ull(r.copiedBytes));
  return 0;
}

int runAtlasGc(const std::string& dir, size_t keep, bool quiet) {
  const AtlasGcResult r = collectAtlas(dir, keep);
  if (quiet) return 0;
  std::string kept;
  for (const uint64_t g : r.kept) kept += (kept.empty() ? "" : ", ") + std::to_string(g);
  std::printf("atlas gc %s: kept generation%s %s\n", dir.c_str(), r.kept.size() > 1 ? "s" : "", kept.c_str());
  std::printf("  removed         %zu generations, %zu tiles, %llu bytes", r.removedGenerations.size(), r.removedTiles,
              ull(r.removedBytes));
  if (r.removedDebris) std::printf(", %zu left by interrupted writers", r.removedDebris);
  std::printf("\n");
  return 0;
}

}  // namespace eodmc::cli
