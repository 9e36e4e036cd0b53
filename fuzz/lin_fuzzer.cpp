// libFuzzer target for the compiler's front end: the .lin reader must turn any bytes
// into a NodeList or an eodmc::InputError, never crash, hang or throw anything else; and what it
// accepts must compile into a map that verifies and answers exactly.
//
// The bytes are read in both level conventions (depth, height). A list that parses must be well
// formed (every node inside the world, aligned to its size). When it is small enough to build
// quickly (levels <= 8, at most 2000 nodes, at most kMaxLeaves canonical leaves), it is compiled
// with buildOctree and buildEodm (faces only or the default mix, chosen by the input), opened
// with Verify::Full, and distance, collides and closest at a few points are checked against the
// brute-force oracle of tests/support/oracle.hpp. Any disagreement traps. See docs/fuzzing.md.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm_builder.hpp"
#include "lin_reader.hpp"
#include "compiled_map.hpp"
#include "octree.hpp"
#include "oracle.hpp"

#define FUZZ_TARGET "lin_fuzzer"
#include "fuzz_check.hpp"
#include "eodmc/input_error.hpp"

namespace {

constexpr int kMaxLevels = 8;
constexpr size_t kMaxNodes = 2000;
constexpr size_t kMaxLeaves = 20000;  // keeps one build well under a second under ASan


bool near(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b));
}

void checkList(const eodmc::NodeList& list) {
  FUZZ_CHECK(list.dimension == 2 || list.dimension == 3, "dimension 2 or 3");
  FUZZ_CHECK(list.levels >= 1 && list.levels <= 16, "levels 1..16");
  const uint64_t world = uint64_t{1} << (list.dimension * list.levels);
  for (const eodmc::BlackNode& n : list.nodes) {
    FUZZ_CHECK(n.depth >= 0 && n.depth <= list.levels, "a node's depth is 0..levels");
    FUZZ_CHECK(n.morton < world, "a node lies inside the world");
    FUZZ_CHECK(n.morton % (uint64_t{1} << (list.dimension * (list.levels - n.depth))) == 0,
               "a node is aligned to its size");
  }
}

void buildAndCheck(const eodmc::NodeList& list, uint32_t seed) {
  const eodmc::LeafSet leaves = eodmc::buildOctree(list);
  if (leaves.leaves.size() > kMaxLeaves) return;
  eodmc::BuildOptions options;
  if (seed & 1) options.maxListLength = 0;  // face functions everywhere
  const eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(leaves, list, nullptr, options));
  try {
    const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size(), eodm::OpenOptions{eodm::Verify::Full});
    const eodm::test::Oracle oracle = eodm::test::oracleOf(list);
    std::mt19937 rng(seed);
    auto points = eodm::test::queryPoints(leaves, 8, rng);
    const double n = std::ldexp(1.0, list.levels);
    points.push_back({0, 0, 0});
    points.push_back({n, n, list.dimension == 3 ? n : 0});
    points.push_back({n / 2, n / 2, list.dimension == 3 ? n / 2 : 0});
    for (const auto& p : points) {
      const double got = map.distance(p.data());
      // Outside the list's extent (closed) the map has no answer: NaN, and outside for check().
      bool outside = false;
      for (int a = 0; a < list.dimension; ++a) {
        const double lo = list.extent ? list.extent->lo[a] : 0, hi = list.extent ? list.extent->hi[a] : n;
        outside = outside || p[a] < lo || p[a] > hi;
      }
      if (outside) {
        FUZZ_CHECK(std::isnan(got), "distance() is NaN outside the extent");
        FUZZ_CHECK(map.check(p.data(), 1.0) == eodm::Status::Outside, "check() is Outside outside the extent");
        continue;
      }
      const double expect = oracle.distance(p.data());
      if (!near(got, expect)) {
        std::fprintf(stderr, "lin_fuzzer: distance at (%.17g, %.17g, %.17g) = %.17g, oracle %.17g\n", p[0], p[1],
                     p[2], got, expect);
        FUZZ_CHECK(false, "distance() agrees with the oracle");
      }
      if (std::isinf(expect)) {
        FUZZ_CHECK(!map.collides(p.data(), 1e9), "nothing collides in an empty world");
        FUZZ_CHECK(!map.closest(p.data()).found(), "closest() finds no node in an empty world");
        continue;
      }
      FUZZ_CHECK(map.collides(p.data(), expect * (1 + 1e-9) + 1e-9), "collides() just beyond the distance");
      const double below = expect * (1 - 1e-9) - 1e-9;
      if (below >= 0) FUZZ_CHECK(!map.collides(p.data(), below), "no collision just within the distance");
      const eodm::Hit h = map.closest(p.data());
      FUZZ_CHECK(h.found() && near(h.distance, expect), "closest() finds a node at the distance");
    }
  } catch (const eodm::Error& e) {
    std::fprintf(stderr, "lin_fuzzer: a freshly built map does not verify: %s\n", e.what());
    FUZZ_CHECK(false, "a built map passes Verify::Full");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const uint32_t seed = eodm::crc32c::compute(data, size);
  for (eodmc::LevelConvention convention : {eodmc::LevelConvention::Depth, eodmc::LevelConvention::Height}) {
    eodmc::NodeList list;
    try {
      std::istringstream in(text);
      list = eodmc::LinReader(convention).read(in, "fuzz.lin");
    } catch (const eodmc::InputError&) {
      continue;  // anything else thrown escapes and is reported as a crash
    }
    checkList(list);
    if (list.levels <= kMaxLevels && list.nodes.size() <= kMaxNodes)
      buildAndCheck(list, convention == eodmc::LevelConvention::Depth ? seed : ~seed);
  }
  return 0;
}
