// The L1 calls: distance, check and collides for one point (query_engine.hpp's steps in a row)
// and for batches, whose groups take each step together so that independent queries' cache
// misses overlap; nodeAt() and locationalCode().
#include <string>

#include "query_engine.hpp"

namespace eodm {

static_assert(Map::kMaxLevels == fmt::kMaxLevels, "eodm.hpp's kMaxLevels follows the format");

template <int D>
template <class Emit>
void QueryEngine<D>::checkBatch(const double* points, const double* radii, size_t n, Emit emit) const {
  Pending q[kGroup];
  Node node[kGroup];
  bool decided[kGroup];
  Status status[kGroup];
  for (size_t g = 0; g < n; g += kGroup) {
    const size_t k = std::min(kGroup, n - g);
    for (size_t i = 0; i < k; ++i) {
      status[i] = Status::Outside;
      decided[i] = !locate(points + (g + i) * D, radii[g + i], q[i]);
      if (!decided[i]) __builtin_prefetch(&topLowerOf(q[i].cell));
    }
    for (size_t i = 0; i < k; ++i) {
      if (decided[i]) continue;
      decided[i] = decideByTopLower(q[i], status[i]);
      if (!decided[i]) __builtin_prefetch(&t.topCells[q[i].top]);
    }
    for (size_t i = 0; i < k; ++i) {
      if (decided[i]) continue;
      decided[i] = decideAtTop(q[i], status[i], node[i]);
      if (!decided[i]) __builtin_prefetch(&record(node[i]));
    }
    for (size_t i = 0; i < k; ++i) {
      const void* items = nullptr;
      if (decided[i]) continue;
      decided[i] = decideByBounds(q[i], node[i], status[i], items);
      if (!decided[i] && items) __builtin_prefetch(items);
    }
    for (size_t i = 0; i < k; ++i) {
      if (!decided[i]) status[i] = decideByItems(q[i]);
      emit(g + i, status[i]);
    }
  }
}

template <int D>
void QueryEngine<D>::distanceBatch(const double* points, size_t n, double* out) const {
  double v[kGroup][D];
  uint32_t cell[kGroup][D];
  uint64_t code[kGroup];
  Node node[kGroup];
  bool inside[kGroup];
  for (size_t g = 0; g < n; g += kGroup) {
    const size_t k = std::min(kGroup, n - g);
    for (size_t i = 0; i < k; ++i) {
      inside[i] = toVoxels(points + (g + i) * D, v[i]);
      if (!inside[i]) continue;
      code[i] = voxelOf(v[i], cell[i]);
      __builtin_prefetch(&topCellOf(cell[i]));
    }
    for (size_t i = 0; i < k; ++i)
      if (inside[i]) node[i] = nodeOf(code[i], cell[i]), __builtin_prefetch(&record(node[i]));
    for (size_t i = 0; i < k; ++i)
      if (inside[i])
        if (const void* items = itemsOf(record(node[i]))) __builtin_prefetch(items);
    for (size_t i = 0; i < k; ++i)
      if (inside[i]) prefetchAfterItems(record(node[i]));
    for (size_t i = 0; i < k; ++i)
      out[g + i] = inside[i] ? 0.5 * distanceInHalfVoxels(node[i], code[i], v[i]) * m.voxelSize
                             : std::numeric_limits<double>::quiet_NaN();
  }
}

template <int D>
uint64_t QueryEngine<D>::nodeAt(const double* p) const {
  double v[D];
  if (!toVoxels(p, v)) return Map::kNoNode;
  uint32_t cell[D];
  const uint64_t code = voxelOf(v, cell);
  return nodeOf(code, cell).index;
}
// Used by signed_query.cpp.
template void QueryEngine<2>::distanceBatch(const double*, size_t, double*) const;
template void QueryEngine<3>::distanceBatch(const double*, size_t, double*) const;

double Map::distance(const double* p) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).distance(p) : QueryEngine<3>(*this).distance(p);
}

Status Map::check(const double* p, double r) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).check(p, r) : QueryEngine<3>(*this).check(p, r);
}

bool Map::collides(const double* p, double r) const { return check(p, r) != Status::Free; }

void Map::check(const double* points, const double* radii, size_t n, Status* out) const {
  const auto emit = [out](size_t i, Status s) { out[i] = s; };
  if (s_.dimension == 2) QueryEngine<2>(*this).checkBatch(points, radii, n, emit);
  else QueryEngine<3>(*this).checkBatch(points, radii, n, emit);
}

void Map::collides(const double* points, const double* radii, size_t n, bool* out) const {
  const auto emit = [out](size_t i, Status s) { out[i] = s != Status::Free; };
  if (s_.dimension == 2) QueryEngine<2>(*this).checkBatch(points, radii, n, emit);
  else QueryEngine<3>(*this).checkBatch(points, radii, n, emit);
}

void Map::distance(const double* points, size_t n, double* out) const {
  if (s_.dimension == 2) QueryEngine<2>(*this).distanceBatch(points, n, out);
  else QueryEngine<3>(*this).distanceBatch(points, n, out);
}

uint64_t Map::nodeAt(const double* p) const {
  return s_.dimension == 2 ? QueryEngine<2>(*this).nodeAt(p) : QueryEngine<3>(*this).nodeAt(p);
}

size_t Map::locationalCode(uint64_t morton, int depth, char* buffer, size_t size) const {
  const int digits = std::max(0, std::min(depth, s_.levels));
  const int d = s_.dimension;
  for (int j = 0; j < digits; ++j) {
    if (static_cast<size_t>(j) + 1 >= size) break;
    const int shift = d * (s_.levels - 1 - j);
    buffer[j] = static_cast<char>('0' + ((morton >> shift) & ((1u << d) - 1)));
  }
  if (size > 0) buffer[std::min(static_cast<size_t>(digits), size - 1)] = '\0';
  return static_cast<size_t>(digits);
}

std::string Map::locationalCode(uint64_t morton, int depth) const {
  char buffer[kMaxLevels + 1];
  return std::string(buffer, locationalCode(morton, depth, buffer, sizeof buffer));
}

}  // namespace eodm
