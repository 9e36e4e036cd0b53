#include "point_cloud_input.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "eodmc/input_error.hpp"
#include "input_checks.hpp"
#include "memory_budget.hpp"
#include "option_table.hpp"
#include "cloud_voxels.hpp"
#include "pcd_reader.hpp"
#include "reader_messages.hpp"
#include "voxel_rays.hpp"

namespace eodmc {

namespace {

// A voxel is kept as its offset from the first point's voxel, 21 bits per axis: a cloud reaching
// 2^20 voxels from its first point cannot fit the 2^16 a map holds, whatever --min-points drops.
constexpr int kOffsetBits = 21;
constexpr int64_t kReach = int64_t{1} << (kOffsetBits - 1);
constexpr uint64_t kOffsetMask = (uint64_t{1} << kOffsetBits) - 1;
// Coordinates beyond 2^40 voxels of 0 leave no world (eodm/world_units.hpp).
constexpr double kFarthest = 0x1p40;

[[noreturn]] void fail(const std::string& where, const std::string& why) { failAt(where, why); }
std::string number(double v) { return shortestText(v); }

uint64_t pack(const Voxel& v, const Voxel& ref) {
  uint64_t code = 0;
  for (int a = 0; a < 3; ++a) code |= static_cast<uint64_t>(v[a] - ref[a] + kReach) << (kOffsetBits * a);
  return code;
}

Voxel unpack(uint64_t code, const Voxel& ref) {
  Voxel v;
  for (int a = 0; a < 3; ++a) v[a] = static_cast<int64_t>((code >> (kOffsetBits * a)) & kOffsetMask) - kReach + ref[a];
  return v;
}

// What the cloud's points made, before the map's world is chosen.
struct Binned {
  std::unordered_map<uint64_t, uint32_t> counts;  // voxel (pack) -> points in it
  Voxel ref{};
  uint64_t kept = 0, outsideBox = 0;
  PcdCounts file;
};

Binned binPoints(PcdReader& reader, const std::string& path, double r, const std::optional<VoxelBox>& box,
                 uint64_t maxMemory) {
  Binned b;
  bool haveRef = false;
  if (box) b.ref = box->lo, haveRef = true;
  const uint64_t voxelLimit = maxMemory ? maxMemory / kBytesPerCloudVoxel : UINT64_MAX;
  b.file = reader.read([&](const PcdPoint* points, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      const Voxel v = pointVoxel(reader, points[i], r);
      if (box && !box->holds(v)) {
        ++b.outsideBox;
        continue;
      }
      if (!haveRef) b.ref = v, haveRef = true;
      for (int a = 0; a < 3; ++a)
        if (v[a] - b.ref[a] <= -kReach || v[a] - b.ref[a] >= kReach)
          fail(reader.where(points[i].at),
               std::string("the cloud reaches 2^20 voxels or more from its first point along ") + "xyz"[a] +
                   ", where a map holds 65536 a side: give --bbox to cut a part, or a coarser --resolution");
      uint32_t& count = b.counts[pack(v, b.ref)];
      if (count < UINT32_MAX) ++count;
      ++b.kept;
    }
    if (b.counts.size() > voxelLimit)
      fail(path, "the cloud fills more than " + std::to_string(voxelLimit) + " voxels, which at ~" +
                     std::to_string(kBytesPerCloudVoxel) + " bytes each need more than --max-memory " +
                     formatBytes(maxMemory) + "; give --bbox, a coarser --resolution or a larger --max-memory");
  });
  return b;
}

// Appends, in code order, the largest aligned blocks of the cube of 2^levels voxels that hold none
// of `free` (sorted Morton codes), clipped to the box [0, clipHi) when given: the unknown space
// of a cloud whose unknown space is occupied.
void appendComplement(NodeList& list, const std::vector<uint64_t>& free, const uint32_t* clipHi, uint64_t nodeLimit,
                      const std::string& path, uint64_t maxMemory) {
  const int levels = list.levels;
  auto block = [&](auto&& self, uint64_t code, int h) -> void {
    if (clipHi) {
      uint32_t lo[3];
      eodm::morton::decode<3>(code, lo);
      const uint64_t edge = uint64_t{1} << h;
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        if (lo[a] >= clipHi[a]) return;
        inside &= lo[a] + edge <= clipHi[a];
      }
      if (!inside) {  // h > 0: a voxel that meets the box lies in it
        for (uint64_t i = 0; i < 8; ++i) self(self, code + i * (uint64_t{1} << (3 * (h - 1))), h - 1);
        return;
      }
    }
    if (list.nodes.size() >= nodeLimit)
      fail(path, "the unknown space makes more than " + std::to_string(nodeLimit) + " black nodes, which at ~1 KiB "
                 "each need more than --max-memory " + formatBytes(maxMemory) + "; crop it with --bbox or raise "
                 "--max-memory");
    list.nodes.push_back({code, levels - h});
  };
  auto range = [&](uint64_t from, uint64_t to) {
    while (from < to) {
      int h = 0;
      while (h < levels && from % (uint64_t{1} << (3 * (h + 1))) == 0 && from + (uint64_t{1} << (3 * (h + 1))) <= to) ++h;
      block(block, from, h);
      from += uint64_t{1} << (3 * h);
    }
  };
  uint64_t at = 0;
  for (const uint64_t code : free) {
    range(at, code);
    at = code + 1;
  }
  range(at, uint64_t{1} << (3 * levels));
}

std::string voxelRange(const uint32_t* hi) {
  std::string s = "voxels";
  for (int a = 0; a < 3; ++a) s += std::string(a ? " x " : " ") + "[0, " + std::to_string(hi[a]) + ")";
  return s;
}

}  // namespace

NodeList readPointCloud(const std::string& path, const CompileOptions& options, uint64_t maxMemory,
                        std::vector<SummaryLine>* notes) {
  checkPointCloudOptions(options, path);
  const double r = *options.resolution;
  const double zero[3] = {0, 0, 0};
  checkWorldUnits(path + " (--resolution)", r, zero, 3);
  const PointCloudOptions& cloud = options.pointCloud;
  const uint32_t minPoints = cloud.minPoints.value_or(1);
  if (minPoints == 0) throw OptionError(path + ": --min-points must be at least 1");
  const bool rays = cloud.freeSpace == FreeSpace::Rays;
  const bool unknownOccupied = options.occupancy.unknown == UnknownSpace::Occupied;
  const std::optional<VoxelBox> box =
      options.occupancy.bbox ? std::optional<VoxelBox>(bboxVoxels(path, *options.occupancy.bbox, r)) : std::nullopt;

  PcdReader reader(path, maxMemory);
  const PcdHeader& h = reader.header();
  double sensor[3];
  for (int a = 0; a < 3; ++a) {
    sensor[a] = cloud.sensorOrigin ? (*cloud.sensorOrigin)[a] : h.viewpoint[a];
    if (rays && !(std::fabs(sensor[a] / r) < kFarthest))
      fail(path, std::string(cloud.sensorOrigin ? "--sensor-origin" : "the VIEWPOINT") +
                     " lies beyond 2^40 voxels of the resolution from 0");
  }

  const Binned binned = binPoints(reader, path, r, box, maxMemory);
  if (binned.kept == 0) {
    if (box) fail(path, "--bbox holds none of the cloud's " + std::to_string(binned.outsideBox) + " points");
    fail(path, "no point has finite coordinates: all " + std::to_string(binned.file.points) +
                   " are NaN (points without a return)");
  }
  std::vector<Voxel> occupied;
  uint32_t fullest = 0;
  for (const auto& [code, count] : binned.counts) {
    fullest = std::max(fullest, count);
    if (count >= minPoints) occupied.push_back(unpack(code, binned.ref));
  }
  if (occupied.empty() && !box)
    fail(path, "no voxel holds --min-points " + std::to_string(minPoints) + " points (the fullest holds " +
                   std::to_string(fullest) + "): nothing to crop to (give --bbox to choose the region)");

  // The crop, in voxels of the resolution.
  VoxelBox crop;
  if (box) {
    crop = *box;
  } else {
    Voxel lo = occupied.front(), hi = occupied.front();
    for (const Voxel& v : occupied)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
    std::optional<Voxel> sensorVoxel;
    if (rays) {  // the sensor is then within 2^40 voxels of 0 (checked above)
      sensorVoxel = Voxel{};
      for (int a = 0; a < 3; ++a) (*sensorVoxel)[a] = static_cast<int64_t>(std::floor(sensor[a] / r));
    }
    crop = cropAround(path, lo, hi, options.occupancy.margin.value_or(kDefaultMargin), sensorVoxel);
  }

  NodeList list = cloudFrame(path, crop, r, unknownOccupied);
  uint32_t span[3];
  for (int a = 0; a < 3; ++a) span[a] = list.extent->hi[a];

  auto codeOf = [&](const Voxel& v) {
    uint32_t xyz[3];
    for (int a = 0; a < 3; ++a) xyz[a] = static_cast<uint32_t>(v[a] - crop.lo[a]);
    return eodm::morton::encode<3>(xyz);
  };
  std::vector<uint64_t> occupiedCodes;
  occupiedCodes.reserve(occupied.size());
  for (const Voxel& v : occupied) occupiedCodes.push_back(codeOf(v));
  std::sort(occupiedCodes.begin(), occupiedCodes.end());
  checkMemoryBudget(path, occupiedCodes.size(), "black nodes", maxMemory);
  for (const uint64_t code : occupiedCodes) list.nodes.push_back({code, list.levels});

  // Free space: the voxels the rays cross, within the region unknown space fills.
  uint64_t crossedCount = 0, unknownNodes = 0;
  if (rays) {
    const uint32_t edge = uint32_t{1} << list.levels;
    const uint32_t cube[3] = {edge, edge, edge};
    const uint32_t* region = box ? span : cube;
    double from[3];
    for (int a = 0; a < 3; ++a) from[a] = sensor[a] / r - static_cast<double>(crop.lo[a]);
    std::unordered_set<uint64_t> crossed;
    const uint64_t voxelLimit = maxMemory ? maxMemory / kBytesPerCloudVoxel : UINT64_MAX;
    for (const auto& entry : binned.counts) {
      const Voxel v = unpack(entry.first, binned.ref);
      double to[3];
      for (int a = 0; a < 3; ++a) to[a] = static_cast<double>(v[a] - crop.lo[a]) + 0.5;
      traverseRay(from, to, region, [&](uint32_t x, uint32_t y, uint32_t z) {
        const uint32_t xyz[3] = {x, y, z};
        crossed.insert(eodm::morton::encode<3>(xyz));
      });
      if (crossed.size() + binned.counts.size() > voxelLimit)
        fail(path, "the rays cross more than " + std::to_string(voxelLimit - binned.counts.size()) +
                       " voxels, which at ~" + std::to_string(kBytesPerCloudVoxel) +
                       " bytes each need more than --max-memory " + formatBytes(maxMemory) +
                       "; give --bbox, a coarser --resolution or a larger --max-memory");
    }
    for (const uint64_t code : occupiedCodes) crossed.erase(code);  // a hit outweighs the rays through it
    std::vector<uint64_t> free(crossed.begin(), crossed.end());
    crossed = {};
    std::sort(free.begin(), free.end());
    crossedCount = free.size();
    const uint64_t nodeLimit = maxMemory ? maxMemory / kBytesPerInputNode : UINT64_MAX;
    // Every voxel but the free ones is black: the occupied voxels and unknown space together.
    list.nodes.clear();
    appendComplement(list, free, box ? span : nullptr, nodeLimit, path, maxMemory);
    unknownNodes = list.nodes.size();
  }

  if (notes) {
    std::string fields;
    for (const PcdField& f : h.fields) fields += " " + f.name;
    notes->push_back({"input", std::string("PCD v0.7 ") + pcdDataName(h.data) + ", " + std::to_string(h.points) +
                                   " points (" + std::to_string(h.width) + " x " + std::to_string(h.height) +
                                   (h.height > 1 ? ", organized" : "") + "), fields" + fields});
    std::string points = std::to_string(binned.kept) + " binned, " + std::to_string(binned.file.withoutReturn) +
                         " without a return (NaN) skipped";
    if (box) points += ", " + std::to_string(binned.outsideBox) + " outside --bbox";
    notes->push_back({"points", points});
    notes->push_back({"voxels", "resolution " + number(r) + ": " + std::to_string(binned.counts.size()) +
                                    " hold points, " + std::to_string(occupied.size()) + " occupied (>= " +
                                    std::to_string(minPoints) + " points, --min-points)"});
    if (rays)
      notes->push_back({"free space", "rays from (" + number(sensor[0]) + ", " + number(sensor[1]) + ", " +
                                          number(sensor[2]) + ") (" +
                                          (cloud.sensorOrigin ? "--sensor-origin" : "the VIEWPOINT") +
                                          ") to each voxel holding points: " + std::to_string(crossedCount) +
                                          " voxels crossed"});
    else
      notes->push_back({"free space", "none known (--free-space none)"});
    notes->push_back({"unknown space", unknownOccupied ? "occupied (" + std::to_string(unknownNodes) + " black nodes, the occupied voxels among them)"
                                                       : std::string("free")});
    const std::string crop = box ? std::string("--bbox")
                                 : std::string("occupied voxels") + (rays ? " and the sensor" : "") + " + " +
                                       std::to_string(options.occupancy.margin.value_or(kDefaultMargin)) +
                                       " voxel margin";
    notes->push_back({"crop", crop + ": " + voxelRange(span)});
  }
  return list;
}

}  // namespace eodmc
