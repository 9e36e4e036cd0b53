// Each compiler stage against a brute force of its own, so that an exactness failure of the whole
// (exactness_test.cpp) points at one stage: the box index, the black-box merger, the region
// builder, the leaf index builder, the candidate lists and the parallel encoding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <set>
#include <vector>

#include "eodm/detail/region_function.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "black_box_merger.hpp"
#include "box_index.hpp"
#include "brick_voxel_lists.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "octree.hpp"
#include "region_builder.hpp"
#include "oracle.hpp"

namespace {

namespace fmt = eodm::format;
using eodmc::Box;
using eodmc::kFar;

template <int D>
std::vector<Box<D>> randomBoxList(int count, int world, std::mt19937& rng) {
  std::vector<Box<D>> boxes;
  std::uniform_int_distribution<int> pos(0, world - 1), side(1, 6);
  for (int i = 0; i < count; ++i) {
    Box<D> b;
    for (int a = 0; a < D; ++a) b.lo[a] = pos(rng), b.hi[a] = std::min(world, b.lo[a] + side(rng));
    boxes.push_back(b);
  }
  return boxes;
}

template <int D>
int64_t halfDistance(const int64_t* p, const Box<D>& b) {
  int64_t lo[D], hi[D];
  for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{b.lo[a]}, hi[a] = 2 * int64_t{b.hi[a]};
  return eodmc::l1PointBox<D>(p, lo, hi);
}

template <int D>
int64_t halfDistance(const int64_t* lo, const int64_t* hi, const Box<D>& b) {
  int64_t blo[D], bhi[D];
  for (int a = 0; a < D; ++a) blo[a] = 2 * int64_t{b.lo[a]}, bhi[a] = 2 * int64_t{b.hi[a]};
  return eodmc::l1BoxBox<D>(lo, hi, blo, bhi);
}

template <int D>
void boxIndexMatchesBruteForce(uint32_t seed) {
  std::mt19937 rng(seed);
  const std::vector<Box<D>> input = randomBoxList<D>(60, 32, rng);
  const eodmc::BoxIndex<D> index(input);
  const std::vector<Box<D>>& boxes = index.boxes();  // reordered
  ASSERT_EQ(boxes.size(), input.size());
  std::uniform_int_distribution<int64_t> half(-4, 68);
  for (int q = 0; q < 300; ++q) {
    int64_t p[D], lo[D], hi[D];
    for (int a = 0; a < D; ++a) p[a] = half(rng), lo[a] = p[a], hi[a] = p[a] + 2 * (rng() % 4);
    int64_t best = kFar;
    for (const Box<D>& b : boxes) best = std::min(best, halfDistance<D>(p, b));
    EXPECT_EQ(index.nearest(p), best);
    const int64_t radius = rng() % 30;
    std::set<uint32_t> got, want;
    index.within(lo, hi, radius, [&](uint32_t i) { return got.insert(i), true; });
    for (uint32_t i = 0; i < boxes.size(); ++i)
      if (halfDistance<D>(lo, hi, boxes[i]) <= radius) want.insert(i);
    EXPECT_EQ(got, want);
    // The nearest box to [lo, hi], the lowest index of equally near ones.
    typename eodmc::BoxIndex<D>::Nearest first;
    for (uint32_t i = 0; i < boxes.size(); ++i)
      if (halfDistance<D>(lo, hi, boxes[i]) < first.distance) first = {halfDistance<D>(lo, hi, boxes[i]), i};
    const auto found = index.firstNearestToBox(lo, hi);
    EXPECT_EQ(found.distance, first.distance);
    EXPECT_EQ(found.box, first.box);
    const int64_t bound = rng() % 20;  // within a bound: the same box, or none beyond it
    const auto bounded = index.firstNearestToBox(lo, hi, bound);
    EXPECT_EQ(bounded.box, first.distance <= bound ? first.box : eodmc::BoxIndex<D>::Nearest::kNone);
    // A skipped subtree takes all its boxes with it, and the others still come in index order.
    const int32_t cut = static_cast<int32_t>(rng() % 33);
    std::vector<uint32_t> kept;
    index.within(lo, hi, radius, [&](const Box<D>& bounds, int64_t) { return bounds.lo[0] >= cut; },
                 [&](uint32_t i) { return kept.push_back(i), true; });
    EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
    for (uint32_t i = 0; i < boxes.size(); ++i) {
      const bool listed = std::find(kept.begin(), kept.end(), i) != kept.end();
      // The boxes of a skipped subtree all start at or past the cut: one that starts before it
      // is listed when within the radius.
      if (boxes[i].lo[0] < cut && want.count(i)) {
        EXPECT_TRUE(listed) << "box " << i;
      }
      if (listed) {
        EXPECT_TRUE(want.count(i)) << "box " << i;
      }
    }
    const int axis = rng() % D;
    const bool upper = rng() % 2;
    const int32_t plane = static_cast<int32_t>(rng() % 33);
    size_t beyond = 0, expected = 0;
    index.beyond(p, radius, axis, upper, plane, [&](const Box<D>&) { ++beyond; });
    for (const Box<D>& b : boxes)
      expected += (upper ? b.lo[axis] >= plane : b.hi[axis] <= plane) && halfDistance<D>(p, b) <= radius;
    EXPECT_EQ(beyond, expected);
  }
}

uint64_t naiveTreeNodes(uint64_t c) {
  if (c == 0) return 0;
  if (c <= fmt::kBoxTreeLeafBoxes) return 1;
  return 1 + naiveTreeNodes(c / 2) + naiveTreeNodes(c - c / 2);
}

// The BoxTree section is the index's hierarchy: its shape is the one format.hpp derives from the
// box count.
TEST(BoxIndex, HierarchyHasTheFormatsShape) {
  for (uint64_t c = 0; c < 3000; ++c) ASSERT_EQ(fmt::boxTreeNodes(c), naiveTreeNodes(c)) << c;
  std::mt19937 rng(9);
  for (int count : {1, 4, 5, 17, 100, 333}) {
    const eodmc::BoxIndex<3> index(randomBoxList<3>(count, 64, rng));
    const std::vector<Box<3>> bounds = index.nodeBounds();
    ASSERT_EQ(bounds.size(), fmt::boxTreeNodes(count));
    // The root bounds every box.
    for (const Box<3>& b : index.boxes())
      for (int a = 0; a < 3; ++a) EXPECT_TRUE(bounds[0].lo[a] <= b.lo[a] && b.hi[a] <= bounds[0].hi[a]);
  }
}

TEST(BoxIndex, MatchesBruteForce) {
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    boxIndexMatchesBruteForce<2>(seed);
    boxIndexMatchesBruteForce<3>(seed);
  }
}

template <int D>
void mergerKeepsTheUnion(uint32_t seed) {
  std::mt19937 rng(seed);
  const eodmc::NodeList list = eodm::test::randomBoxes(D, 4, 12, 7, rng);
  const eodmc::LeafSet leaves = eodmc::buildOctree(list);
  const std::vector<Box<D>> boxes = eodmc::mergeBlackLeaves<D>(leaves);
  EXPECT_LE(boxes.size(), leaves.blackCount);
  // Every voxel is black in the octree exactly when it lies in exactly one merged box.
  const uint32_t n = 1u << list.levels;
  std::vector<int> cover(size_t{1} << (D * list.levels), 0);
  for (const Box<D>& b : boxes) {
    uint32_t c[3] = {0, 0, 0};
    for (c[2] = D == 3 ? b.lo[D - 1] : 0; c[2] < (D == 3 ? uint32_t(b.hi[D - 1]) : 1u); ++c[2])
      for (c[1] = b.lo[1]; c[1] < uint32_t(b.hi[1]); ++c[1])
        for (c[0] = b.lo[0]; c[0] < uint32_t(b.hi[0]); ++c[0]) ++cover[eodm::morton::encode<D>(c)];
  }
  std::vector<int> black(cover.size(), 0);
  for (const eodmc::Leaf& l : leaves.leaves)
    if (l.black)
      for (uint64_t k = 0; k < (uint64_t{1} << (D * l.height)); ++k) black[l.morton + k] = 1;
  for (size_t i = 0; i < cover.size(); ++i) ASSERT_EQ(cover[i], black[i]) << "voxel code " << i << " of " << n;
}

TEST(BlackBoxMerger, KeepsTheUnionWithDisjointBoxes) {
  for (uint32_t seed = 1; seed <= 10; ++seed) {
    mergerKeepsTheUnion<2>(seed);
    mergerKeepsTheUnion<3>(seed);
  }
}

// The function RegionBuilder stores for a region, read back through the runtime's evaluator,
// equals the brute-force minimum of weight + L1 distance over the weighted projections.
template <int K>
void regionFunctionMatchesBruteForce(uint32_t seed) {
  std::mt19937 rng(seed);
  eodmc::FunctionStore store;
  eodmc::RegionBuilder builder(store);
  const int height = 3;  // region of 8 voxels a side
  const int64_t size = 2 << height;
  int64_t lo[K];
  for (int b = 0; b < K; ++b) lo[b] = 2 * 8 * static_cast<int64_t>(rng() % 3);
  std::vector<eodmc::WeightedBox<K>> boxes;
  std::uniform_int_distribution<int64_t> pos(-4, 28), side(1, 5), weight(0, 8);
  for (int i = 0; i < 6; ++i) {
    eodmc::WeightedBox<K> w;
    for (int b = 0; b < K; ++b) w.lo[b] = 2 * pos(rng), w.hi[b] = w.lo[b] + 2 * side(rng);
    w.w = 2 * weight(rng);
    boxes.push_back(w);
  }
  const std::vector<eodmc::WeightedBox<K>> all = boxes;
  const eodmc::BuiltFunction fn = builder.build<K>(lo, size, boxes, kFar, nullptr);
  const eodm::detail::RegionTables T{store.cell1.data(),  store.cell1.size(), store.inner1.data(), store.inner1.size(),
                                     store.cell2.data(),  store.cell2.size(), store.inner2.data(), store.inner2.size()};
  std::uniform_real_distribution<double> u(0.0, size / 2.0);
  for (int q = 0; q < 400; ++q) {
    double v[2] = {u(rng), u(rng)};
    if (q % 3 == 0) v[0] = std::floor(v[0] * 2) / 2;  // half-grid points
    double want = eodm::detail::kInf;
    for (const auto& w : all) {
      double s = static_cast<double>(w.w);
      for (int b = 0; b < K; ++b) {
        const double x = 2.0 * v[b] + lo[b];
        s += std::max({0.0, w.lo[b] - x, x - w.hi[b]});
      }
      want = std::min(want, s);
    }
    double got;
    if constexpr (K == 1) got = eodm::detail::RegionFunction<1>::eval(T, fn.ref, v[0], size / 2.0, eodm::detail::kInf);
    else got = eodm::detail::RegionFunction<2>::eval(T, fn.ref, v[0], v[1], size / 2.0, eodm::detail::kInf);
    ASSERT_NEAR(got, want, 1e-9 * std::max(1.0, want)) << "seed " << seed << " at " << v[0] << ", " << v[1];
    ASSERT_LE(static_cast<double>(fn.min), want);
  }
}

TEST(RegionBuilder, StoredFunctionsMatchBruteForce) {
  for (uint32_t seed = 1; seed <= 30; ++seed) {
    regionFunctionMatchesBruteForce<1>(seed);
    regionFunctionMatchesBruteForce<2>(seed);
  }
}

struct Built {
  eodmc::CompiledMap image;
  eodmc::AlignedBytes bytes;
};

Built buildWith(const eodmc::NodeList& list, const eodmc::BuildOptions& options = {}) {
  Built b;
  b.image = eodmc::buildEodm(list, nullptr, options);
  b.bytes = eodmc::serialize(b.image);
  return b;
}

// Every voxel centre finds, through the runtime's index descent, the node whose place holds it.
TEST(LeafIndexBuilder, EveryVoxelFindsItsNode) {
  for (int d : {2, 3}) {
    for (uint32_t seed = 1; seed <= 6; ++seed) {
      std::mt19937 rng(seed);
      const int levels = d == 2 ? 6 : 5;
      const eodmc::NodeList list = eodm::test::randomBoxes(d, levels, 8, 9, rng);
      const Built b = buildWith(list);
      const eodm::Map map = eodm::Map::view(b.bytes.data(), b.bytes.size());
      const std::vector<eodmc::NodePlace>& places = b.image.places;
      for (uint64_t code = 0; code < (uint64_t{1} << (d * levels)); ++code) {
        uint32_t c[3] = {0, 0, 0};
        if (d == 2) eodm::morton::decode<2>(code, c);
        else eodm::morton::decode<3>(code, c);
        const double p[3] = {c[0] + 0.5, c[1] + 0.5, c[2] + 0.5};
        const auto it = std::upper_bound(places.begin(), places.end(), code,
                                         [](uint64_t x, const eodmc::NodePlace& np) { return x < np.code; });
        ASSERT_EQ(map.nodeAt(p), static_cast<uint64_t>(it - places.begin()) - 1) << "d " << d << " seed " << seed;
      }
    }
  }
}

// A small, cluttered extent in a large world (an atlas's tile in its world's frame, a crop of a
// large scan): the finest top grid the nodes would justify is past the readers' bound of
// format::kMaxGridBits, so the compiler stops at the bound, and the map opens and answers
// exactly as the brute force.
TEST(LeafIndexBuilder, ASmallExtentInALargeWorldStaysWithinTheReadersBound) {
  for (int d : {2, 3}) {
    std::mt19937 rng(40 + d);
    eodmc::NodeList list;
    list.dimension = d;
    list.levels = d == 2 ? 16 : 14;
    const uint32_t edge = d == 2 ? 256 : 48;
    for (int i = 0; i < (d == 2 ? 3000 : 2500); ++i) {
      uint32_t lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
      for (int a = 0; a < d; ++a) lo[a] = rng() % edge, hi[a] = lo[a] + 1;
      eodm::test::addBox(list, lo, hi);
    }
    list.extent = eodmc::Extent{{0, 0, 0}, {edge, edge, d == 2 ? 0u : edge}};
    const Built b = buildWith(list);
    const eodm::Map map = eodm::Map::view(b.bytes.data(), b.bytes.size());
    const auto& h = *reinterpret_cast<const eodm::format::Header*>(b.bytes.data());
    EXPECT_LE((h.topLevels + h.topLowerLevels) * d, eodm::format::kMaxGridBits) << d << "D";
    EXPECT_EQ(h.topLevels * d, eodm::format::kMaxGridBits / d * d) << d << "D: the bound, not below it";
    const eodm::test::Oracle oracle = eodm::test::oracleOf(list);
    for (int i = 0; i < 2000; ++i) {
      double p[3] = {0, 0, 0};
      for (int a = 0; a < d; ++a) p[a] = (rng() % (4 * edge)) / 4.0;
      ASSERT_EQ(map.distance(p), oracle.distance(p)) << d << "D at " << p[0] << " " << p[1] << " " << p[2];
      ASSERT_NEAR(map.distance(p, eodm::Metric::Euclidean), oracle.euclidean(p), 1e-9 * (1 + oracle.euclidean(p)));
    }
  }
}

// The writer hands on no map its reader refuses (compiled_map.cpp, serialize): an image whose top
// table is past format::kMaxGridBits, as a small extent in a large world made before the grid
// stopped at the bound, or whose voxel size is 0, is refused as it is serialized, in the words of
// the runtime's header check.
TEST(Serialize, AMapItsReaderWouldRefuseIsNeverHandedOn) {
  for (int d : {2, 3}) {
    std::mt19937 rng(60 + d);
    const int levels = eodm::format::kMaxGridBits / d + 1;
    const eodmc::CompiledMap honest = eodmc::buildEodm(eodm::test::randomBoxes(d, levels, 20, 8, rng));
    EXPECT_NO_THROW(eodmc::serialize(honest)) << d << "D";
    eodmc::CompiledMap pastTheBound = honest, noVoxel = honest;
    pastTheBound.topLevels = levels;
    noVoxel.voxelSize = 0;
    for (const auto& [image, expected] : {std::pair{&pastTheBound, "top table levels"}, std::pair{&noVoxel, "voxel size"}}) {
      try {
        eodmc::serialize(*image);
        ADD_FAILURE() << d << "D: serialized a map with bad " << expected;
      } catch (const eodm::Error& e) {
        EXPECT_NE(std::string(e.what()).find("the map being written"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      }
    }
  }
}

// Every TopLower byte is its cell's least L1 distance to a stored box, by brute force, in bound
// units and capped at 255; the grid is refined as far as format.md says.
TEST(LowerGridBuilder, EveryByteIsItsCellsDistance) {
  uint64_t between = 0;  // bytes strictly between 0 and 255: the test sees real distances
  for (int d : {2, 3}) {
    for (uint32_t seed = 1; seed <= 6; ++seed) {
      std::mt19937 rng(seed);
      const int levels = d == 2 ? 7 : 6;
      const Built b = buildWith(eodm::test::randomBoxes(d, levels, 3 + seed, 9, rng));
      const eodmc::CompiledMap& m = b.image;
      const uint64_t topCells = uint64_t{m.topDims[0]} * m.topDims[1] * m.topDims[2];
      const int k = m.topLowerLevels;
      ASSERT_EQ(m.topLower.size(), topCells << (d * k));
      EXPECT_LE(m.topLower.size(), std::min<uint64_t>(eodm::format::kTopLowerBudget, 8 * topCells));
      if (k < m.levels - m.topLevels) {
        EXPECT_GT(topCells << (d * (k + 1)), std::min<uint64_t>(eodm::format::kTopLowerBudget, 8 * topCells));
      }
      const int height = m.levels - m.topLevels - k;
      const size_t boxes = m.boxes.size() / (2 * d);
      for (uint64_t c = 0; c < m.topLower.size(); ++c) {
        int64_t lo[3] = {0, 0, 0};
        uint64_t r = c;
        for (int a = 0; a < d; ++a) {
          const uint64_t dims = uint64_t{m.topDims[a]} << k;
          lo[a] = static_cast<int64_t>(((uint64_t{m.topLo[a]} << k) + r % dims) << height);
          r /= dims;
        }
        int64_t least = int64_t{255} << m.boundShift;  // half voxels
        for (size_t i = 0; i < boxes; ++i) {
          int64_t gap = 0;
          for (int a = 0; a < d; ++a) {
            const int64_t blo = m.boxes[2 * d * i + a], bhi = m.boxes[2 * d * i + d + a];
            gap += 2 * std::max<int64_t>(0, std::max(blo - (lo[a] + (int64_t{1} << height)), lo[a] - bhi));
          }
          least = std::min(least, gap);
        }
        ASSERT_EQ(m.topLower[c], least >> m.boundShift) << "d " << d << " seed " << seed << " cell " << c;
        between += m.topLower[c] > 0 && m.topLower[c] < 255;
      }
    }
  }
  EXPECT_GT(between, 100u);
}

// The candidates of every listed node and brick, by brute force: they lie within the radius of
// docs/math.md §6, and every box within it is either kept or nowhere nearer than a kept one on
// the cell (§7). A list that lost its farthest needed box fails here even where no test point
// happens to need that box.
template <int D>
void listsAreTheBruteForceSets(const eodmc::NodeList& list, const eodmc::BuildOptions& options) {
  const Built b = buildWith(list, options);
  const eodmc::CompiledMap& m = b.image;
  const size_t boxCount = m.boxes.size() / (2 * D);
  std::vector<Box<D>> boxes(boxCount);
  for (size_t i = 0; i < boxCount; ++i)
    for (int a = 0; a < D; ++a) boxes[i].lo[a] = m.boxes[2 * D * i + a], boxes[i].hi[a] = m.boxes[2 * D * i + D + a];
  auto stored = [&](uint32_t at) {
    return std::set<uint32_t>(m.lists.begin() + at + 1, m.lists.begin() + at + 1 + m.lists[at]);
  };
  auto within = [&](const int64_t* lo, const int64_t* hi, int64_t radius) {
    std::set<uint32_t> s;
    for (uint32_t i = 0; i < boxCount; ++i)
      if (halfDistance<D>(lo, hi, boxes[i]) <= radius) s.insert(i);
    return s;
  };
  auto nearest = [&](const int64_t* p) {
    int64_t best = kFar;
    for (const Box<D>& x : boxes) best = std::min(best, halfDistance<D>(p, x));
    return best;
  };
  // Some kept box is nowhere farther than box x on the cell [lo, hi]. The distance to a box is a
  // sum of per-axis terms, so the largest difference over the cell is the sum of the per-axis
  // largest differences, here taken over every integer coordinate (the terms are linear between).
  auto covered = [&](const std::set<uint32_t>& kept, uint32_t x, const int64_t* lo, const int64_t* hi) {
    auto term = [](int64_t t, int32_t blo, int32_t bhi) { return std::max<int64_t>({0, 2 * blo - t, t - 2 * bhi}); };
    for (uint32_t k : kept) {
      int64_t worst = 0;
      for (int a = 0; a < D; ++a) {
        int64_t most = INT64_MIN;
        for (int64_t t = lo[a]; t <= hi[a]; t += 2)
          most = std::max(most, term(t, boxes[k].lo[a], boxes[k].hi[a]) - term(t, boxes[x].lo[a], boxes[x].hi[a]));
        worst += most;
      }
      if (worst <= 0) return true;
    }
    return false;
  };
  int checked = 0;
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const fmt::NodeRecord& r = m.nodes[n];
    uint32_t base[D];
    eodm::morton::decode<D>(m.places[n].code, base);
    const int64_t s = int64_t{1} << m.places[n].height;
    int64_t lo[D], hi[D];
    for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, hi[a] = lo[a] + 2 * s;
    if (r.kind() == fmt::NodeKind::List || r.kind() == fmt::NodeKind::Box) {
      const std::set<uint32_t> got = r.kind() == fmt::NodeKind::Box ? std::set<uint32_t>{r.item()} : stored(r.item());
      const int64_t dc = int64_t{r.centre} << m.boundShift;
      const std::set<uint32_t> set = within(lo, hi, dc + D * s);
      for (uint32_t k : got) ASSERT_TRUE(set.count(k)) << "node " << n << " lists a box beyond the radius";
      for (uint32_t x : set) ASSERT_TRUE(covered(got, x, lo, hi)) << "node " << n << " lost box " << x;
      // And no more: in the thinning's order (nearest over the cell first, then by index), no
      // kept box is one that a box kept before it is nowhere farther than (§7). A thinning that
      // kept ties, or dominated boxes, fails here though every answer stays exact.
      std::vector<std::pair<int64_t, uint32_t>> order;
      for (uint32_t k : got) order.push_back({halfDistance<D>(lo, hi, boxes[k]), k});
      std::sort(order.begin(), order.end());
      std::set<uint32_t> before;
      for (const auto& [near, k] : order) {
        ASSERT_FALSE(!before.empty() && covered(before, k, lo, hi)) << "node " << n << " keeps dominated box " << k;
        before.insert(k);
      }
      ++checked;
    } else if (r.kind() == fmt::NodeKind::Brick) {
      // A brick keeps, of each white voxel's brute-force set, the boxes no other box is nowhere
      // farther than on the voxel: for every box of the set some kept box is nowhere farther (the
      // distance of an integer box is affine on a unit voxel, so the voxel's corners decide).
      const fmt::Brick& brick = m.bricks[r.item()];
      const std::set<uint32_t> kept = stored(brick.list);
      std::set<uint32_t> any;
      for (uint32_t v = 0; v < 64; ++v) {
        if (brick.isBlack(v)) continue;
        uint32_t off[D];
        eodm::morton::decode<D>(v, off);
        int64_t vlo[D], vhi[D], c[D];
        for (int a = 0; a < D; ++a) vlo[a] = lo[a] + 2 * int64_t{off[a]}, vhi[a] = vlo[a] + 2, c[a] = vlo[a] + 1;
        const std::set<uint32_t> set = within(vlo, vhi, nearest(c) + D);
        any.insert(set.begin(), set.end());
        for (uint32_t x : set) ASSERT_TRUE(covered(kept, x, vlo, vhi)) << "brick " << r.item() << " voxel " << v << " lost box " << x;
      }
      for (uint32_t k : kept) ASSERT_TRUE(any.count(k)) << "brick " << r.item() << " lists a box no voxel needs";
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

// A leaf split where only some of its children have short lists: those children answer from
// their lists, the others from face functions of their own (unit_encoder.hpp). Short
// lists are made rare (at most 2 boxes) so that such splits are common, and every node of a
// split cell is asked at its corners, edge and face midpoints, centre and random points.
template <int D>
int partlySplitCellsAnswerExactly(uint32_t seed) {
  std::mt19937 rng(seed);
  const int levels = D == 2 ? 8 : 6;
  const eodmc::NodeList list = eodm::test::randomBoxes(D, levels, D == 2 ? 14 : 10, 5, rng);
  eodmc::BuildOptions options;
  options.maxListLength = 2;
  const Built b = buildWith(list, options);
  const eodm::Map map = eodm::Map::view(b.bytes.data(), b.bytes.size());
  const eodm::test::Oracle oracle = eodm::test::oracleOf(list);
  const eodmc::CompiledMap& m = b.image;
  // Cells (code of the parent, height + 1) holding a face leaf, and those holding a list leaf.
  std::set<std::pair<uint64_t, int>> withFaces, withLists;
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const int h = m.places[n].height;
    const std::pair<uint64_t, int> parent{m.places[n].code >> (D * (h + 1)), h + 1};
    if (m.nodes[n].kind() == fmt::NodeKind::Faces) withFaces.insert(parent);
    if (m.nodes[n].kind() == fmt::NodeKind::List || m.nodes[n].kind() == fmt::NodeKind::Box) withLists.insert(parent);
  }
  int split = 0;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const int h = m.places[n].height;
    const std::pair<uint64_t, int> parent{m.places[n].code >> (D * (h + 1)), h + 1};
    if (!withFaces.count(parent) || !withLists.count(parent)) continue;
    // Only cells that were one white leaf of the octree: no obstacle meets their interior.
    uint32_t cellBase[D];
    eodm::morton::decode<D>(parent.first << (D * parent.second), cellBase);
    const double cellSize = std::ldexp(1.0, parent.second);
    bool white = true;
    for (const eodm::test::OracleBox& o : oracle.boxes) {
      bool meets = true;
      for (int a = 0; a < D; ++a) meets &= o.lo[a] < cellBase[a] + cellSize && o.hi[a] > cellBase[a];
      white &= !meets;
    }
    if (!white) continue;
    ++split;
    uint32_t base[D];
    eodm::morton::decode<D>(m.places[n].code, base);
    const double size = std::ldexp(1.0, h);
    for (int k = 0; k < 40; ++k) {
      double p[3] = {0, 0, 0};
      for (int a = 0; a < D; ++a) {
        const int choice = k < 27 ? (k / (a == 0 ? 1 : a == 1 ? 3 : 9)) % 3 : 3;  // 0, 1/2, 1 of the edge, then random
        p[a] = base[a] + size * (choice == 3 ? unit(rng) : 0.5 * choice);
      }
      const double want = oracle.distance(p);
      EXPECT_NEAR(map.distance(p), want, 1e-9 * (1 + want)) << "seed " << seed << " node " << n;
      const eodm::Hit hit = map.closest(p);
      EXPECT_NEAR(hit.distance, want, 1e-9 * (1 + want)) << "seed " << seed << " node " << n;
      double gap = 0;
      for (int a = 0; a < D; ++a) gap += std::fabs(hit.point[a] - p[a]);
      EXPECT_NEAR(gap, want, 1e-9 * (1 + want)) << "closest point, seed " << seed << " node " << n;
    }
  }
  return split;
}

TEST(UnitEncoder, PartlySplitCellsAnswerExactly) {
  int split2 = 0, split3 = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    split2 += partlySplitCellsAnswerExactly<2>(seed);
    split3 += partlySplitCellsAnswerExactly<3>(seed);
  }
  EXPECT_GT(split2, 0) << "no cell with both list and face children in 2D";
  EXPECT_GT(split3, 0) << "no cell with both list and face children in 3D";
}

// A brick's per-voxel thinning (affine on a unit voxel) keeps exactly what the general §7
// thinning keeps, voxel by voxel: each voxel's §6 set visited nearest first, a box kept unless a
// kept one is nowhere farther on the voxel (checked here at every corner of the voxel).
template <int D>
void brickVoxelListsMatchTheGeneralThinning(uint32_t seed) {
  std::mt19937 rng(seed);
  constexpr int kEdge = eodmc::BrickVoxelLists<D>::kEdge;
  const std::vector<Box<D>> boxes = randomBoxList<D>(40, 24, rng);
  uint32_t base[D];
  for (int a = 0; a < D; ++a) base[a] = 4 * (rng() % 5);
  uint64_t black = 0;
  for (uint32_t v = 0; v < 64; ++v) {
    uint32_t off[D];
    eodm::morton::decode<D>(v, off);
    Box<D> voxel;
    for (int a = 0; a < D; ++a) voxel.lo[a] = static_cast<int32_t>(base[a] + off[a]), voxel.hi[a] = voxel.lo[a] + 1;
    for (const Box<D>& b : boxes) {
      bool inside = true;
      for (int a = 0; a < D; ++a) inside &= b.lo[a] <= voxel.lo[a] && voxel.hi[a] <= b.hi[a];
      if (inside) black |= uint64_t{1} << v;
    }
  }
  std::vector<uint32_t> all(boxes.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  eodmc::BrickVoxelLists<D> lists;
  std::vector<uint32_t> got;
  const int64_t lowest = lists.unite(base, black, all, boxes, kFar, got);
  std::set<uint32_t> want;
  int64_t wantLowest = kFar;
  for (uint32_t v = 0; v < 64; ++v) {
    if ((black >> v) & 1) continue;
    uint32_t off[D];
    eodm::morton::decode<D>(v, off);
    int64_t lo[D], hi[D], c[D];
    for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a] + off[a]}, hi[a] = lo[a] + 2, c[a] = lo[a] + 1;
    int64_t nearest = kFar;
    for (const Box<D>& b : boxes) nearest = std::min(nearest, halfDistance<D>(c, b));
    std::vector<std::pair<int64_t, uint32_t>> set;
    for (uint32_t i = 0; i < boxes.size(); ++i)
      if (halfDistance<D>(lo, hi, boxes[i]) <= nearest + D) set.push_back({halfDistance<D>(lo, hi, boxes[i]), i});
    std::sort(set.begin(), set.end());
    std::vector<uint32_t> kept;
    for (const auto& [gap, x] : set) {
      wantLowest = std::min(wantLowest, gap);
      bool dominated = false;
      for (uint32_t k : kept) {
        bool everywhere = true;  // at every corner of the voxel, box k is no farther than box x
        for (uint32_t corner = 0; corner < (1u << D) && everywhere; ++corner) {
          int64_t p[D];
          for (int a = 0; a < D; ++a) p[a] = lo[a] + 2 * ((corner >> a) & 1);
          everywhere = halfDistance<D>(p, boxes[k]) <= halfDistance<D>(p, boxes[x]);
        }
        dominated |= everywhere;
      }
      if (!dominated) kept.push_back(x);
    }
    want.insert(kept.begin(), kept.end());
  }
  EXPECT_EQ(std::set<uint32_t>(got.begin(), got.end()), want) << "seed " << seed;
  EXPECT_EQ(lowest, wantLowest) << "seed " << seed;
  static_assert(kEdge == (D == 2 ? 8 : 4));
}

TEST(BrickVoxelLists, KeepWhatTheGeneralThinningKeeps) {
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    brickVoxelListsMatchTheGeneralThinning<2>(seed);
    brickVoxelListsMatchTheGeneralThinning<3>(seed);
  }
}

// The Euclidean parts (docs/math.md §8), by brute force: for every node with one, every box
// that is nearer than F somewhere on the cell (F: the least over the list and its part of their
// farthest squared distance) has a box in the list or its part that is nowhere farther in L2.
// The difference of two squared distances is, per axis, piecewise quadratic with its largest
// value at a cell end or a box coordinate, all on the half-voxel grid: every half-voxel
// coordinate is tried.
template <int D>
void euclideanPartsAreSufficient(const eodmc::NodeList& list, const eodmc::BuildOptions& options, int& checked) {
  const Built b = buildWith(list, options);
  const eodmc::CompiledMap& m = b.image;
  const size_t boxCount = m.boxes.size() / (2 * D);
  auto term = [&](int64_t t, uint32_t box, int a) {
    return std::max<int64_t>({0, 2 * int64_t{m.boxes[2 * D * box + a]} - t, t - 2 * int64_t{m.boxes[2 * D * box + D + a]}});
  };
  auto candidatesAt = [&](uint64_t at, std::vector<uint32_t>& out) {
    out.assign(m.lists.begin() + at + 1, m.lists.begin() + at + 1 + m.lists[at]);
    const uint64_t part = at + 1 + m.lists[at];
    if (m.lists[part] == fmt::kNoEuclideanList) return false;
    out.insert(out.end(), m.lists.begin() + part + 1, m.lists.begin() + part + 1 + m.lists[part]);
    return true;
  };
  std::vector<uint32_t> cand;
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const fmt::NodeRecord& r = m.nodes[n];
    bool has = false;
    if (r.kind() == fmt::NodeKind::Box) cand = {r.item()}, has = true;
    if (r.kind() == fmt::NodeKind::List) has = candidatesAt(r.item(), cand);
    if (r.kind() == fmt::NodeKind::Brick) has = candidatesAt(m.bricks[r.item()].list, cand);
    if (!has) continue;
    uint32_t base[D];
    eodm::morton::decode<D>(m.places[n].code, base);
    int64_t lo[D], hi[D];
    for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, hi[a] = lo[a] + (int64_t{2} << m.places[n].height);
    auto nearSq = [&](uint32_t box) {
      int64_t s = 0;
      for (int a = 0; a < D; ++a) {
        const int64_t g = std::max<int64_t>({0, 2 * int64_t{m.boxes[2 * D * box + a]} - hi[a], lo[a] - 2 * int64_t{m.boxes[2 * D * box + D + a]}});
        s += g * g;
      }
      return s;
    };
    int64_t bound = INT64_MAX;
    for (uint32_t k : cand) {
      int64_t s = 0;
      for (int a = 0; a < D; ++a) {
        const int64_t g = std::max(term(lo[a], k, a), term(hi[a], k, a));
        s += g * g;
      }
      bound = std::min(bound, s);
    }
    // Box x is not needed on [plo, phi] (half voxels) when a candidate is nowhere farther there,
    // or, down to `depth` halvings of every axis, on each of its 2^D halves (each its own
    // candidate): the compiler's piecewise thinning, kPieceDepth = 2 in euclidean_lists.cpp.
    std::function<bool(uint32_t, const int64_t*, const int64_t*, int)> dominated = [&](uint32_t x, const int64_t* plo,
                                                                                         const int64_t* phi, int depth) {
      for (size_t i = 0; i < cand.size(); ++i) {
        int64_t worst = 0;
        for (int a = 0; a < D; ++a) {
          int64_t most = INT64_MIN;
          for (int64_t t = plo[a]; t <= phi[a]; ++t) {
            const int64_t gk = term(t, cand[i], a), gx = term(t, x, a);
            most = std::max(most, gk * gk - gx * gx);
          }
          worst += most;
        }
        if (worst <= 0) return true;
      }
      if (depth == 0 || phi[0] - plo[0] < 2) return false;
      for (int piece = 0; piece < (1 << D); ++piece) {
        int64_t qlo[D], qhi[D];
        for (int a = 0; a < D; ++a) {
          const int64_t mid = (plo[a] + phi[a]) / 2;
          qlo[a] = piece >> a & 1 ? mid : plo[a], qhi[a] = piece >> a & 1 ? phi[a] : mid;
        }
        if (!dominated(x, qlo, qhi, depth - 1)) return false;
      }
      return true;
    };
    for (uint32_t x = 0; x < boxCount; ++x) {
      if (nearSq(x) > bound) continue;
      ASSERT_TRUE(dominated(x, lo, hi, 2)) << "node " << n << " (kind " << int(r.kind()) << ") has no box as near as box " << x;
    }
    ++checked;
  }
}

TEST(CandidateLists, EuclideanPartsHoldANearestBox) {
  int checked = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(100 + seed);
    eodmc::BuildOptions options;
    options.maxListLength = 40;
    euclideanPartsAreSufficient<2>(eodm::test::randomBoxes(2, 6, 14, 9, rng), options, checked);
    euclideanPartsAreSufficient<3>(eodm::test::randomBoxes(3, 5, 10, 7, rng), options, checked);
    options = eodmc::BuildOptions{};  // the default mix, bricks and mixed cells included
    euclideanPartsAreSufficient<3>(eodm::test::randomBoxes(3, 6, 30, 3, rng), options, checked);
  }
  EXPECT_GT(checked, 500);
}

TEST(CandidateLists, AreTheBruteForceSets) {
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(seed);
    eodmc::BuildOptions options;
    options.maxListLength = 40;
    listsAreTheBruteForceSets<2>(eodm::test::randomBoxes(2, 6, 14, 9, rng), options);
    listsAreTheBruteForceSets<3>(eodm::test::randomBoxes(3, 5, 10, 7, rng), options);
  }
}

// Adversarial points: for every list node, each box near the edge of its §6 radius (within one
// voxel of it) that is the strict nearest box at some corner of the node is asked for there. A
// radius shrunk by as little as a voxel loses such a box and the answer at that corner.
template <int D>
int edgeOfTheRadiusIsExact(const eodmc::NodeList& list, const eodmc::BuildOptions& options) {
  const Built b = buildWith(list, options);
  const eodmc::CompiledMap& m = b.image;
  const eodm::Map map = eodm::Map::view(b.bytes.data(), b.bytes.size());
  const eodm::test::Oracle oracle = eodm::test::oracleOf(list);
  const size_t boxCount = m.boxes.size() / (2 * D);
  auto box = [&](size_t i) {
    Box<D> x;
    for (int a = 0; a < D; ++a) x.lo[a] = m.boxes[2 * D * i + a], x.hi[a] = m.boxes[2 * D * i + D + a];
    return x;
  };
  int asked = 0;
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    const fmt::NodeRecord& r = m.nodes[n];
    if (r.kind() != fmt::NodeKind::List && r.kind() != fmt::NodeKind::Box) continue;
    uint32_t base[D];
    eodm::morton::decode<D>(m.places[n].code, base);
    const int64_t s = int64_t{1} << m.places[n].height;
    int64_t lo[D], hi[D];
    for (int a = 0; a < D; ++a) lo[a] = 2 * int64_t{base[a]}, hi[a] = lo[a] + 2 * s;
    const int64_t radius = (int64_t{r.centre} << m.boundShift) + D * s;
    for (size_t i = 0; i < boxCount; ++i) {
      const int64_t d = halfDistance<D>(lo, hi, box(i));
      if (d > radius || d < radius - 2) continue;
      for (uint32_t corner = 0; corner < (1u << D); ++corner) {
        int64_t p[D];
        for (int a = 0; a < D; ++a) p[a] = ((corner >> a) & 1) ? hi[a] : lo[a];
        const int64_t mine = halfDistance<D>(p, box(i));
        bool strict = true;
        for (size_t j = 0; j < boxCount && strict; ++j) strict = j == i || halfDistance<D>(p, box(j)) > mine;
        if (!strict) continue;
        double q[3] = {0, 0, 0};
        for (int a = 0; a < D; ++a) q[a] = 0.5 * static_cast<double>(p[a]);
        EXPECT_DOUBLE_EQ(map.distance(q), oracle.distance(q)) << "node " << n << " corner " << corner;
        ++asked;
      }
    }
  }
  return asked;
}

TEST(CandidateLists, BoxesAtTheEdgeOfTheRadiusAreKept) {
  int asked = 0;
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(100 + seed);
    // With mixed cells a small world is a few large list nodes; without, many small ones.
    for (int mixed : {0, 3}) {
      eodmc::BuildOptions options;
      options.maxMixedLevels = mixed;
      asked += edgeOfTheRadiusIsExact<2>(eodm::test::randomBoxes(2, 6, 6, 5, rng), options);
      asked += edgeOfTheRadiusIsExact<3>(eodm::test::randomBoxes(3, 5, 5, 4, rng), options);
    }
  }
  EXPECT_GT(asked, 0) << "no map had a box at the edge of a list's radius";
}

// The pieces the encoding is split into are absorbed in order: any thread count writes the
// same bytes.
TEST(ParallelEncoding, AnyThreadCountWritesTheSameFile) {
  std::mt19937 rng(5);
  const eodmc::NodeList list = eodm::test::randomBoxes(3, 8, 1500, 9, rng);
  for (int mixed : {0, 3}) {  // pieces end at the boundaries of the cells that may become mixed nodes
    eodmc::BuildOptions options;
    options.maxMixedLevels = mixed;
    options.threads = 1;
    const Built one = buildWith(list, options);
    if (mixed == 0) {
      ASSERT_GT(one.image.nodes.size(), 3 * 4096u) << "the map must span several pieces";
    }
    for (int threads : {2, 3, 8}) {
      options.threads = threads;
      const Built many = buildWith(list, options);
      ASSERT_EQ(many.bytes.size(), one.bytes.size()) << threads << " threads, mixed " << mixed;
      EXPECT_EQ(std::memcmp(many.bytes.data(), one.bytes.data(), one.bytes.size()), 0) << threads << " threads";
    }
  }
}

}  // namespace
