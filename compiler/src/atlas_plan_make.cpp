// Making an atlas plan from point clouds, streamed (docs/atlas.md, "Planned builds"):
//   1. the points' bounds: a pass holding nothing but the box;
//   2. with --min-points above 1 only, the occupied voxels' bounds: the points sorted into
//      provisional buckets of one tile's edge on disk, each bucket's voxels then counted alone
//      (a bucket holds every point of its voxels, so the counts are the cloud's);
//   3. the frame the crop makes (cloud_voxels.hpp: what eodmc build reads the cloud into), the
//      tile grid on it, and the points sorted into the tiles whose reach holds their voxel.
// Memory: the bucket buffers (at most an eighth of --max-memory, at most 64 MiB) and, in step 2,
// one bucket's voxels; never the cloud or the world's nodes.
#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <optional>
#include <unordered_map>

#include "atlas_directory.hpp"
#include "atlas_plan.hpp"
#include "cloud_voxels.hpp"
#include "eodmc/atlas_builder.hpp"
#include "eodmc/input_error.hpp"
#include "input_checks.hpp"
#include "memory_budget.hpp"
#include "option_table.hpp"
#include "pcd_reader.hpp"
#include "point_cloud_input.hpp"
#include "tile_buckets.hpp"

namespace eodmc {

namespace {

constexpr uint64_t kMostBuffered = uint64_t{64} << 20;

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Every kept point's voxel (inside --bbox when one is given), source after source.
template <class Visit>
void forEachVoxel(const std::vector<std::string>& sources, double r, const std::optional<VoxelBox>& box, uint64_t maxMemory,
                  Visit&& visit) {
  for (const std::string& path : sources) {
    PcdReader reader(path, maxMemory);
    reader.read([&](const PcdPoint* points, size_t n) {
      for (size_t i = 0; i < n; ++i) {
        const Voxel v = pointVoxel(reader, points[i], r);
        if (!box || box->holds(v)) visit(v);
      }
    });
  }
}

struct Bounds {
  Voxel lo{}, hi{};  // inclusive
  uint64_t kept = 0, all = 0;
  void add(const Voxel& v) {
    for (int a = 0; a < 3; ++a) lo[a] = kept ? std::min(lo[a], v[a]) : v[a], hi[a] = kept ? std::max(hi[a], v[a]) : v[a];
    ++kept;
  }
};

void putLittle(unsigned char* out, uint64_t v, int bytes) {
  for (int b = 0; b < bytes; ++b) out[b] = static_cast<unsigned char>(v >> (8 * b));
}
uint64_t getLittle(const unsigned char* in, int bytes) {
  uint64_t v = 0;
  for (int b = 0; b < bytes; ++b) v |= uint64_t{in[b]} << (8 * b);
  return v;
}

// Step 2: the occupied voxels' bounds, and the fullest voxel's count, from provisional buckets
// of 2^k voxels a side under `scratch` (removed after).
struct Occupied {
  std::optional<Bounds> box;
  uint32_t fullest = 0;
};
Occupied occupiedBounds(const std::vector<std::string>& sources, double r, const Bounds& all, uint32_t minPoints, int k,
                        const std::string& scratch, uint64_t bufferBytes, uint64_t maxMemory) {
  uint64_t n[3];
  for (int a = 0; a < 3; ++a)
    if (all.hi[a] - all.lo[a] >= (int64_t{1} << 32))
      throw InputError(sources[0] + ": the points span 2^32 voxels or more along " + std::string(1, "xyz"[a]) +
                       ": give --bbox to cut a part, or a coarser --resolution");
  // Buckets numbered in 64 bits: larger ones where tiny tiles would number past them (at 2^16
  // voxels a side there are at most 2^48).
  for (;; ++k) {
    for (int a = 0; a < 3; ++a) n[a] = (static_cast<uint64_t>(all.hi[a] - all.lo[a]) >> k) + 1;
    if (k == 16 || double(n[0]) * double(n[1]) * double(n[2]) < 0x1p62) break;
  }
  if (::mkdir(scratch.c_str(), 0755) != 0) throw std::runtime_error(scratch + ": cannot create: " + std::strerror(errno));
  BucketWriter writer(scratch, 12, bufferBytes);
  forEachVoxel(sources, r, std::nullopt, maxMemory, [&](const Voxel& v) {
    unsigned char record[12];
    uint64_t bucket = 0;
    for (int a = 2; a >= 0; --a) {
      const uint64_t o = static_cast<uint64_t>(v[a] - all.lo[a]);
      putLittle(record + 4 * a, o, 4);
      bucket = bucket * n[a] + (o >> k);
    }
    writer.add(bucket, record);
  });
  writer.flush();
  Occupied out;
  const uint64_t voxelLimit = maxMemory ? maxMemory / kBytesPerCloudVoxel : UINT64_MAX;
  std::unordered_map<uint64_t, uint32_t> counts;
  for (const auto& [bucket, bytes] : writer.bytes()) {
    counts.clear();
    const std::string path = bucketPath(scratch, bucket);
    readBucket(path, 12, bytes, [&](const unsigned char* record, uint64_t) {
      uint64_t key = 0;
      for (int a = 0; a < 3; ++a) key |= (getLittle(record + 4 * a, 4) & ((uint64_t{1} << k) - 1)) << (16 * a);
      uint32_t& c = counts[key];
      if (c < UINT32_MAX) ++c;
      if (counts.size() > voxelLimit)
        throw InputError(sources[0] + ": a tile's part of the cloud fills more than " + std::to_string(voxelLimit) +
                         " voxels, which at ~" + std::to_string(kBytesPerCloudVoxel) +
                         " bytes each need more than --max-memory " + formatBytes(maxMemory) +
                         "; choose a smaller --tile-size or a larger --max-memory");
    });
    uint64_t rest = bucket, base[3];
    for (int a = 0; a < 3; ++a) base[a] = (rest % n[a]) << k, rest /= n[a];
    for (const auto& [key, c] : counts) {
      out.fullest = std::max(out.fullest, c);
      if (c < minPoints) continue;
      Voxel v;
      for (int a = 0; a < 3; ++a) v[a] = all.lo[a] + static_cast<int64_t>(base[a] + ((key >> (16 * a)) & 0xffff));
      if (!out.box) out.box = Bounds{};
      out.box->add(v);
    }
    ::unlink(path.c_str());
  }
  ::rmdir(scratch.c_str());
  return out;
}

// Step 3: the points into the tiles whose reach holds them.
std::map<uint64_t, uint64_t> bucketPoints(const std::vector<std::string>& sources, double r,
                                          const std::optional<VoxelBox>& box, const VoxelBox& crop, const TileGrid& g,
                                          const std::string& dir, uint64_t bufferBytes, uint64_t maxMemory,
                                          uint64_t& points) {
  BucketWriter writer(dir, kBucketRecordBytes, bufferBytes);
  forEachVoxel(sources, r, box, maxMemory, [&](const Voxel& v) {
    // A voxel outside the crop holds fewer than --min-points points: it is no obstacle.
    if (!crop.holds(v)) return;
    uint32_t f[3];
    unsigned char record[kBucketRecordBytes];
    for (int a = 0; a < 3; ++a) {
      f[a] = static_cast<uint32_t>(v[a] - crop.lo[a]);
      putLittle(record + 2 * a, f[a], 2);
    }
    forEachTileReaching(g, f, [&](uint64_t tile) {
      writer.add(tile, record);
      ++points;
    });
  });
  writer.flush();
  return writer.bytes();
}

void syncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) ::fsync(fd), ::close(fd);
}

}  // namespace

AtlasPlan makeAtlasPlan(const std::vector<std::string>& sources, const std::string& dir, const AtlasPlanOptions& options) {
  const CompileOptions& input = options.input;
  for (const std::string& s : sources) {
    if (s.size() < 4 || s.compare(s.size() - 4, 4, ".pcd") != 0)
      throw OptionError(s + ": an atlas plan is made of point clouds (.pcd); build other maps with eodmc atlas build");
    if (s.find('\n') != std::string::npos) throw OptionError("a source's name holds a newline, which plan.txt cannot list");
    checkPointCloudOptions(input, s);
    if (input.pointCloud.freeSpace == FreeSpace::Rays)
      throw OptionError(s + ": --free-space rays is not planned: a ray crosses tiles and unknown space fills the "
                            "whole world, so its tiles cannot be cut from buckets of points; build it with eodmc "
                            "build, or without --free-space rays");
  }
  const double r = *input.resolution;
  const double zero[3] = {0, 0, 0};
  checkWorldUnits(sources[0] + " (--resolution)", r, zero, 3);
  tileLevelsFor(options.tileSize, r, 16);  // refused before the clouds are read, not after
  haloVoxelsFor(options.halo, r, 16);
  const uint32_t minPoints = input.pointCloud.minPoints.value_or(1);
  if (minPoints == 0) throw OptionError(sources[0] + ": --min-points must be at least 1");
  const std::optional<VoxelBox> box =
      input.occupancy.bbox ? std::optional<VoxelBox>(bboxVoxels(sources[0], *input.occupancy.bbox, r)) : std::nullopt;
  struct stat st {};
  if (::lstat(dir.c_str(), &st) == 0)
    throw std::runtime_error(dir + ": exists; a plan is written once, into a new directory: remove it or choose another");

  AtlasPlan plan;
  for (const std::string& s : sources) {
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(s, ec);
    plan.sources.push_back(planSourceOf(ec ? s : abs.lexically_normal().string()));
  }
  plan.minPoints = minPoints;
  // An eighth: a buffer's vector may hold twice what it was given.
  const uint64_t bufferBytes =
      std::max<uint64_t>(256 << 10, std::min(kMostBuffered, options.maxMemory ? options.maxMemory / 8 : kMostBuffered));

  // Step 1.
  Bounds all;
  uint64_t outside = 0;
  forEachVoxel(sources, r, std::nullopt, options.maxMemory, [&](const Voxel& v) {
    if (box && !box->holds(v)) ++outside;
    else all.add(v);
  });
  const std::string names = joined(sources);
  if (all.kept == 0) {
    if (box) throw InputError(names + ": --bbox holds none of the cloud's " + std::to_string(outside) + " points");
    throw InputError(names + ": no point has finite coordinates (all are NaN: points without a return)");
  }

  std::string tmp = dir + ".tmp.XXXXXX";
  if (::mkdtemp(tmp.data()) == nullptr) throw std::runtime_error(dir + ": cannot create the plan beside it: " + std::strerror(errno));
  try {
    VoxelBox crop;
    if (box) {
      crop = *box;
    } else {
      Bounds occupied = all;
      if (minPoints > 1) {
        const int k = tileLevelsFor(options.tileSize, r, 16);
        const Occupied o = occupiedBounds(sources, r, all, minPoints, k, tmp + "/provisional", bufferBytes, options.maxMemory);
        if (!o.box)
          throw InputError(names + ": no voxel holds --min-points " + std::to_string(minPoints) + " points (the fullest holds " +
                           std::to_string(o.fullest) + "): nothing to crop to (give --bbox to choose the region)");
        occupied = *o.box;
      }
      crop = cropAround(names, occupied.lo, occupied.hi, input.occupancy.margin.value_or(kDefaultMargin), std::nullopt);
    }
    plan.frame = cloudFrame(names, crop, r, false);
    plan.tileLevels = tileLevelsFor(options.tileSize, r, plan.frame.levels);
    plan.halo = haloVoxelsFor(options.halo, r, plan.frame.levels);
    plan.grid = tileGridOf(plan.frame, plan.tileLevels, plan.halo);

    // Step 3.
    plan.dir = tmp;
    for (const char* sub : {"/buckets", "/tiles", "/records"})
      if (::mkdir((tmp + sub).c_str(), 0755) != 0)
        throw std::runtime_error(tmp + sub + ": cannot create: " + std::strerror(errno));
    plan.buckets = bucketPoints(sources, r, box, crop, plan.grid, plan.bucketDir(), bufferBytes, options.maxMemory, plan.points);
    syncPath(plan.bucketDir());
    writePlanFile(plan);
    syncPath(tmp);
    if (::rename(tmp.c_str(), dir.c_str()) != 0)
      throw std::runtime_error(dir + ": cannot rename the plan into place: " + std::strerror(errno));
    const size_t slash = dir.rfind('/');
    syncPath(slash == std::string::npos ? "." : slash == 0 ? "/" : dir.substr(0, slash));
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove_all(tmp, ignored);
    throw;
  }
  plan.dir = dir;
  return plan;
}

}  // namespace eodmc
