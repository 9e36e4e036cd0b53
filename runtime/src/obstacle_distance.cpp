// obstacleDistance(): the box tree asked about any point, inside the extent or not.
#include "query_engine.hpp"

namespace eodm {

namespace {

template <int D>
double obstacleDistanceIn(const QueryEngine<D>& e, const double* p, Metric metric, double bound, Hit* nearest) {
  double v[D];
  for (int a = 0; a < D; ++a) {
    v[a] = (p[a] - e.m.origin[a]) * e.m.invVoxelSize;
    if (std::isnan(v[a])) return std::numeric_limits<double>::quiet_NaN();
  }
  // The bound in voxels, widened by a rounding error: a box at exactly `bound` is never pruned.
  double best = std::isnan(bound) ? kInf : bound * e.m.invVoxelSize * (1 + 1e-12);
  const int64_t box = e.searchBoxTree(v, best, metric, /*first=*/false);
  if (box < 0) return kInf;
  const double distance = best * e.m.voxelSize;
  if (nearest != nullptr) {
    const int32_t* b = e.t.boxes + 2 * D * static_cast<uint64_t>(box);
    Hit h;
    h.status = distance == 0 ? Status::Collision : Status::Free;
    h.distance = h.signedDistance = distance;
    uint32_t voxel[D];
    for (int a = 0; a < D; ++a) {
      const double q = std::min(std::max(v[a], static_cast<double>(b[a])), static_cast<double>(b[D + a]));
      h.point[a] = e.m.origin[a] + q * e.m.voxelSize;
      // The box's voxel at that point: on its high face the one below it.
      voxel[a] = static_cast<uint32_t>(std::min<double>(std::floor(q), b[D + a] - 1));
    }
    h.morton = morton::encode<D>(voxel);
    h.depth = e.m.levels;
    *nearest = h;
  }
  return distance;
}

}  // namespace

double Map::obstacleDistance(const double* p, Metric metric, double bound, Hit* nearest) const {
  return s_.dimension == 2 ? obstacleDistanceIn(QueryEngine<2>(*this), p, metric, bound, nearest)
                           : obstacleDistanceIn(QueryEngine<3>(*this), p, metric, bound, nearest);
}

}  // namespace eodm
