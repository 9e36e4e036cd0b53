// libFuzzer target for the runtime: whatever the bytes, eodm::Map::view either throws
// eodm::Error or gives a map on which no query reads outside the buffer, loops without end or
// breaks the API's own promises about points outside the world.
//
// Each input is tried twice: as it is, and (when it is at least a header long) with every
// section checksum and then the header checksum recomputed, so that mutations get past the
// CRC-32C checks into the header field checks, Verify::Full's index checks and the query path.
// Each version is opened with Verify::Header and, on its own copy, Verify::Full, and asked
// distance, check (several radii), collides and closest at fixed points (corners, centre,
// boundary, just outside, NaN and infinite coordinates) and at points drawn from the input's
// bytes. See docs/fuzzing.md.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"

#define FUZZ_TARGET "map_fuzzer"
#include "fuzz_check.hpp"

namespace {

namespace fmt = eodm::format;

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

// A buffer of exactly `size` bytes (so ASan sees any read past its end), 8-byte aligned.
std::unique_ptr<unsigned char[]> copyOf(const uint8_t* data, size_t size) {
  std::unique_ptr<unsigned char[]> b(new unsigned char[size == 0 ? 1 : size]);
  if (size > 0) std::memcpy(b.get(), data, size);
  FUZZ_CHECK(reinterpret_cast<uintptr_t>(b.get()) % 8 == 0, "the fuzzer's buffer is not 8-byte aligned");
  return b;
}

// Recomputes the checksum of every section that lies inside the buffer, then the header's.
void fixChecksums(unsigned char* b, size_t size) {
  fmt::Header h;
  std::memcpy(&h, b, sizeof h);
  for (fmt::SectionEntry& s : h.sections)
    if (s.offset <= size && s.size <= size - s.offset) s.crc32c = eodm::crc32c::compute(b + s.offset, s.size);
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  std::memcpy(b, &h, sizeof h);
}

using Point = std::array<double, 3>;

// The fixed points of interest and some drawn from the input, in world units.
std::vector<Point> queryPoints(const eodm::Map& map, uint64_t seed) {
  const int d = map.dimension();
  const double* o = map.origin();
  const double s = map.voxelSize();
  const double n = std::ldexp(1.0, map.levels());
  const double w = s * n;
  std::vector<Point> pts;
  auto at = [&](double fx, double fy, double fz) {  // fractions of the world
    pts.push_back({o[0] + w * fx, o[1] + w * fy, d == 3 ? o[2] + w * fz : 0.0});
  };
  for (int c = 0; c < (1 << d); ++c) at(c & 1, (c >> 1) & 1, (c >> 2) & 1);  // corners
  at(0.5, 0.5, 0.5);                                                           // centre
  for (int a = 0; a < d; ++a)
    for (double f : {0.0, 1.0}) {  // face centres, and just outside and inside them
      Point p = {o[0] + w / 2, o[1] + w / 2, d == 3 ? o[2] + w / 2 : 0.0};
      p[a] = o[a] + w * f;
      pts.push_back(p);
      p[a] = std::nextafter(p[a], f == 0.0 ? -kInf : kInf);
      pts.push_back(p);
      p[a] = f == 0.0 ? o[a] - s * 0.5 : o[a] + w + s * 0.5;
      pts.push_back(p);
      p[a] = std::nextafter(o[a] + w * f, f == 0.0 ? kInf : -kInf);
      pts.push_back(p);
    }
  for (double bad : {kNaN, kInf, -kInf, 1e300})
    for (int a = 0; a < d; ++a) {
      Point p = {o[0] + w / 3, o[1] + w / 3, d == 3 ? o[2] + w / 3 : 0.0};
      p[a] = bad;
      pts.push_back(p);
    }
  for (int k = -2; k <= 2; ++k) at(0.5 + k / (2.0 * n), 0.5 - k / (2.0 * n), 0.5 + k / n);  // half-voxel grid

  Rng rng{seed};
  for (int i = 0; i < 24; ++i) {
    Point p = {0, 0, 0};
    const uint64_t kind = rng.next() % 6;
    for (int a = 0; a < d; ++a) {
      double v = rng.unit() * n;  // voxels
      if (kind == 1) v = std::floor(v);                                    // voxel corners
      if (kind == 2) v = std::floor(2 * v) / 2;                            // half-voxel grid
      if (kind == 3 && rng.next() % 2) v = (rng.next() % 2) ? n : 0.0;     // the boundary
      if (kind == 4) v = rng.unit() * (n + 2) - 1;                         // some just outside
      p[a] = o[a] + s * v;
      if (kind == 5) {  // any bit pattern at all: NaN, infinities, denormals, huge
        const uint64_t bits = rng.next();
        std::memcpy(&p[a], &bits, sizeof bits);
        if (rng.next() % 2) p[a] = o[a] + s * std::floor(rng.unit() * n);
      }
    }
    pts.push_back(p);
  }
  return pts;
}

struct Answers {
  std::vector<double> values;
  void add(double v) { values.push_back(v); }
};

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// Every query at every point; the API's promises about outside points and the shape of closest()'s
// node are checked, and the answers are recorded (the same bytes must give the same answers
// however they were opened). A damaged file may give wrong answers, so nothing is checked
// against the distance itself; after Verify::Full the leaves tile the world, so closest()'s node
// lies in it.
Answers queryAll(const eodm::Map& map, uint64_t seed, bool verified) {
  static const double kRadii[] = {-1.0, 0.0, 1e-9, 0.25, 0.5, 1.0, 1.5, 3.0, 17.25, 1e6, kInf, kNaN};
  Answers out;
  const uint64_t world = uint64_t{1} << (map.dimension() * map.levels());
  for (const Point& p : queryPoints(map, seed)) {
    const double d = map.distance(p.data());
    const bool outside = std::isnan(d);
    out.add(d);
    for (double r : kRadii) {
      const double rw = r * map.voxelSize();
      const eodm::Status s = map.check(p.data(), rw);
      FUZZ_CHECK((s == eodm::Status::Outside) == outside, "check() is Outside exactly where distance() is NaN");
      out.add(static_cast<double>(s));
    }
    FUZZ_CHECK(map.collides(p.data(), kNaN) || !outside, "collides() outside the world");
    const eodm::Hit h = map.closest(p.data());
    FUZZ_CHECK(same(h.distance, d), "closest().distance is distance()");
    if (outside) FUZZ_CHECK(h.status == eodm::Status::Outside && !h.found(), "closest() outside the world");
    if (h.found()) {
      FUZZ_CHECK(h.depth <= map.levels(), "closest() names a node no deeper than the levels");
      FUZZ_CHECK(!verified || h.morton < world, "closest() names a node of the world");
      FUZZ_CHECK(map.locationalCode(h.morton, h.depth).size() == static_cast<size_t>(h.depth),
                 "a locational code has depth digits");
    }
    out.add(h.distance);
    out.add(static_cast<double>(h.morton));
    out.add(h.depth);
    // The Euclidean calls walk the box tree: the same promises.
    const double e = map.distance(p.data(), eodm::Metric::Euclidean);
    FUZZ_CHECK(std::isnan(e) == outside, "the Euclidean distance is NaN exactly outside");
    for (double r : kRadii) {
      const eodm::Status s = map.check(p.data(), r * map.voxelSize(), eodm::Metric::Euclidean);
      FUZZ_CHECK((s == eodm::Status::Outside) == outside, "Euclidean check() is Outside exactly outside");
      out.add(static_cast<double>(s));
    }
    const eodm::Hit eh = map.closest(p.data(), eodm::Metric::Euclidean);
    FUZZ_CHECK(same(eh.distance, e), "Euclidean closest().distance is distance()");
    FUZZ_CHECK(eh.depth <= map.levels(), "Euclidean closest() names a node no deeper than the levels");
    double g[3];
    map.gradient(p.data(), eodm::Metric::Euclidean, g);
    out.add(e);
    // The signed distance searches the octree for free space, bounded by the file: the same
    // promises, and never positive where the distance is 0.
    for (eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean}) {
      const double sd = map.signedDistance(p.data(), metric);
      FUZZ_CHECK(std::isnan(sd) == outside, "the signed distance is NaN exactly outside");
      FUZZ_CHECK(!(sd > 0) || map.distance(p.data(), metric) > 0, "positive signed distance only off obstacles");
      map.gradient(p.data(), metric, g);
      out.add(sd);
    }
  }
  // Motions between consecutive points: bounded walks whatever the bytes, and t in [0, 1] (a
  // damaged file may make collides() and firstContact() disagree).
  const std::vector<Point> pts = queryPoints(map, seed);
  for (size_t i = 0; i + 1 < pts.size(); i += 2)
    for (eodm::Metric metric : {eodm::Metric::L1, eodm::Metric::Euclidean})
      for (double r : {0.0, 0.5, 2.0}) {
        const eodm::Motion m = map.firstContact(pts[i].data(), pts[i + 1].data(), r * map.voxelSize(), metric);
        FUZZ_CHECK(m.status == eodm::Status::Free ? std::isnan(m.t) : (m.t >= 0 && m.t <= 1), "a motion's t is in [0, 1]");
        map.collides(pts[i].data(), pts[i + 1].data(), r * map.voxelSize(), metric);
        out.add(static_cast<double>(m.status));
        out.add(m.t);
      }
  return out;
}

// Opens `size` bytes with Verify::Header and, on a fresh copy, Verify::Full, and queries both.
void tryBytes(const unsigned char* bytes, size_t size, uint64_t seed) {
  const std::unique_ptr<unsigned char[]> header = copyOf(bytes, size);
  Answers first;
  bool opened = false;
  try {
    const eodm::Map map = eodm::Map::view(header.get(), size, eodm::OpenOptions{eodm::Verify::Header});
    first = queryAll(map, seed, false);
    opened = true;
  } catch (const eodm::Error&) {
  }
  const std::unique_ptr<unsigned char[]> full = copyOf(bytes, size);
  try {
    const eodm::Map map = eodm::Map::view(full.get(), size, eodm::OpenOptions{eodm::Verify::Full});
    FUZZ_CHECK(opened, "Verify::Full accepted bytes that Verify::Header refused");
    const Answers second = queryAll(map, seed, true);
    FUZZ_CHECK(second.values.size() == first.values.size(), "the same bytes give the same queries");
    for (size_t i = 0; i < second.values.size(); ++i)
      FUZZ_CHECK(same(first.values[i], second.values[i]), "the same bytes give the same answers");
  } catch (const eodm::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const uint64_t seed = (uint64_t{eodm::crc32c::compute(data, size)} << 32) | size;
  tryBytes(data, size, seed);
  if (size >= fmt::kHeaderSize) {
    const std::unique_ptr<unsigned char[]> fixed = copyOf(data, size);
    fixChecksums(fixed.get(), size);
    if (std::memcmp(fixed.get(), data, fmt::kHeaderSize) != 0) tryBytes(fixed.get(), size, seed);
  }
  return 0;
}
