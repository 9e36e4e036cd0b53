// closest(): the distance and one black node of the canonical tree at exactly that distance. A
// list names the node's nearest box; a face leaf is crossed toward the face that gave the
// distance (docs/math.md §9); otherwise the box tree, and for a damaged file the octree itself,
// is searched.
#include "query_engine.hpp"

namespace eodm {

template <int D>
typename QueryEngine<D>::BlackNode QueryEngine<D>::blackLeafInList(ListView l, const Node& n, const uint32_t* cell) const {
  BlackNode out;
  for (int h = 0; (uint32_t{1} << h) < n.size; ++h) {
    const int64_t size = int64_t{1} << h;
    int64_t lo[D];
    for (int a = 0; a < D; ++a) lo[a] = cell[a] & ~static_cast<uint32_t>(size - 1);
    if (coveredVolume(l, lo, size) < uint64_t{1} << (D * h)) break;
    out.code = morton::encode<D>(cell) & ~((uint64_t{1} << (D * h)) - 1);
    out.height = h;
  }
  return out;
}

template <int D>
typename QueryEngine<D>::BlackNode QueryEngine<D>::blackNodeAt(uint64_t code, const uint32_t* cell) const {
  const Node n = nodeOf(code, cell);
  const fmt::NodeRecord& r = record(n);
  BlackNode out;
  if (r.black()) {
    out.code = morton::encode<D>(n.base);
    out.height = 31 - __builtin_clz(n.size);
    return out;
  }
  if (r.kind() == NodeKind::List) return blackLeafInList(listAt(r.item()), n, cell);
  if (r.kind() == NodeKind::Box) {
    const uint32_t one = r.item();
    return blackLeafInList({&one, 1}, n, cell);
  }
  if (r.kind() != NodeKind::Brick || n.size != (1u << kBrickLevels)) return out;
  const fmt::Brick* brick = brickOf(r);
  const uint32_t voxel = brickVoxel(code);
  if (brick == nullptr || !brick->isBlack(voxel)) return out;
  int h = 0;
  while (h + 1 < kBrickLevels) {
    const uint32_t span = 1u << (D * (h + 1));
    const uint32_t first = voxel & ~(span - 1);
    const uint64_t bits = ((uint64_t{1} << span) - 1) << first;
    if ((brick->black & bits) != bits) break;
    ++h;
  }
  out.code = code & ~((uint64_t{1} << (D * h)) - 1);
  out.height = h;
  return out;
}

template <int D>
void QueryEngine<D>::searchBrick(const double* v, const fmt::Brick& brick, uint64_t code, int height, Search& s) const {
  const uint32_t span = 1u << (D * height);
  const uint32_t first = brickVoxel(code) & ~(span - 1);
  uint64_t bits = brick.black & ((span == 64 ? ~uint64_t{0} : (uint64_t{1} << span) - 1) << first);
  while (bits) {
    const uint32_t voxel = static_cast<uint32_t>(__builtin_ctzll(bits));
    bits &= bits - 1;
    const uint64_t vcode = (code & ~uint64_t{63}) | voxel;
    uint32_t base[D];
    morton::decode<D>(vcode, base);
    const double d = cubeDistance(v, base, 1.0);
    if (d < s.best) {
      s.best = d;
      s.node = blackNodeAt(vcode, base);
    }
  }
}

template <int D>
void QueryEngine<D>::searchBlack(const double* v, uint64_t code, int height, Search& s) const {
  uint32_t base[D];
  morton::decode<D>(code, base);
  const double size = static_cast<double>(uint64_t{1} << height);
  const double d = cubeDistance(v, base, size);
  if (d > s.radius || d >= s.best || s.best <= s.radius) return;
  // Every point nearer than the distance is free: a node lying wholly inside that ball holds no
  // obstacle, so only the nodes that reach the ball's surface are searched.
  if (farthestCubeDistance(v, base, size) < s.inner) return;
  // Nodes are stored only in the top grid, and every black one lies there; a cube reaching past
  // the grid is larger than a top cell and is split.
  bool inGrid = true;
  for (int a = 0; a < D; ++a) {
    if (base[a] + size <= m.gridLo[a] || base[a] >= m.gridHi[a]) return;
    inGrid &= base[a] >= m.gridLo[a] && base[a] + size <= m.gridHi[a];
  }
  if (inGrid) {
    const Node n = nodeOf(code, base);
    const fmt::NodeRecord& r = record(n);
    if (uint64_t{n.size} >= (uint64_t{1} << height) || height == 0) {
      if (r.black()) {
        const double dn = cubeDistance(v, n.base, n.size);
        if (dn < s.best) {
          s.best = dn;
          s.node = {morton::encode<D>(n.base), 31 - __builtin_clz(n.size)};
        }
      } else if (r.kind() == NodeKind::Brick && height <= kBrickLevels) {
        if (const fmt::Brick* brick = brickOf(r)) searchBrick(v, *brick, code, height, s);
      }
      return;
    }
  }
  if (s.splits == 0) return;
  --s.splits;
  const uint64_t childSpan = uint64_t{1} << (D * (height - 1));
  double distanceOf[kChildren];
  int order[kChildren];
  const uint32_t half = uint32_t{1} << (height - 1);
  childrenNearestFirst(base, half, [&](const uint32_t* child) { return cubeDistance(v, child, half); }, distanceOf, order);
  for (int k = 0; k < kChildren; ++k) searchBlack(v, code + uint64_t(order[k]) * childSpan, height - 1, s);
}

template <int D>
typename QueryEngine<D>::BlackNode QueryEngine<D>::nodeFromList(ListView l, const double* v, double dist) const {
  for (uint64_t i = 0; i < l.count; ++i) {
    const uint64_t b = l.boxes[i];
    if (b >= t.boxCount || std::fabs(0.5 * boxDistanceInHalfVoxels(b, v) - dist) > 1e-9 * (1.0 + dist)) continue;
    const BlackNode found = blackNodeInBox(b, v);
    if (found.height >= 0) return found;
  }
  return {};
}

template <int D>
typename QueryEngine<D>::BlackNode QueryEngine<D>::blackNodeInBox(uint64_t b, const double* v) const {
  const int32_t* box = t.boxes + 2 * D * b;
  uint32_t cell[D];
  for (int a = 0; a < D; ++a) {
    const double c = std::floor(std::min<double>(std::max<double>(v[a], box[a]), box[D + a] - 0.5));
    // Within the largest world (2^16 voxels) for the conversion, then within the top grid: a
    // damaged box may lie anywhere.
    cell[a] = static_cast<uint32_t>(std::min(std::max({c, static_cast<double>(box[a]), 0.0}), 65535.0));
  }
  clampToGrid(cell);
  return blackNodeAt(morton::encode<D>(cell), cell);
}

template <int D>
typename QueryEngine<D>::BlackNode QueryEngine<D>::nodeWithoutSearch(const fmt::NodeRecord& r, uint64_t code,
                                                                   const uint32_t* cell, const double* v,
                                                                   double dist) const {
  switch (r.kind()) {
    case NodeKind::Black: return blackNodeAt(code, cell);
    case NodeKind::Box: {
      const uint32_t one[2] = {1, r.item()};
      return nodeFromList({one + 1, 1}, v, dist);
    }
    case NodeKind::List: return nodeFromList(listAt(r.item()), v, dist);
    case NodeKind::Brick: {
      const fmt::Brick* brick = brickOf(r);
      if (brick == nullptr) return {};
      if (brick->isBlack(brickVoxel(code))) return blackNodeAt(code, cell);
      return nodeFromList(listAt(brick->list), v, dist);
    }
    default: return {};
  }
}

template <int D>
typename QueryEngine<D>::BlackNode QueryEngine<D>::nodeThroughFaces(Node n, int face, const double* v, double dist) const {
  double w[D];
  uint32_t cell[D];
  for (int a = 0; a < D; ++a) w[a] = v[a];
  double travelled = 0;  // |v - w|, voxels
  for (int hop = 0; hop < kMaxFaceHops; ++hop) {
    if (hop > 0) {
      const fmt::NodeRecord& r = record(n);
      const double value = 0.5 * throughFaces(r, n, w, bounds(r, n, w).upper, kInf, -1.0, &face);
      if (std::fabs(value + travelled - dist) > 1e-9 * (1.0 + dist)) return {};
    }
    if (face < 0) return {};
    const int a = face >> 1;
    const bool high = face & 1;
    const double plane = high ? double(n.base[a]) + n.size : double(n.base[a]);
    travelled += std::fabs(plane - w[a]);
    w[a] = plane;
    // The voxel beyond the face next to w, on n's side of any other plane w lies on: a voxel
    // of the node across the face. (Taking the voxel above w on every axis can lead back and
    // forth between two nodes when w lies on an edge and the box is beyond both.)
    if (!high && n.base[a] == 0) return {};
    for (int b = 0; b < D; ++b) {
      const double inside = std::min(std::max(std::floor(w[b]), double(n.base[b])), double(n.base[b] + n.size - 1));
      cell[b] = static_cast<uint32_t>(inside);
    }
    cell[a] = high ? n.base[a] + n.size : n.base[a] - 1;
    for (int b = 0; b < D; ++b)
      if (cell[b] < m.gridLo[b] || cell[b] >= m.gridHi[b]) return {};
    const uint64_t beyond = morton::encode<D>(cell);
    n = nodeOf(beyond, cell);
    const fmt::NodeRecord& next = record(n);
    if (next.kind() != NodeKind::Faces) return nodeWithoutSearch(next, beyond, cell, v, dist);
  }
  return {};
}

template <int D>
void QueryEngine<D>::nearestPointOf(uint64_t code, int height, const double* v, double* out) const {
  uint32_t base[D];
  morton::decode<D>(code, base);
  const double size = static_cast<double>(uint64_t{1} << height);
  for (int a = 0; a < D; ++a) out[a] = m.origin[a] + std::min(std::max(v[a], double(base[a])), base[a] + size) * m.voxelSize;
}

template <int D>
Hit QueryEngine<D>::closest(const double* p) const {
  Hit hit;
  double v[D];
  if (!toVoxels(p, v)) {
    hit.distance = hit.signedDistance = std::numeric_limits<double>::quiet_NaN();
    return hit;
  }
  uint32_t cell[D];
  const uint64_t code = voxelOf(v, cell);
  const Node n = nodeOf(code, cell);
  int face;
  const double dist = 0.5 * distanceInHalfVoxels(n, code, v, &face);
  hit.distance = dist * m.voxelSize;
  hit.status = dist == 0.0 ? Status::Collision : Status::Free;
  hit.signedDistance = hit.distance;
  if (!std::isfinite(dist)) return hit;
  const fmt::NodeRecord& r = record(n);
  BlackNode found = nodeWithoutSearch(r, code, cell, v, dist);
  if (found.height < 0 && face >= 0) found = nodeThroughFaces(n, face, v, dist);
  if (found.height < 0) {
    // The box tree names a box at the distance; its voxel nearest to v gives the node.
    const int64_t box = boxWithin(v, dist + 1e-9 * (1.0 + dist));
    if (box >= 0) {
      const uint32_t one = static_cast<uint32_t>(box);
      found = nodeFromList({&one, 1}, v, dist);
    }
  }
  if (found.height < 0) {  // a damaged file: search the octree itself
    Search s;
    s.radius = dist + 1e-9 * (1.0 + dist);
    s.inner = dist - 1e-9 * (1.0 + dist);
    s.splits = t.nodeCount;
    searchBlack(v, 0, m.levels, s);
    if (s.best <= s.radius) found = s.node;
  }
  if (found.height >= 0) {
    hit.morton = found.code;
    hit.depth = m.levels - found.height;
    nearestPointOf(found.code, found.height, v, hit.point);
  }
  hit.signedDistance = hit.distance;
  if (dist == 0.0) completeInside(v, Metric::L1, hit);
  return hit;
}
// Used by euclidean_query.cpp.
template Hit QueryEngine<2>::closest(const double*) const;
template Hit QueryEngine<3>::closest(const double*) const;
template QueryEngine<2>::BlackNode QueryEngine<2>::blackNodeInBox(uint64_t, const double*) const;
template QueryEngine<3>::BlackNode QueryEngine<3>::blackNodeInBox(uint64_t, const double*) const;
template void QueryEngine<2>::nearestPointOf(uint64_t, int, const double*, double*) const;
template void QueryEngine<3>::nearestPointOf(uint64_t, int, const double*, double*) const;

Hit Map::closest(const double* p) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).closest(p) : QueryEngine<3>(*this).closest(p);
}

}  // namespace eodm
