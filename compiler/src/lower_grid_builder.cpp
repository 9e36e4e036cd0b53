#include "lower_grid_builder.hpp"

#include <algorithm>
#include <thread>
#include <vector>

#include "eodm/format.hpp"

namespace eodmc {

namespace fmt = eodm::format;

template <int D>
void buildLowerGrid(const BoxIndex<D>& index, int threads, CompiledMap& m) {
  const uint64_t topCells = uint64_t{m.topDims[0]} * m.topDims[1] * m.topDims[2];
  const int topHeight = m.levels - m.topLevels;
  // The finest refinement within the budget and no larger than TopCells (so that the map stays
  // small where the cache would hold all of it anyway), and within the reader's bound.
  const int most = std::min(topHeight, fmt::kMaxGridBits / D - m.topLevels);
  const uint64_t budget = std::min<uint64_t>(fmt::kTopLowerBudget, topCells * sizeof(fmt::TopCell));
  int k = 0;
  while (k < most && (topCells << (D * (k + 1))) <= budget) ++k;
  m.topLowerLevels = k;
  const int height = topHeight - k;
  uint32_t lowerLo[D], dims[D];
  for (int a = 0; a < D; ++a) lowerLo[a] = m.topLo[a] << k, dims[a] = m.topDims[a] << k;
  m.topLower.assign(topCells << (D * k), 0);
  // Distances past the cap need not be found: the search prunes at it.
  const int64_t cap = int64_t{255} << m.boundShift;
  // A cell's distance is at most its neighbour's along axis 0 plus one cell edge (every box is
  // at most that much farther from it), and the search, given that bound, prunes at it: cells
  // are visited along axis 0, each seeded by the one before. The bytes are the same.
  const int64_t edge = int64_t{2} << height;  // half voxels
  auto fill = [&](uint64_t from, uint64_t to) {
    int64_t previous = cap;
    for (uint64_t c = from; c < to; ++c) {
      uint32_t base[D];
      fmt::gridCellBase(c, D, lowerLo, dims, height, base);
      int64_t lo[D], hi[D];  // half voxels
      for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, hi[a] = lo[a] + edge;
      const bool rowStart = c == from || c % dims[0] == 0;
      const int64_t bound = rowStart ? cap : std::min(cap, previous + edge);
      previous = index.nearestToBox(lo, hi, bound);
      m.topLower[c] = static_cast<uint8_t>(previous >> m.boundShift);
    }
  };
  const uint64_t n = m.topLower.size();
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::max<uint64_t>(1, std::min<uint64_t>(threads, n / 4096 + 1)));
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(fill, n * t / threads, n * (t + 1) / threads);
  fill(0, n / threads);
  for (std::thread& w : workers) w.join();
}

template void buildLowerGrid<2>(const BoxIndex<2>&, int, CompiledMap&);
template void buildLowerGrid<3>(const BoxIndex<3>&, int, CompiledMap&);

}  // namespace eodmc
