#include "cloud_voxels.hpp"

#include <algorithm>
#include <cmath>

#include "eodm/format.hpp"
#include "eodmc/input_error.hpp"
#include "input_checks.hpp"
#include "reader_messages.hpp"

namespace eodmc {

namespace {

constexpr int64_t kMaxEdge = int64_t{1} << eodm::format::kMaxLevels;
// Coordinates beyond 2^40 voxels of 0 leave no world (eodm/world_units.hpp).
constexpr double kFarthest = 0x1p40;

[[noreturn]] void fail(const std::string& where, const std::string& why) { failAt(where, why); }
std::string number(double v) { return shortestText(v); }

int log2Ceil(uint64_t v) {
  int l = 0;
  while ((uint64_t{1} << l) < v) ++l;
  return l;
}

}  // namespace

Voxel pointVoxel(const PcdReader& reader, const PcdPoint& point, double r) {
  Voxel v;
  for (int a = 0; a < 3; ++a) {
    const double q = point.xyz[a] / r;
    if (!(std::fabs(q) < kFarthest))
      fail(reader.where(point.at),
           std::string(1, "xyz"[a]) + " = " + number(point.xyz[a]) + " lies beyond 2^40 voxels of the resolution from 0");
    v[a] = static_cast<int64_t>(std::floor(q));
  }
  return v;
}

VoxelBox bboxVoxels(const std::string& path, const std::array<double, 6>& box, double r) {
  VoxelBox b{};
  for (int a = 0; a < 3; ++a) {
    const double lo = box[a] / r, hi = box[a + 3] / r;
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(box[a] < box[a + 3]))
      fail(path, std::string("--bbox: need ") + "xyz"[a] + "min < " + "xyz"[a] + "max, both finite");
    if (!(std::fabs(lo) < kFarthest && std::fabs(hi) < kFarthest))
      fail(path, "--bbox lies beyond 2^40 voxels of the resolution from 0");
    b.lo[a] = static_cast<int64_t>(std::floor(lo));
    b.hi[a] = std::max(static_cast<int64_t>(std::ceil(hi)), b.lo[a] + 1);
    if (b.hi[a] - b.lo[a] > kMaxEdge)
      fail(path, "--bbox spans " + std::to_string(b.hi[a] - b.lo[a]) + " voxels along " + "xyz"[a] +
                     ", more than the 65536 a map holds");
  }
  return b;
}

VoxelBox cropAround(const std::string& path, Voxel lo, Voxel hi, int64_t margin, const std::optional<Voxel>& sensor) {
  VoxelBox crop{lo, hi};
  if (sensor)
    for (int a = 0; a < 3; ++a) crop.lo[a] = std::min(crop.lo[a], (*sensor)[a]), crop.hi[a] = std::max(crop.hi[a], (*sensor)[a]);
  for (int a = 0; a < 3; ++a) {
    crop.lo[a] -= margin;
    crop.hi[a] += 1 + margin;
    if (crop.hi[a] - crop.lo[a] > kMaxEdge)
      fail(path, std::string("the occupied voxels") + (sensor ? " and the sensor" : "") + " span " +
                     std::to_string(crop.hi[a] - crop.lo[a]) + " voxels along " + "xyz"[a] +
                     " with the margin, more than the 65536 a map holds: give --bbox to cut a part, or a "
                     "coarser --resolution");
  }
  return crop;
}

NodeList cloudFrame(const std::string& path, const VoxelBox& crop, double r, bool unknownOccupied) {
  NodeList list;
  list.dimension = 3;
  uint64_t reach = 2;  // at least 2 voxels: levels >= 1
  Extent extent;
  for (int a = 0; a < 3; ++a) {
    extent.hi[a] = static_cast<uint32_t>(crop.hi[a] - crop.lo[a]);
    reach = std::max<uint64_t>(reach, extent.hi[a]);
    list.origin[a] = static_cast<double>(crop.lo[a]) * r;
  }
  list.levels = log2Ceil(reach);
  list.voxelSize = r;
  checkWorldUnits(path, r, list.origin, 3);
  list.extent = extent;
  list.sourceFlags = eodm::format::kSourceHasUnknown | (unknownOccupied ? eodm::format::kSourceUnknownOccupied : 0);
  return list;
}

}  // namespace eodmc
