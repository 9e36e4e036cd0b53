// Inputs the fuzzers of fuzz/ found (docs/fuzzing.md), rebuilt from a fresh map by the damage
// that made them fail, so that they hold for any layout. Each .eodm input is opened as the
// fuzzer opened it (checksums recomputed, as the fuzzer's second pass does), with Verify::Header
// and Verify::Full, and then asked every query on a grid of points and outside the world, in a
// child process with a time limit: no crash, no hang, and under -DEODM_SANITIZE=ON (where these
// tests mean the most) no sanitizer report.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm_builder.hpp"
#include "compiled_map.hpp"
#include "oracle.hpp"

namespace {

namespace fmt = eodm::format;

// Every query on a grid of points over the world and a little beyond it, check() at
// several radii, and at points just outside the world or not numbers at all.
void queryEverywhere(const eodm::Map& map) {
  const int d = map.dimension();
  const double n = std::ldexp(1.0, map.levels());
  const double step = std::max(0.5, n / 16);
  const double* o = map.origin();
  const double s = map.voxelSize();
  std::vector<std::array<double, 3>> points;
  for (double x = -step; x <= n + step; x += step)
    for (double y = -step; y <= n + step; y += step)
      for (double z = d == 3 ? -step : 0; z <= (d == 3 ? n + step : 0); z += step)
        points.push_back({o[0] + s * x, o[1] + s * y, d == 3 ? o[2] + s * z : 0.0});
  points.push_back({std::numeric_limits<double>::quiet_NaN(), o[1], o[2]});
  points.push_back({o[0], std::numeric_limits<double>::infinity(), o[2]});
  for (const auto& p : points) {
    const double dist = map.distance(p.data());
    for (double r : {0.0, 0.5, 1.0, 3.0, 1e9}) {
      const eodm::Status st = map.check(p.data(), r * s);
      EXPECT_EQ(st == eodm::Status::Outside, std::isnan(dist));
    }
    const eodm::Hit h = map.closest(p.data());
    EXPECT_TRUE(std::isnan(dist) ? std::isnan(h.distance) : h.distance == dist);
    EXPECT_LE(h.depth, map.levels());
    const double e = map.distance(p.data(), eodm::Metric::Euclidean);
    EXPECT_EQ(std::isnan(e), std::isnan(dist));
    for (double r : {0.0, 1.0, 1e9})
      EXPECT_EQ(map.check(p.data(), r * s, eodm::Metric::Euclidean) == eodm::Status::Outside, std::isnan(dist));
    const eodm::Hit eh = map.closest(p.data(), eodm::Metric::Euclidean);
    EXPECT_LE(eh.depth, map.levels());
    double g[3];
    map.gradient(p.data(), eodm::Metric::Euclidean, g);
  }
}

// Opens `bytes` both ways and queries everywhere; false when it did not open with
// Verify::Header.
bool openAndQuery(const unsigned char* bytes, size_t size) {
  bool opened = false;
  for (eodm::Verify verify : {eodm::Verify::Header, eodm::Verify::Full}) {
    eodmc::AlignedBytes copy(size);
    std::memcpy(copy.data(), bytes, size);
    try {
      const eodm::Map map = eodm::Map::view(copy.data(), copy.size(), eodm::OpenOptions{verify});
      opened |= verify == eodm::Verify::Header;
      queryEverywhere(map);
    } catch (const eodm::Error&) {
    }
  }
  return opened;
}

// openAndQuery in a child process killed after a minute, so that a query that never ends fails
// the test instead of hanging the suite. The child's own failures are reported on its output.
bool opensAndAnswersInTime(const unsigned char* bytes, size_t size) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::alarm(60);
    const bool opened = openAndQuery(bytes, size);
    ::_exit(opened && !::testing::Test::HasFailure() ? 0 : 1);
  }
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) != pid) return false;
  if (WIFSIGNALED(status)) ADD_FAILURE() << "killed by signal " << WTERMSIG(status) << " (SIGALRM: out of time)";
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// Writes `h` back into `bytes` with its checksum recomputed.
void rewriteHeader(eodmc::AlignedBytes& bytes, fmt::Header& h) {
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  std::memcpy(bytes.data(), &h, sizeof h);
}

// closest() searching for ever (map_fuzzer timeout, found on format 1 and rebuilt here for any
// layout): a tiny map with levels raised to 16 and every node's centre bound set high, checksums
// recomputed. The top cells now each cover a huge part of the world but still name small nodes,
// so the search for the black node within the (large) distance would split every node down to
// single voxels, ~10^13 of them, unless it is bounded by the file.
TEST(FuzzRegression, SmallNodesInAHugeWorld) {
  for (int d : {2, 3}) {
    SCOPED_TRACE(d);
    std::mt19937 rng(12);
    const eodmc::NodeList list = eodm::test::randomBoxes(d, 3, 2, 2, rng);
    eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
    fmt::Header h;
    std::memcpy(&h, bytes.data(), sizeof h);
    h.levels = 16;
    fmt::SectionEntry& nodes = h.sections[static_cast<uint32_t>(fmt::SectionId::Nodes) - 1];
    fmt::NodeRecord* r = reinterpret_cast<fmt::NodeRecord*>(bytes.data() + nodes.offset);
    for (uint64_t i = 0; i < h.nodeCount; ++i) r[i].centre = 0x4000;
    nodes.crc32c = eodm::crc32c::compute(bytes.data() + nodes.offset, nodes.size);
    rewriteHeader(bytes, h);
    EXPECT_TRUE(opensAndAnswersInTime(bytes.data(), bytes.size()));
  }
}

// map_fuzzer on format 2.2: every stored face's axis set past the map's dimension (face 7), so
// that closest() steps through a face that names no axis. Faces are clamped to the last axis
// where they are evaluated, and the face closest() steps through must be the one evaluated.
TEST(FuzzRegression, FacesPastTheLastAxis) {
  for (int d : {2, 3}) {
    SCOPED_TRACE(d);
    std::mt19937 rng(13);
    eodmc::BuildOptions faces;
    faces.maxListLength = 0;  // faces everywhere
    const eodmc::NodeList list = eodm::test::randomBoxes(d, 4, 3, 4, rng);
    eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list, nullptr, faces));
    fmt::Header h;
    std::memcpy(&h, bytes.data(), sizeof h);
    fmt::SectionEntry& entries = h.sections[static_cast<uint32_t>(fmt::SectionId::Faces) - 1];
    ASSERT_GT(entries.size, 0u);
    fmt::FaceEntry* f = reinterpret_cast<fmt::FaceEntry*>(bytes.data() + entries.offset);
    for (uint64_t i = 0; i < entries.size / sizeof(fmt::FaceEntry); ++i) f[i].bits |= 7u;
    entries.crc32c = eodm::crc32c::compute(bytes.data() + entries.offset, entries.size);
    rewriteHeader(bytes, h);
    EXPECT_TRUE(opensAndAnswersInTime(bytes.data(), bytes.size()));
  }
}

// map_fuzzer, 1 again, independent of the leaf layout: freshly built 2D and 3D maps with every
// obstacle box moved below the world (y = -2^25..0), so that every listed box is one.
TEST(FuzzRegression, BoxesOutsideTheWorld) {
  for (int d : {2, 3}) {
    SCOPED_TRACE(d);
    std::mt19937 rng(11);
    const eodmc::NodeList list = eodm::test::randomBoxes(d, 3, 3, 3, rng);
    eodmc::AlignedBytes bytes = eodmc::serialize(eodmc::buildEodm(list));
    fmt::Header h;
    std::memcpy(&h, bytes.data(), sizeof h);
    fmt::SectionEntry& boxes = h.sections[static_cast<uint32_t>(fmt::SectionId::Boxes) - 1];
    ASSERT_GT(boxes.size, 0u);
    int32_t* box = reinterpret_cast<int32_t*>(bytes.data() + boxes.offset);
    for (uint64_t i = 0; i < boxes.size / (8 * d); ++i, box += 2 * d) {
      box[1] = -(1 << 25);  // lo y
      box[d + 1] = 0;       // hi y
    }
    boxes.crc32c = eodm::crc32c::compute(bytes.data() + boxes.offset, boxes.size);
    rewriteHeader(bytes, h);
    EXPECT_TRUE(opensAndAnswersInTime(bytes.data(), bytes.size()));
  }
}

}  // namespace
