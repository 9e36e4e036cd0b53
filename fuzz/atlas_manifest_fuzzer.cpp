// libFuzzer target for the atlas manifest (docs/atlas.md, docs/fuzzing.md): the input is a
// manifest's bytes. Each is tried as it is and, when it is at least a header long, with its
// record-table and header checksums recomputed (random mutations almost always break one), so
// that the field and record checks are reached.
//
// Each version is validated in memory by the check Atlas::open runs
// (eodm::detail::checkAtlasManifest), on a buffer of exactly its size: eodm::Error is an
// accepted answer, a read outside the buffer or any other failure a finding. What it accepts
// must be what the atlas's lookups rely on (the file is the header and its records, every
// record in grid order inside the grid); it is then written as DIR/manifest.eodm-atlas beside
// the seed atlases' tiles (fuzz/make_corpus.sh puts them in fuzz/corpus/atlas_tiles/), opened
// with eodm::Atlas::open, which must accept it too, and asked every query at the corners, the
// centre and the faces of its extent, just outside, at NaN and infinite coordinates and at
// points drawn from the input (the signed distance, gradient and motions from there too). A
// tile the records do not name rightly makes that query throw eodm::Error (accepted); whatever
// the records say, no query may crash, and check() is Outside exactly where distance() is NaN.
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "atlas_manifest.hpp"
#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/crc32c.hpp"

#define FUZZ_TARGET "atlas_manifest_fuzzer"
#include "fuzz_check.hpp"

#ifndef EODM_FUZZ_ATLAS_TILES
#error "EODM_FUZZ_ATLAS_TILES must name the seed atlases' tiles (fuzz/CMakeLists.txt)"
#endif

namespace {

namespace fmt = eodm::format;
namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// splitmix64: the query points an input's bytes stand for.
struct Rng {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double unit() { return static_cast<double>(next() >> 11) * 0x1p-53; }  // [0, 1)
};

// An atlas directory for one accepted manifest, removed with the object (libFuzzer ends its
// runs without exit handlers): a scratch folder whose tiles/ is a link to the seed atlases'
// tiles (their names are content hashes, so one folder holds them all).
class ScratchAtlas {
 public:
  ScratchAtlas() {
    char tmpl[] = "/tmp/eodm_atlas_fuzz_XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) std::abort();
    dir_ = tmpl;
    static const bool haveTiles = [] {
      std::error_code e;
      const bool there = fs::is_directory(EODM_FUZZ_ATLAS_TILES, e);
      if (!there)
        std::fprintf(stderr, "atlas_manifest_fuzzer: no tiles in %s (run fuzz/make_corpus.sh): every tile is missing\n",
                     EODM_FUZZ_ATLAS_TILES);
      return there;
    }();
    std::error_code e;
    if (haveTiles) fs::create_directory_symlink(EODM_FUZZ_ATLAS_TILES, dir_ + "/" + fmt::kTilesDirectory, e);
  }
  ~ScratchAtlas() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);  // the link, not what it names
  }
  ScratchAtlas(const ScratchAtlas&) = delete;
  ScratchAtlas& operator=(const ScratchAtlas&) = delete;

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

// A buffer of exactly `size` bytes (so ASan sees any read past its end), 8-byte aligned as a
// mapping is.
std::unique_ptr<unsigned char[]> copyOf(const unsigned char* data, size_t size) {
  std::unique_ptr<unsigned char[]> b(new unsigned char[size == 0 ? 1 : size]);
  if (size > 0) std::memcpy(b.get(), data, size);
  FUZZ_CHECK(reinterpret_cast<uintptr_t>(b.get()) % 8 == 0, "the fuzzer's buffer is not 8-byte aligned");
  return b;
}

// The record table's checksum over the records the header counts (as far as the buffer goes),
// then the header's.
void fixChecksums(unsigned char* b, size_t size) {
  fmt::AtlasHeader h;
  std::memcpy(&h, b, sizeof h);
  const uint64_t records = uint64_t{h.tileCount} * sizeof(fmt::TileRecord);
  if (h.headerSize <= size && records <= size - h.headerSize) h.recordsCrc = eodm::crc32c::compute(b + h.headerSize, records);
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  std::memcpy(b, &h, sizeof h);
}

// What the validation promises the lookups: the header's grid, and each record in its place.
void checkAccepted(const unsigned char* b, size_t size) {
  const auto& h = *reinterpret_cast<const fmt::AtlasHeader*>(b);
  FUZZ_CHECK(h.dimension == 2 || h.dimension == 3, "dimension 2 or 3");
  FUZZ_CHECK(h.levels >= 1 && h.levels <= 16 && h.tileLevels <= h.levels, "levels within 1..16, tiles within the world");
  FUZZ_CHECK(h.fileSize == size && size == h.headerSize + uint64_t{h.tileCount} * sizeof(fmt::TileRecord),
             "the file is the header and its records");
  FUZZ_CHECK(h.voxelSize > 0 && std::isfinite(h.voxelSize), "a voxel size");
  uint64_t cells = 1;
  for (int a = 0; a < h.dimension; ++a) {
    FUZZ_CHECK(h.extentLo[a] < h.extentHi[a] && h.extentHi[a] <= (uint32_t{1} << h.levels), "the extent is in the world");
    FUZZ_CHECK(h.tileDims[a] >= 1 && (uint64_t{h.tileLo[a]} + h.tileDims[a]) << h.tileLevels >= h.extentHi[a],
               "the grid covers the extent");
    cells *= h.tileDims[a];
  }
  FUZZ_CHECK(cells == h.tileCount, "one record per cell");
  const auto* r = reinterpret_cast<const fmt::TileRecord*>(b + h.headerSize);
  for (uint32_t i = 0; i < h.tileCount; ++i)
    for (int a = 0; a < h.dimension; ++a)
      FUZZ_CHECK(r[i].index[a] >= h.tileLo[a] && r[i].index[a] - h.tileLo[a] < h.tileDims[a], "a record inside the grid");
}

using Point = std::array<double, 3>;

std::vector<Point> queryPoints(const eodm::Atlas& atlas, uint64_t seed) {
  const int d = atlas.dimension();
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  atlas.extent(lo, hi);
  const double s = atlas.voxelSize();
  std::vector<Point> pts;
  auto at = [&](double fx, double fy, double fz) {  // fractions of the extent
    const double f[3] = {fx, fy, fz};
    Point p{0, 0, 0};
    for (int a = 0; a < d; ++a) p[a] = lo[a] + (hi[a] - lo[a]) * f[a];
    pts.push_back(p);
  };
  for (int corner = 0; corner < (1 << d); ++corner) at(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
  at(0.5, 0.5, 0.5);
  for (int a = 0; a < d; ++a)
    for (double f : {0.0, 1.0}) {
      double g[3] = {0.5, 0.5, 0.5};
      g[a] = f;
      at(g[0], g[1], g[2]);
      Point p = pts.back();
      p[a] += f == 0 ? -s / 2 : s / 2;  // half a voxel outside
      pts.push_back(p);
      p[a] = std::nextafter(pts[pts.size() - 2][a], f == 0 ? -kInf : kInf);  // one ulp outside
      pts.push_back(p);
    }
  for (double bad : {kNaN, kInf, -kInf, 1e300}) {
    Point p = pts[0];
    p[0] = bad;
    pts.push_back(p);
  }
  Rng rng{seed};
  for (int k = 0; k < 16; ++k) {  // uniform over the extent grown by a tenth, and on the half-voxel grid
    Point p{0, 0, 0};
    for (int a = 0; a < d; ++a) {
      const double w = hi[a] - lo[a];
      p[a] = k % 2 ? lo[a] - w / 10 + rng.unit() * w * 1.2 : lo[a] + std::floor(rng.unit() * 2 * w / s) * s / 2;
    }
    pts.push_back(p);
  }
  return pts;
}

template <class Query>
void tryQuery(Query query) {
  try {
    query();
  } catch (const eodm::Error&) {  // a tile missing, or not the one its record names
  }
}

void openAndQuery(const unsigned char* b, size_t size, uint64_t seed) {
  const ScratchAtlas scratch;
  const std::string path = scratch.dir() + "/" + fmt::kManifestName;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  FUZZ_CHECK(fd >= 0 && ::write(fd, b, size) == static_cast<ssize_t>(size) && ::close(fd) == 0, "the scratch manifest is written");
  eodm::AtlasOptions options;
  options.checkTileHashes = seed & 1;
  std::unique_ptr<eodm::Atlas> atlas;
  try {
    atlas = std::make_unique<eodm::Atlas>(eodm::Atlas::open(scratch.dir(), options));
  } catch (const eodm::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    FUZZ_CHECK(false, "Atlas::open accepts what checkAtlasManifest accepts");
  }
  const double s = atlas->voxelSize();
  for (const Point& p : queryPoints(*atlas, seed)) {
    for (eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
      double dist = kNaN;
      bool known = false;
      tryQuery([&] {
        dist = atlas->distance(p.data(), metric);
        known = true;
      });
      for (double r : {0.0, 0.5 * s, 2.0 * s, 1e9 * s, kInf})
        tryQuery([&] {
          const eodm::Status st = atlas->check(p.data(), r, metric);
          if (known) FUZZ_CHECK((st == eodm::Status::Outside) == std::isnan(dist), "check is Outside exactly where distance is NaN");
          const bool hit = atlas->collides(p.data(), r, metric);
          FUZZ_CHECK(hit == (st != eodm::Status::Free), "collides is check's answer");
        });
      tryQuery([&] {
        const eodm::Hit h = atlas->closest(p.data(), metric);
        if (known) FUZZ_CHECK(std::isnan(h.distance) == std::isnan(dist), "closest is NaN exactly where distance is");
        FUZZ_CHECK(std::isnan(h.distance) || h.depth <= atlas->levels(), "closest's node is within the levels");
      });
      tryQuery([&] {
        const double sd = atlas->signedDistance(p.data(), metric);
        if (known) FUZZ_CHECK(std::isnan(sd) == std::isnan(dist), "signedDistance is NaN exactly where distance is");
        double g[3] = {0, 0, 0};
        if (!atlas->gradient(p.data(), metric, g)) FUZZ_CHECK(g[0] == 0 && g[1] == 0 && g[2] == 0, "no gradient: zeros");
      });
      for (double r : {0.0, 0.5 * s, kInf})
        tryQuery([&] {
          const double to[3] = {p[0] + 3 * s, p[1] - 2 * s, p[2] + s};
          const eodm::Motion mo = atlas->firstContact(p.data(), to, r, metric);
          FUZZ_CHECK(mo.status == eodm::Status::Free ? std::isnan(mo.t) : (mo.t >= 0 && mo.t <= 1), "a motion's t is in [0, 1]");
          atlas->collides(p.data(), to, r, metric);
        });
    }
  }
}

void validate(const unsigned char* data, size_t size, uint64_t seed) {
  const std::unique_ptr<unsigned char[]> b = copyOf(data, size);
  try {
    eodm::detail::checkAtlasManifest(b.get(), size, "fuzz");
  } catch (const eodm::Error&) {
    return;
  }
  checkAccepted(b.get(), size);
  openAndQuery(b.get(), size, seed);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const uint64_t seed = eodm::crc32c::compute(data, size);
  validate(data, size, seed);
  if (size >= sizeof(fmt::AtlasHeader)) {
    std::vector<unsigned char> fixed(data, data + size);
    fixChecksums(fixed.data(), size);
    if (std::memcmp(fixed.data(), data, size) != 0) validate(fixed.data(), size, seed);
  }
  return 0;
}
