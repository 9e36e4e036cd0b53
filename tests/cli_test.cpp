// The eodmc binary end to end: malformed inputs fail cleanly (message naming file:line, no
// output file, no temporary left behind), and build -> info -> query gives the oracle's answers.
#include <gtest/gtest.h>
#include <png.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/crc32c.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "lin_reader.hpp"
#include "atlas_files.hpp"
#include "eodmc_runner.hpp"
#include "hollow_world_map.hpp"
#include "lin_cases.hpp"
#include "oracle.hpp"
#ifndef EODM_MAPS_DIR
#error "EODM_MAPS_DIR must name the bundled maps/ directory"
#endif

namespace {

namespace fs = std::filesystem;

using Result = eodm::test::RunResult;
using eodm::test::contains;

std::string slurp(const fs::path& path) { return eodm::test::slurpFile(path); }

void spit(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> splitCsv(const std::string& row) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(row);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!row.empty() && row.back() == ',') fields.push_back("");
  return fields;
}

// Each test gets a scratch directory: `in/` for inputs, `out/` for outputs (checked to hold
// nothing unexpected afterwards) and the captured streams beside them.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_.path();
    fs::create_directory(dir_ / "in");
    fs::create_directory(dir_ / "out");
  }

  fs::path in(const std::string& name) const { return dir_ / "in" / name; }
  fs::path out(const std::string& name) const { return dir_ / "out" / name; }

  fs::path writeInput(const std::string& name, const std::string& text) const {
    spit(in(name), text);
    return in(name);
  }

  // Runs eodmc with `args` (already quoted where needed), stdin from `stdinFile` or /dev/null.
  Result run(const std::string& args, const fs::path& stdinFile = "/dev/null") const {
    return scratch_.eodmc(args, stdinFile);
  }

  static std::string quote(const std::string& s) { return eodm::test::quote(s); }

  std::vector<std::string> outputFiles() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_ / "out")) names.push_back(e.path().filename().string());
    return names;
  }

  // Compiles `lin` into out/<name>.eodm and returns its path.
  fs::path build(const std::string& name, const std::string& lin) {
    const fs::path src = writeInput(name + ".lin", lin);
    const fs::path dst = out(name + ".eodm");
    const Result r = run("build " + quote(src) + " -o " + quote(dst));
    EXPECT_EQ(r.status, 0) << r.err;
    return dst;
  }

  eodm::test::ScratchDir scratch_;
  fs::path dir_;
};

// A 16x16 quadtree: the thesis node 2301, the bottom-left quarter's first quadrant, and the
// top-right quadrant of the top-right quarter.
const char* const k2D = "4\n16 16 0\n2301 4\n0 2\n33 2\n";
// An 8x8x8 octree: the voxel at (5,5,5) (digits 7, 0, 7) and the block x,y,z in [0,2).
const char* const k3D = "3\n8 8 8\n707 3\n0 2\n";

eodm::test::Oracle oracleOf(const std::string& lin) {
  std::istringstream in(lin);
  return eodm::test::oracleOf(eodmc::LinReader().read(in, "oracle"));
}

// The box of the node a query row names: `lc` (root digit first) and `depth`.
eodm::test::OracleBox nodeBox(const std::string& lc, int depth, int d, int levels) {
  eodm::test::OracleBox b{};
  const double size = std::ldexp(1.0, levels - depth);
  for (int a = 0; a < d; ++a) b.lo[a] = 0;
  for (int j = 0; j < depth; ++j) {
    const int digit = lc.at(j) - '0';
    for (int a = 0; a < d; ++a) b.lo[a] += ((digit >> a) & 1) * std::ldexp(1.0, levels - 1 - j);
  }
  for (int a = 0; a < d; ++a) b.hi[a] = b.lo[a] + size;
  return b;
}

// Checks one query row (after the coordinates and radius) against the oracle.
void checkRow(const std::vector<std::string>& f, int d, int levels, const eodm::test::Oracle& oracle) {
  ASSERT_EQ(f.size(), static_cast<size_t>(d + 5));
  double p[3] = {0, 0, 0};
  for (int a = 0; a < d; ++a) p[a] = std::stod(f[a]);
  const double r = std::stod(f[d]);
  const std::string& status = f[d + 1];
  const double expect = oracle.distance(p);
  const double got = std::strtod(f[d + 2].c_str(), nullptr);
  EXPECT_NEAR(got, expect, 1e-9 * std::max(1.0, expect)) << "at " << f[0] << "," << f[1];
  EXPECT_EQ(status, r >= expect ? "collision" : "free");
  const int depth = std::stoi(f[d + 4]);
  ASSERT_GE(depth, 0);
  const std::string lc = depth == 0 ? "" : f[d + 3];
  if (depth == 0) {
    EXPECT_EQ(f[d + 3], "0");
  }
  ASSERT_EQ(lc.size(), static_cast<size_t>(depth));
  EXPECT_NEAR(eodm::test::l1ToBox(p, nodeBox(lc, depth, d, levels), d), expect, 1e-9 * std::max(1.0, expect))
      << "the named node is not at the distance";
}

// ----------------------------------------------------------------------------------------------

TEST_F(Cli, EveryMalformedLinFailsWithFileLineAndNoOutput) {
  for (const eodm::test::BadLin& c : eodm::test::badLinCases()) {
    SCOPED_TRACE(c.name);
    const fs::path src = writeInput(std::string(c.name) + ".lin", c.text);
    const fs::path dst = out(std::string(c.name) + ".eodm");
    const Result r = run("build " + quote(src) + " -o " + quote(dst));
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(contains(r.err, src.string() + ":" + std::to_string(c.line) + ": ")) << r.err;
    EXPECT_TRUE(contains(r.err, c.reason)) << r.err;
    EXPECT_FALSE(fs::exists(dst));
  }
  EXPECT_TRUE(outputFiles().empty()) << "left behind: " << outputFiles().front();
}

TEST_F(Cli, FailedBuildLeavesAnExistingOutputUntouched) {
  const fs::path dst = out("map.eodm");
  spit(dst, "previous contents");
  const fs::path src = writeInput("bad.lin", "4\n16 16 0\n2301 4\n2341 4\n");
  const Result r = run("build " + quote(src) + " -o " + quote(dst));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, src.string() + ":4: ")) << r.err;
  EXPECT_EQ(slurp(dst), "previous contents");
  EXPECT_EQ(outputFiles(), std::vector<std::string>{"map.eodm"});
}

TEST_F(Cli, MissingInputAndUnwritableOutputAreErrors) {
  Result r = run("build " + quote(in("nope.lin")) + " -o " + quote(out("a.eodm")));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, in("nope.lin").string() + ": cannot open")) << r.err;

  const fs::path src = writeInput("ok.lin", k2D);
  r = run("build " + quote(src) + " -o " + quote(out("no/such/dir/a.eodm")));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "eodmc: error: ")) << r.err;
  EXPECT_TRUE(outputFiles().empty());
}

TEST_F(Cli, BuildReportsWhatItBuilt) {
  const fs::path src = writeInput("map.lin", k2D);
  const Result r = run("build " + quote(src) + " -o " + quote(out("map.eodm")));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* field : {"dimension       2", "levels          4", "leaves", "white", "black", "obstacle boxes",
                            "list leaves", "faces", "stored", "pruned", "sections (bytes)", "octree", "merge",
                            "total"})
    EXPECT_TRUE(contains(r.out, field)) << field << " missing from:\n" << r.out;
  const uintmax_t bytes = fs::file_size(out("map.eodm"));
  EXPECT_TRUE(contains(r.out, "file            " + std::to_string(bytes) + " bytes")) << r.out;
  EXPECT_EQ(outputFiles(), std::vector<std::string>{"map.eodm"});
}

TEST_F(Cli, InfoPrintsHeaderAndSectionTable) {
  const fs::path map = build("map", k2D);
  const Result r = run("info " + quote(map));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "dimension    2\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "levels       4 (16^2 voxels)\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "origin       0 0\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "voxel size   1\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "format       " + std::to_string(eodm::format::kVersionMajor) + ".")) << r.out;
  EXPECT_TRUE(contains(r.out, "file         " + std::to_string(fs::file_size(map)) + " bytes")) << r.out;

  // The section table: one row per section, offsets aligned, in order, inside the file.
  const std::vector<std::string> lines = splitLines(r.out);
  size_t row = 0;
  while (row < lines.size() && lines[row].rfind("section", 0) != 0) ++row;
  ASSERT_LT(row, lines.size()) << r.out;
  ASSERT_EQ(lines.size() - row - 1, eodm::format::kSectionCount) << r.out;
  uint64_t previousEnd = 0;
  for (++row; row < lines.size(); ++row) {
    std::istringstream fields(lines[row]);
    std::string name;
    uint64_t offset = 0, bytes = 0;
    ASSERT_TRUE(fields >> name >> offset >> bytes) << lines[row];
    EXPECT_EQ(offset % eodm::format::kSectionAlignment, 0u) << lines[row];
    EXPECT_GE(offset, previousEnd) << lines[row];
    EXPECT_LE(offset + bytes, fs::file_size(map)) << lines[row];
    previousEnd = offset + bytes;
  }
}

TEST_F(Cli, InfoRejectsAFileThatIsNotAMap) {
  const fs::path bogus = writeInput("bogus.eodm", std::string(400, 'x'));
  const Result r = run("info " + quote(bogus));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "eodmc: error: " + bogus.string())) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(Cli, Query2DMatchesTheOracle) {
  const fs::path map = build("map", k2D);
  // Inside the node, on its boundary, free space, the world corner, mixed separators.
  const fs::path spheres = writeInput("q.txt",
                                      "# x y r\n5.5 12.5 0\n6 13 0.25\n\n8 8 5.5\n8,8,6\n 8 , 8 , 6.5 # comma\n"
                                      "0.1 15.9 2\n16 16 0\n3.25\t7.75\t1\n");
  const Result r = run("query " + quote(map) + " --closest --in " + quote(spheres));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = splitLines(r.out);
  ASSERT_EQ(lines.size(), 9u) << r.out;
  EXPECT_EQ(lines[0], "x,y,r,status,distance,obstacle,node_depth");
  EXPECT_EQ(lines[1], "5.5,12.5,0,collision,0,2301,4");
  // (8,8) is 6 from the node at (5..6, 12..13) and 8 from the others.
  EXPECT_EQ(lines[3], "8,8,5.5,free,6,2301,4");
  EXPECT_EQ(lines[4], "8,8,6,collision,6,2301,4");
  const eodm::test::Oracle oracle = oracleOf(k2D);
  for (size_t i = 1; i < lines.size(); ++i) {
    SCOPED_TRACE(lines[i]);
    checkRow(splitCsv(lines[i]), 2, 4, oracle);
  }
  EXPECT_TRUE(contains(r.err, "8 queries, ")) << r.err;
  EXPECT_TRUE(contains(r.err, "ns/query")) << r.err;
}

// An atlas directory goes where a map goes: `query DIR --in` prints the map's CSV (the distance
// alone with --closest, as `atlas query`, the signed distance with --signed), `--random` and
// `--first-hit` the map's rows, `--segments` the map's motions, `info DIR` what `atlas info DIR`
// prints.
TEST_F(Cli, QueryAndInfoTakeAnAtlasDirectory) {
  const fs::path map = build("map", k2D);
  const fs::path src = in("map.lin");
  const fs::path atlas = out("map.atlas");
  const Result built = run("atlas build " + quote(src) + " -o " + quote(atlas) + " --tile-size 4 --halo 1 -q");
  ASSERT_EQ(built.status, 0) << built.err;
  std::string spheres = "5.5 12.5 0\n6 13 0.25\n8 8 5.5\n8,8,6\n0.1 15.9 2\n16 16 0\n3.25 7.75 1\n-1 3 0\n";
  for (int i = 0; i <= 32; ++i) spheres += std::to_string(i / 2.0) + " " + std::to_string((32 - i) / 2.0) + " " + std::to_string(i % 5) + "\n";
  const fs::path q = writeInput("atlas_q.txt", spheres);
  for (const char* metric : {"l1", "euclidean"}) {
    SCOPED_TRACE(metric);
    const Result single = run("query " + quote(map) + " --metric " + metric + " --in " + quote(q));
    const Result tiled = run("query " + quote(atlas) + " --metric " + metric + " --in " + quote(q));
    ASSERT_EQ(tiled.status, 0) << tiled.err;
    EXPECT_EQ(tiled.out, single.out);
    const Result closest = run("query " + quote(atlas) + " --closest --metric " + metric + " --in " + quote(q));
    const Result viaAtlas = run("atlas query " + quote(atlas) + " --closest --metric " + metric + " --in " + quote(q));
    ASSERT_EQ(closest.status, 0) << closest.err;
    EXPECT_EQ(closest.out, viaAtlas.out);
    EXPECT_EQ(splitLines(closest.out)[0], "x,y,r,status,distance");
    // --signed: the map's signed distance column, row by row (the map adds its node columns).
    const Result signedMap = run("query " + quote(map) + " --signed --metric " + metric + " --in " + quote(q));
    const Result signedAtlas = run("query " + quote(atlas) + " --signed --metric " + metric + " --in " + quote(q));
    ASSERT_EQ(signedAtlas.status, 0) << signedAtlas.err;
    const std::vector<std::string> mapRows = splitLines(signedMap.out), atlasRows = splitLines(signedAtlas.out);
    ASSERT_EQ(atlasRows.size(), mapRows.size());
    EXPECT_EQ(atlasRows[0], "x,y,r,status,distance");
    bool inside = false;
    for (size_t i = 1; i < mapRows.size(); ++i) {
      const std::string& row = mapRows[i];
      size_t cut = row.size();
      for (int comma = 0; comma < 2; ++comma) cut = row.rfind(',', cut - 1);  // drop obstacle,node_depth
      EXPECT_EQ(atlasRows[i], row.substr(0, cut)) << i;
      inside |= atlasRows[i].find(",-") != std::string::npos;
    }
    EXPECT_TRUE(inside) << "no sphere centre lies inside an obstacle";
    // --segments: the map's CSV, segments crossing tiles, leaving the map, of no length.
    const fs::path segments = writeInput("atlas_segments.txt",
                                         "0.5 0.5 15.5 15.5 0.25\n2 13 14 3 1\n8 8 8 8 0\n3 3 40 3 0.5\n15.9 0.1 0.1 15.9 0\n"
                                         "5.5 12.5 6 13 2\n1 8 15 8 0.75\n");
    const Result motionMap = run("query " + quote(map) + " --segments " + quote(segments) + " --metric " + metric);
    const Result motionAtlas = run("query " + quote(atlas) + " --segments " + quote(segments) + " --metric " + metric);
    ASSERT_EQ(motionAtlas.status, 0) << motionAtlas.err;
    EXPECT_EQ(motionAtlas.out, motionMap.out);
  }
  const Result info = run("info " + quote(atlas));
  const Result atlasInfo = run("atlas info " + quote(atlas));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_EQ(info.out, atlasInfo.out);
  EXPECT_TRUE(contains(info.out, "tiles ")) << info.out;
  // --random draws the single map's spheres (the same extent); --closest-point adds a nearest
  // surface point, at the row's distance from the centre (ties may pick another than the map's);
  // --first-hit stops at the map's sphere.
  for (const char* metric : {"l1", "euclidean"}) {
    SCOPED_TRACE(metric);
    const std::string random = " --random 400 --radius 0:2 --seed 7 --signed --closest-point --metric " + std::string(metric);
    const Result single = run("query " + quote(map) + random), tiled = run("query " + quote(atlas) + random);
    ASSERT_EQ(tiled.status, 0) << tiled.err;
    EXPECT_TRUE(contains(tiled.err, "400 queries, ")) << tiled.err;
    EXPECT_TRUE(contains(tiled.err, " tiles mapped")) << tiled.err;
    const std::vector<std::string> mapRows = splitLines(single.out), atlasRows = splitLines(tiled.out);
    ASSERT_EQ(atlasRows.size(), 401u);
    ASSERT_EQ(mapRows.size(), 401u);
    EXPECT_EQ(atlasRows[0], "x,y,r,status,distance,closest_x,closest_y");
    int inside = 0;
    for (size_t i = 1; i < atlasRows.size(); ++i) {
      const std::vector<std::string> a = splitCsv(atlasRows[i]), m = splitCsv(mapRows[i]);
      ASSERT_EQ(a.size(), 7u) << atlasRows[i];
      ASSERT_EQ(m.size(), 9u) << mapRows[i];
      for (int k = 0; k < 5; ++k) EXPECT_EQ(a[k], m[k]) << i;  // x, y, r, status, signed distance
      const double dx = std::stod(a[5]) - std::stod(a[0]), dy = std::stod(a[6]) - std::stod(a[1]);
      const double gap = std::string(metric) == "l1" ? std::abs(dx) + std::abs(dy) : std::hypot(dx, dy);
      EXPECT_NEAR(gap, std::abs(std::stod(a[4])), 1e-9) << atlasRows[i];
      inside += std::stod(a[4]) < 0;
    }
    EXPECT_GT(inside, 0) << "no centre inside an obstacle";
    const Result firstMap = run("query " + quote(map) + " --first-hit --metric " + metric + " --in " + quote(q));
    const Result firstAtlas = run("query " + quote(atlas) + " --first-hit --metric " + metric + " --in " + quote(q));
    ASSERT_EQ(firstAtlas.status, 0) << firstAtlas.err;
    EXPECT_EQ(firstAtlas.out, firstMap.out);
    EXPECT_LT(splitLines(firstAtlas.out).size(), splitLines(spheres).size() + 1);
    EXPECT_TRUE(contains(firstAtlas.err, "first hit: sphere ")) << firstAtlas.err;
  }
  // A directory that is no atlas stays refused as before.
  const Result plain = run("info " + quote(in("")));
  EXPECT_NE(plain.status, 0);
  EXPECT_TRUE(contains(plain.err, "is a directory")) << plain.err;
}

// `verify DIR` checks the manifest, then every tile as a map and against its record: a tile of
// another atlas copied over one's file is refused by its hash, one named by a rewritten manifest
// by its frame, one whose lists lie (checksums right) by the rebuild; each names the file. A
// query meeting the first stops there with no row written.
TEST_F(Cli, VerifyTakesAnAtlasDirectory) {
  const fs::path src = writeInput("map.lin", k2D);
  const fs::path atlas = out("map.atlas"), other = out("other.atlas");
  for (const auto& [dir, halo] : {std::make_pair(atlas, "1"), std::make_pair(other, "2")}) {
    const Result built = run("atlas build " + quote(src) + " -o " + quote(dir) + " --tile-size 4 --halo " + halo + " -q");
    ASSERT_EQ(built.status, 0) << built.err;
  }
  Result r = run("verify " + quote(atlas));
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const eodm::Atlas opened = eodm::Atlas::open(atlas);
  EXPECT_TRUE(contains(r.out, "manifest    ok (generation 1, " + std::to_string(opened.tileCount()) + " tiles")) << r.out;
  for (size_t i = 0; i < opened.tileCount(); ++i)
    EXPECT_TRUE(contains(r.out, opened.tilePath(i) + ", ")) << r.out;
  EXPECT_TRUE(contains(r.out, "rebuild identical)")) << r.out;
  EXPECT_TRUE(contains(r.out, "verified " + std::to_string(opened.tileCount()) + " tiles, ")) << r.out;
  r = run("verify --quick " + quote(atlas));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_FALSE(contains(r.out, "rebuild")) << r.out;

  const std::string tile0 = opened.tilePath(0), good = slurp(tile0);
  auto refused = [&](const std::string& file, const std::string& why) {
    const Result bad = run("verify " + quote(atlas));
    EXPECT_EQ(bad.status, 1) << bad.out;
    EXPECT_TRUE(contains(bad.out, "FAILED      " + file + ": ")) << bad.out;
    EXPECT_TRUE(contains(bad.out, why)) << bad.out;
    EXPECT_TRUE(contains(bad.err, file)) << bad.err;
  };
  const std::string foreign = slurp(eodm::Atlas::open(other).tilePath(0));
  fs::remove(tile0);
  spit(tile0, foreign);
  refused(tile0, "content hash");
  // A query that meets the tile part way stops there, naming it, and writes no row to stdout.
  const Result partWay = run("query " + quote(atlas) + " --random 400 --radius 0:1 --closest-point");
  EXPECT_EQ(partWay.status, 1) << partWay.err;
  EXPECT_TRUE(partWay.out.empty()) << partWay.out;
  EXPECT_TRUE(contains(partWay.err, tile0 + ": content hash")) << partWay.err;
  fs::remove(tile0);
  spit(tile0, good);
  const std::string manifest = slurp(atlas / "manifest.eodm-atlas");
  eodm::test::nameAsTile(atlas.string(), 0, std::vector<char>(foreign.begin(), foreign.end()));
  refused(eodm::Atlas::open(atlas).tilePath(0), "its header's extentHi[0] is 6 where");
  // Tile 0's one box grown by a voxel, its box tree and checksums made right again: the geometry
  // sees it, as for a map.
  std::vector<char> lying(good.begin(), good.end());
  auto& h = *reinterpret_cast<eodm::format::Header*>(lying.data());
  ASSERT_EQ(h.boxCount, 1u);
  for (eodm::format::SectionId id : {eodm::format::SectionId::Boxes, eodm::format::SectionId::BoxTree}) {
    eodm::format::SectionEntry& e = h.sections[static_cast<uint32_t>(id) - 1];
    auto* box = reinterpret_cast<int32_t*>(lying.data() + e.offset);
    if (box[0] > 0) --box[0];
    else ++box[2];  // hi x of a 2D box
    e.crc32c = eodm::crc32c::compute(box, e.size);
  }
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  fs::remove(atlas / "manifest.eodm-atlas");
  spit(atlas / "manifest.eodm-atlas", manifest);
  eodm::test::nameAsTile(atlas.string(), 0, lying);
  refused(eodm::Atlas::open(atlas).tilePath(0), ": byte ");
  // A damaged manifest is named with its byte.
  std::string damaged = manifest;
  damaged[200] ^= 1;
  fs::remove(atlas / "manifest.eodm-atlas");
  spit(atlas / "manifest.eodm-atlas", damaged);
  refused((atlas / "manifest.eodm-atlas").string(), "byte 128: record table checksum");
}

// Without --closest a row is the sphere and check()'s answer, and the summary times check() alone.
TEST_F(Cli, QueryChecksAloneByDefault) {
  const fs::path map = build("map", k2D);
  const Result r = run("query " + quote(map) + " --in " + quote(writeInput("c.txt", "8 8 5.5\n8 8 6\n")));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = splitLines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[0], "x,y,r,status");
  EXPECT_EQ(lines[1], "8,8,5.5,free");
  EXPECT_EQ(lines[2], "8,8,6,collision");
  EXPECT_TRUE(contains(r.err, "; check ")) << r.err;
  EXPECT_FALSE(contains(r.err, "closest")) << r.err;
}

// --metric euclidean checks round spheres; --closest-point adds the nearest obstacle point.
TEST_F(Cli, QueryEuclideanWithClosestPoints) {
  const fs::path map = build("map", k2D);
  const fs::path spheres = writeInput("e.txt", "8 8 4.4\n8 8 4.5\n5.5 12.5 0\n");
  const Result r = run("query " + quote(map) + " --in " + quote(spheres) + " --metric euclidean --closest-point");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = splitLines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_EQ(lines[0], "x,y,r,status,distance,obstacle,node_depth,closest_x,closest_y");
  // (8,8) is sqrt(20) = 4.47 from the node at (5..6, 12..13), at its corner (6, 12); L1 would say 6.
  const std::vector<std::string> free = splitCsv(lines[1]), hit = splitCsv(lines[2]), inside = splitCsv(lines[3]);
  ASSERT_EQ(free.size(), 9u);
  EXPECT_EQ(free[3], "free");
  EXPECT_NEAR(std::stod(free[4]), std::sqrt(20.0), 1e-12);
  EXPECT_EQ(free[5], "2301");
  EXPECT_EQ(free[7], "6");
  EXPECT_EQ(free[8], "12");
  EXPECT_EQ(hit[3], "collision");
  EXPECT_EQ(inside[3], "collision");
  EXPECT_EQ(inside[4], "0");
  EXPECT_EQ(inside[7], "5.5");
  EXPECT_NE(run("query " + quote(map) + " --in " + quote(spheres) + " --metric l2").status, 0);
}

// --signed: the distance column is the signed distance, negative inside (docs/math.md §10).
TEST_F(Cli, QuerySignedDistances) {
  const fs::path map = build("map", k2D);
  const fs::path spheres = writeInput("s.txt", "5.5 12.5 0\n5.25 12.5 0\n8 8 1\n6 12.5 0\n");
  const Result r = run("query " + quote(map) + " --in " + quote(spheres) + " --signed");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = splitLines(r.out);
  ASSERT_EQ(lines.size(), 5u) << r.out;
  EXPECT_EQ(lines[0], "x,y,r,status,distance,obstacle,node_depth");
  EXPECT_EQ(splitCsv(lines[1])[4], "-0.5");
  EXPECT_EQ(splitCsv(lines[2])[4], "-0.25");
  EXPECT_EQ(lines[3], "8,8,1,free,6,2301,4");
  EXPECT_EQ(splitCsv(lines[4])[4], "0");  // on the surface
  const Result e = run("query " + quote(map) + " --in " + quote(spheres) + " --signed --metric euclidean --closest-point");
  ASSERT_EQ(e.status, 0) << e.err;
  const std::vector<std::string> inside = splitCsv(splitLines(e.out)[2]);
  EXPECT_EQ(inside[4], "-0.25");
  EXPECT_EQ(inside[7], "5");  // the nearest free point, on the node's low x face
  EXPECT_EQ(inside[8], "12.5");
}

// --segments: a row per swept sphere, its status and first contact t (empty when free).
TEST_F(Cli, QuerySegments) {
  const fs::path map = build("map", k2D);
  const fs::path segments =
      writeInput("g.txt", "# x0 y0 x1 y1 r\n0 12.5 16 12.5 0\n0 8 4 8 0.5\n8 8 20 8 0\n8,8,8,8,6\n0 11 16 11 1\n");
  for (const char* metric : {"l1", "euclidean"}) {
    SCOPED_TRACE(metric);
    const Result r = run("query " + quote(map) + " --segments " + quote(segments) + " --metric " + metric);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::vector<std::string> lines = splitLines(r.out);
    ASSERT_EQ(lines.size(), 6u) << r.out;
    EXPECT_EQ(lines[0], "x0,y0,x1,y1,r,status,t");
    EXPECT_EQ(lines[1], "0,12.5,16,12.5,0,collision,0.3125");
    EXPECT_EQ(lines[2], "0,8,4,8,0.5,free,");
    EXPECT_EQ(lines[3], "8,8,20,8,0,outside,0.66666666666666663");
    EXPECT_EQ(lines[4], "8,8,8,8,6,collision,0");
    EXPECT_EQ(lines[5], "0,11,16,11,1,collision,0.3125");  // grazing the node's low face at exactly r
    EXPECT_TRUE(contains(r.err, "5 segments, 3 collisions, 1 outside")) << r.err;
  }
  const struct {
    const char* text;
    const char* reason;
  } bad[] = {{"1 2 3 4\n", "expected 'x0 y0 x1 y1 r' (5 numbers), got 4 fields"},
             {"1 2 3 4 -1\n", "radius -1 is negative"},
             {"1 2 nan 4 1\n", "x1 'nan' is not finite"}};
  for (const auto& c : bad) {
    const fs::path file = writeInput("bad.txt", c.text);
    const Result r = run("query " + quote(map) + " --segments " + quote(file));
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(contains(r.err, file.string() + ":1: ")) << r.err;
    EXPECT_TRUE(contains(r.err, c.reason)) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_NE(run("query " + quote(map) + " --segments " + quote(segments) + " --closest").status, 0);
}

// Every subcommand says the same of a file that is not there: its name, "cannot open for
// reading" and the system's reason.
TEST_F(Cli, AMissingFileIsReportedTheSameWayEverywhere) {
  const std::string missing = (dir_ / "missing").string();
  for (const std::string& args :
       {"build " + quote(missing + ".lin") + " -o " + quote(out("a.eodm")), "build " + quote(missing + ".bt") + " -o " + quote(out("a.eodm")),
        "build " + quote(missing + ".map") + " -o " + quote(out("a.eodm")), "info " + quote(missing + ".eodm"),
        "verify " + quote(missing + ".eodm"), "query " + quote(missing + ".eodm") + " --in -",
        "render " + quote(missing + ".eodm") + " -o " + quote(out("a.png")), "unpack " + quote(missing + ".zst") + " -o " + quote(out("a.eodm")),
        "convert " + quote(missing + ".lin") + " -o " + quote(out("a.lin"))}) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_TRUE(contains(r.err, missing) && contains(r.err, ": cannot open for reading: No such file or directory"))
        << args << ": " << r.err;
  }
  EXPECT_TRUE(outputFiles().empty());
}

// .lin and MovingAI maps take a resolution and an origin: the map answers in those world units.
TEST_F(Cli, VoxelMapsTakeAResolutionAndAnOrigin) {
  const fs::path lin = writeInput("units.lin", k2D);
  const fs::path grid = writeInput("units.map", "type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n");
  const fs::path plain = build("plain", k2D);
  for (const fs::path& src : {lin, grid}) {
    SCOPED_TRACE(src.filename().string());
    const fs::path scaled = out(src.stem().string() + "-scaled.eodm");
    const Result r = run("build " + quote(src) + " -o " + quote(scaled) + " --resolution 0.05 --origin 1,-2");
    ASSERT_EQ(r.status, 0) << r.err;
    const eodm::Map map = eodm::Map::open(scaled.string());
    EXPECT_EQ(map.voxelSize(), 0.05);
    EXPECT_EQ(map.origin()[0], 1.0);
    EXPECT_EQ(map.origin()[1], -2.0);
    if (src == lin) {
      // (8, 8) in voxels is 6 from the node at (5..6, 12..13): 0.3 in world units.
      const eodm::Map unscaled = eodm::Map::open(plain.string());
      const double voxel[2] = {8, 8}, world[2] = {1 + 8 * 0.05, -2 + 8 * 0.05};
      EXPECT_DOUBLE_EQ(unscaled.distance(voxel), 6.0);
      EXPECT_NEAR(map.distance(world), 0.3, 1e-12);
    }
  }
  EXPECT_NE(run("build " + quote(lin) + " -o " + quote(out("bad.eodm")) + " --resolution 0").status, 0);
  EXPECT_NE(run("build " + quote(lin) + " -o " + quote(out("bad.eodm")) + " --origin 1").status, 0);
  EXPECT_FALSE(fs::exists(out("bad.eodm")));
}

// A report that cannot be written (stdout on a full device) fails the command, with a message.
TEST_F(Cli, AReportThatCannotBeWrittenFails) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "/dev/full is absent";
  const fs::path src = writeInput("full.lin", k2D);
  for (const std::string& args : {"info " + quote(build("full", k2D)), "build " + quote(src) + " -o " + quote(out("f.eodm"))}) {
    SCOPED_TRACE(args);
    const std::string cmd = quote(EODMC_PATH) + " " + args + " >/dev/full 2>" + quote(out("full.err"));
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc));
    EXPECT_EQ(WEXITSTATUS(rc), 1);
    EXPECT_TRUE(contains(eodm::test::slurpFile(out("full.err")), "writing the report to standard output")) << eodm::test::slurpFile(out("full.err"));
  }
}

TEST_F(Cli, Query3DMatchesTheOracle) {
  const fs::path map = build("map", k3D);
  const fs::path spheres = writeInput("q.txt", "5.5 5.5 5.5 0\n1 1 1 0\n4 4 4 1.5\n8 8 8 5\n0.5 7.5 3 2\n");
  const Result r = run("query " + quote(map) + " --closest --in " + quote(spheres));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = splitLines(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_EQ(lines[0], "x,y,z,r,status,distance,obstacle,node_depth");
  EXPECT_EQ(lines[1], "5.5,5.5,5.5,0,collision,0,707,3");
  const eodm::test::Oracle oracle = oracleOf(k3D);
  for (size_t i = 1; i < lines.size(); ++i) {
    SCOPED_TRACE(lines[i]);
    checkRow(splitCsv(lines[i]), 3, 3, oracle);
  }
}

TEST_F(Cli, QueryOutsideEmptyAndFullMaps) {
  const fs::path map = build("map", k2D);
  const fs::path spheres = writeInput("q.txt", "-1 3 1\n3 16.5 0\n");
  Result r = run("query " + quote(map) + " --closest --in " + quote(spheres));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "x,y,r,status,distance,obstacle,node_depth\n-1,3,1,outside,nan,-,-1\n3,16.5,0,outside,nan,-,-1\n");

  const fs::path empty = build("empty", "4\n16 16 0\n");
  r = run("query " + quote(empty) + " --closest --in " + quote(writeInput("p.txt", "3 3 100\n")));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(splitLines(r.out).at(1), "3,3,100,free,inf,-,-1");

  const fs::path full = build("full", "4\n16 16 0\n0 0\n");
  r = run("query " + quote(full) + " --closest --in " + quote(writeInput("p.txt", "3 3 0\n")));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(splitLines(r.out).at(1), "3,3,0,collision,0,0,0");  // the root is written 0
}

TEST_F(Cli, QueryToFileAndFromStdin) {
  const fs::path map = build("map", k2D);
  const fs::path spheres = writeInput("q.txt", "8 8 1\n5 12 0\n");
  const Result toStdout = run("query " + quote(map) + " --in " + quote(spheres));
  ASSERT_EQ(toStdout.status, 0) << toStdout.err;
  const Result toFile = run("query " + quote(map) + " --in - --out " + quote(out("q.csv")), spheres);
  ASSERT_EQ(toFile.status, 0) << toFile.err;
  EXPECT_TRUE(toFile.out.empty());
  EXPECT_EQ(slurp(out("q.csv")), toStdout.out);
}

// Devices and pipes are written in place: renaming a temporary over them would replace them
// with a regular file (as root, even /dev/null). A FIFO stands in for both here.
TEST_F(Cli, OutputsToAPipeAreWrittenInPlace) {
  const fs::path map = build("map", k2D);
  const fs::path fifo = out("fifo"), captured = dir_ / "captured";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // The timeout keeps a regression from hanging the test: with the FIFO renamed away, no writer
  // would ever open it.
  const std::string reader = "timeout 10 cat " + quote(fifo) + " > " + quote(captured) + " & ";
  const std::string eodmc = quote(EODMC_PATH);

  std::string cmd = reader + eodmc + " query " + quote(map) + " --random 5 --radius 1 --out " + quote(fifo) +
                    " 2>/dev/null; status=$?; wait; exit $status";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(splitLines(slurp(captured)).size(), 6u);

  const fs::path src = writeInput("map.lin", k2D);
  cmd = reader + eodmc + " build " + quote(src) + " -o " + quote(fifo) + " >/dev/null; status=$?; wait; exit $status";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(slurp(captured), slurp(map));
  std::vector<std::string> files = outputFiles();
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"fifo", "map.eodm"}));
}

TEST_F(Cli, MalformedQueryInputFailsWithFileLineAndNoOutput) {
  const fs::path map = build("map", k2D);
  struct Case {
    const char* text;
    int line;
    const char* reason;
  };
  const Case cases[] = {
      {"8 8 1\n8 8\n", 2, "expected 'x y r' (3 numbers), got 2 fields"},
      {"# c\n8 8 1 1\n", 2, "got 4 fields"},
      {"8 x 1\n", 1, "y 'x' is not a number"},
      {"8 8 1e999\n", 1, "not finite"},
      {"nan 8 1\n", 1, "not finite"},
      {"8,,8,1\n", 1, "empty field"},
      {",8,8,1\n", 1, "empty field"},
      {"8,8,1,\n", 1, "empty field"},
      {"\n\n8 8 -1\n", 3, "radius -1 is negative"},
      {"8 8 1\n8 8 1x\n", 2, "radius '1x' is not a number"},
  };
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const fs::path spheres = writeInput("q" + std::to_string(i++) + ".txt", c.text);
    const fs::path csv = out("q.csv");
    Result r = run("query " + quote(map) + " --in " + quote(spheres) + " --out " + quote(csv));
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(contains(r.err, spheres.string() + ":" + std::to_string(c.line) + ": ")) << r.err;
    EXPECT_TRUE(contains(r.err, c.reason)) << r.err;
    EXPECT_FALSE(fs::exists(csv));
    // To stdout: nothing at all, not even the header, since the input is checked first.
    r = run("query " + quote(map) + " --in " + quote(spheres));
    EXPECT_NE(r.status, 0);
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(outputFiles(), std::vector<std::string>{"map.eodm"});
}

TEST_F(Cli, FirstHitStopsAtTheFirstCollision) {
  const fs::path map = build("map", k2D);
  const fs::path robot = writeInput("robot.txt", "# one robot\n8 8 1\n9 9 1\n\n6 11 1\n7 10 3\n5.5 12.5 0\n");
  const Result r = run("query " + quote(map) + " --closest --in " + quote(robot) + " --first-hit");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> lines = splitLines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;  // header, two free spheres, the hit
  EXPECT_EQ(lines[1].substr(0, 11), "8,8,1,free,");
  EXPECT_EQ(lines[2].substr(0, 11), "9,9,1,free,");
  EXPECT_EQ(lines[3], "6,11,1,collision,1,2301,4");
  EXPECT_TRUE(contains(r.err, "first hit: sphere 3 (" + robot.string() + ":5)")) << r.err;

  // No collision: every sphere is answered.
  const Result all = run("query " + quote(map) + " --closest --in " + quote(writeInput("free.txt", "8 8 1\n9 9 1\n")) +
                         " --first-hit");
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_EQ(splitLines(all.out).size(), 3u);
  EXPECT_FALSE(contains(all.err, "first hit")) << all.err;
}

TEST_F(Cli, RandomQueriesAreReproducibleAndInTheWorld) {
  const fs::path map = build("map", k2D);
  const std::string args = "query " + quote(map) + " --closest --random 200 --radius 0.5:1.5 --seed ";
  const Result a = run(args + "7"), b = run(args + "7"), c = run(args + "8");
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  const std::vector<std::string> lines = splitLines(a.out);
  ASSERT_EQ(lines.size(), 201u);
  EXPECT_EQ(lines[0], "x,y,r,status,distance,obstacle,node_depth");
  const eodm::test::Oracle oracle = oracleOf(k2D);
  for (size_t i = 1; i < lines.size(); ++i) {
    SCOPED_TRACE(lines[i]);
    const std::vector<std::string> f = splitCsv(lines[i]);
    ASSERT_EQ(f.size(), 7u);
    for (int axis = 0; axis < 2; ++axis) {
      EXPECT_GE(std::stod(f[axis]), 0.0);
      EXPECT_LE(std::stod(f[axis]), 16.0);
    }
    EXPECT_GE(std::stod(f[2]), 0.5);
    EXPECT_LE(std::stod(f[2]), 1.5);
    checkRow(f, 2, 4, oracle);
  }
  EXPECT_TRUE(contains(a.err, "200 queries, ")) << a.err;
}

// The bundled sample maps compile, with candidate lists (the default) and with face functions
// only, and random robots on them get the oracle's answers either way.
TEST_F(Cli, SampleMapsMatchTheOracle) {
  const struct {
    const char* file;
    int d, levels;
  } maps[] = {{"rooms-64.lin", 3, 6}, {"maze-128.lin", 2, 7}};
  for (const auto& m : maps) {
    const fs::path src = fs::path(EODM_MAPS_DIR) / m.file;
    const eodm::test::Oracle oracle = oracleOf(slurp(src));
    for (const std::string& options : {std::string(), std::string(" --max-list-length 0")}) {
      SCOPED_TRACE(m.file + options);
      const fs::path map = out(std::string(m.file) + ".eodm");
      const Result built = run("build " + quote(src) + " -o " + quote(map) + options);
      ASSERT_EQ(built.status, 0) << built.err;
      EXPECT_TRUE(contains(built.out, "dimension       " + std::to_string(m.d))) << built.out;
      if (!options.empty()) {
        EXPECT_TRUE(contains(built.out, "list leaves     0 ")) << built.out;
      }
      const Result r = run("query " + quote(map) + " --closest --random 300 --seed 5 --radius 0:3");
      ASSERT_EQ(r.status, 0) << r.err;
      const std::vector<std::string> lines = splitLines(r.out);
      ASSERT_EQ(lines.size(), 301u);
      for (size_t i = 1; i < lines.size(); ++i) {
        SCOPED_TRACE(lines[i]);
        checkRow(splitCsv(lines[i]), m.d, m.levels, oracle);
        if (HasFailure()) return;
      }
    }
  }
}

TEST_F(Cli, QueryOptionErrors) {
  const fs::path map = build("map", k2D);
  const fs::path spheres = writeInput("q.txt", "1 1 1\n");
  for (const std::string& args : {std::string("query ") + quote(map),  // no source
                                  "query " + quote(map) + " --in " + quote(spheres) + " --random 3 --radius 1",
                                  "query " + quote(map) + " --random 3",  // no radius
                                  "query " + quote(map) + " --random 3 --radius 2:1",
                                  "query " + quote(map) + " --random 3 --radius :2",
                                  "query " + quote(map) + " --random 3 --radius 1:x",
                                  "query " + quote(map) + " --random 0 --radius 1",
                                  "query " + quote(map) + " --in " + quote(in("missing.txt")),
                                  "query " + quote(out("missing.eodm")) + " --in " + quote(spheres)}) {
    SCOPED_TRACE(args);
    const Result r = run(args);
    EXPECT_NE(r.status, 0);
    EXPECT_FALSE(r.err.empty());
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST_F(Cli, HelpForEverySubcommand) {
  const struct {
    const char* command;
    std::vector<const char*> mentions;
  } cases[] = {
      {"", {"Usage: eodmc", "build", "info", "query", ".map", ".yaml"}},
      {"build", {"Usage: eodmc build", "--output", "--level-convention", "OctoMap, ROS maps and point clouds: unmapped space",
                 "--min-points", "--free-space", "--sensor-origin", ".pcd"}},
      {"info", {"Usage: eodmc info", "map"}},
      {"query", {"Usage: eodmc query", "--in", "--out", "--random", "--seed", "--radius", "--first-hit", "--metric",
                 "--closest-point"}},
      // Defaults are shown.
      {"render", {"--size", "=1024", "longer side", "--metric"}},
      {"pack", {"--level", "=19"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.command);
    const Result r = run(std::string(c.command) + " --help");
    EXPECT_EQ(r.status, 0) << r.err;
    for (const char* m : c.mentions) EXPECT_TRUE(contains(r.out, m)) << m << " missing from:\n" << r.out;
  }
}

// A bare eodmc lists every subcommand, as --help does, and does nothing else.
TEST_F(Cli, BareEodmcListsTheSubcommands) {
  const Result none = run("");
  EXPECT_EQ(none.status, 1);
  EXPECT_TRUE(contains(none.out, "subcommands:")) << none.out;
  for (const char* name : {"build", "convert", "info", "install", "pack", "query", "render", "unpack", "verify", "view"})
    EXPECT_TRUE(contains(none.out, std::string("\n  ") + name + " ")) << name << " missing from:\n" << none.out;
}

// A mistyped subcommand or option is answered with the nearest valid one, and nothing is done.
TEST_F(Cli, MistypedNamesGetTheNearestValidOne) {
  const fs::path src = writeInput("m.lin", k2D);
  const fs::path map = build("m", k2D);
  const struct {
    std::string args, expect;
  } cases[] = {
      {"biuld " + quote(src) + " -o " + quote(out("x.eodm")), "unknown subcommand 'biuld'; did you mean build?"},
      {"qurey " + quote(map) + " --in -", "did you mean query?"},
      {"xyzzy", "the subcommands are atlas, build, convert, info"},
      {"build " + quote(src) + " -o " + quote(out("x.eodm")) + " --resolutoin 2",
       "eodmc build: unknown option '--resolutoin'; did you mean --resolution?"},
      // A required option left out is not what went wrong: the typo is named first.
      {"build " + quote(src) + " --outptu " + quote(out("x.eodm")), "did you mean --output?"},
      // Options of an option group (query's sources) are known too.
      {"query " + quote(map) + " --inn -", "did you mean --in?"},
      {"query " + quote(map) + " --in - --metrik l1", "did you mean --metric?"},
      {"query " + quote(map) + " --in - -x", "unknown option '-x' (eodmc query --help lists the options)"},
      {"--verison", "eodmc: unknown option '--verison'; did you mean --version?"},
      // Subcommands of subcommands: their own options, and their names.
      {"atlas build " + quote(src) + " -o " + quote(out("x.atlas")) + " --tile-siz 4",
       "eodmc atlas build: unknown option '--tile-siz'; did you mean --tile-size?"},
      {"atlas gc " + quote(out("x.atlas")) + " --kep 2", "eodmc atlas gc: unknown option '--kep'; did you mean --keep?"},
      {"atlas updaet " + quote(out("x.atlas")) + " " + quote(src), "eodmc atlas: unknown subcommand 'updaet'; did you mean update?"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const Result r = run(c.args);
    EXPECT_GT(r.status, 100);
    EXPECT_EQ(r.err.rfind("eodmc: error: ", 0), 0u) << r.err;
    EXPECT_TRUE(contains(r.err, c.expect)) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(outputFiles(), std::vector<std::string>{"m.eodm"});
}

// A directory where a file is read gets one answer, whichever command and argument it is given to.
TEST_F(Cli, ADirectoryIsReportedTheSameWayEverywhere) {
  const std::string dir = in("").string();
  const fs::path map = build("d", k2D);
  const fs::path spheres = writeInput("d.txt", "1 1 1\n");
  for (const std::string& args :
       {"build " + quote(dir) + " -o " + quote(out("a.eodm")), "convert " + quote(dir) + " -o " + quote(out("a.lin")),
        "info " + quote(dir), "verify " + quote(dir), "pack " + quote(dir) + " -o " + quote(out("a.zst")),
        "unpack " + quote(dir) + " -o " + quote(out("a.eodm")), "install " + quote(dir) + " " + quote(out("a.eodm")),
        "render " + quote(dir) + " -o " + quote(out("a.png")), "view " + quote(dir), "query " + quote(dir) + " --in -",
        "query " + quote(map) + " --in " + quote(dir), "render " + quote(map) + " -o " + quote(out("a.png")) +
        " --queries " + quote(dir)}) {
    SCOPED_TRACE(args);
    const Result r = run(args);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(r.err, "eodmc: error: " + dir + ": is a directory, not a file\n");
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(outputFiles(), std::vector<std::string>{"d.eodm"});
}

// A source map where a compiled one is expected says to build it; build says a .eodm is built.
TEST_F(Cli, SourceAndCompiledMapsAreNotMistakenForEachOther) {
  const fs::path map = build("c", k2D);
  for (const char* source : {"scan.bt", "scan.ot", "grid.map", "office.yaml", "m.lin"}) {
    const fs::path src = writeInput(source, k2D);
    for (const std::string& rest : {std::string("info"), std::string("verify"), std::string("query --in -"),
                                    "render -o " + quote(out("a.png"))}) {
      const size_t space = std::min(rest.find(' '), rest.size());
      const std::string args = rest.substr(0, space) + " " + quote(src) + rest.substr(space);
      SCOPED_TRACE(args);
      const Result r = run(args);
      EXPECT_EQ(r.status, 1);
      EXPECT_TRUE(contains(r.err, src.string() + ": a source map (")) << r.err;
      EXPECT_TRUE(contains(r.err, "run `eodmc build " + src.string() + " -o " + src.stem().string() + ".eodm` first"))
          << r.err;
    }
  }
  const fs::path packed = writeInput("c.eodm.zst", "");
  for (const fs::path& compiled : {map, packed}) {
    for (const std::string& args : {"build " + quote(compiled) + " -o " + quote(out("b.eodm")),
                                    "convert " + quote(compiled) + " -o " + quote(out("b.lin"))}) {
      SCOPED_TRACE(args);
      const Result r = run(args);
      EXPECT_EQ(r.status, 1);
      EXPECT_TRUE(contains(r.err, compiled.string() + ": already a compiled map")) << r.err;
    }
  }
  EXPECT_EQ(outputFiles(), std::vector<std::string>{"c.eodm"});
}

// Options that would be dropped or misread without a word are refused instead.
TEST_F(Cli, OptionsThatWouldBeIgnoredAreRefused) {
  const fs::path lin = writeInput("flat.lin", k2D);
  const fs::path grid = writeInput("flat.map", "type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n");
  for (const fs::path& src : {lin, grid}) {
    const Result r = run("build " + quote(src) + " -o " + quote(out("o.eodm")) + " --origin 1,2,3");
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(contains(r.err, "--origin X,Y,Z: " + src.string() + " is a 2D map, give X,Y")) << r.err;
  }
  const fs::path map = build("s", k2D);
  const Result seed = run("query " + quote(map) + " --random 3 --radius 1 --seed -1");
  EXPECT_GT(seed.status, 100);
  EXPECT_TRUE(contains(seed.err, "--seed: must be 0 or more, not -1")) << seed.err;
  EXPECT_TRUE(seed.out.empty());
  EXPECT_EQ(outputFiles(), std::vector<std::string>{"s.eodm"});
}

}  // namespace

namespace {

// Reads a file's bytes (for byte-for-byte comparisons).
std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_F(Cli, PackUnpackIsByteIdenticalAndInfoReadsPackedMaps) {
  const fs::path map = build("map", k3D);
  const Result packed = run("pack " + quote(map) + " -o " + quote(out("map.eodm.zst")));
  ASSERT_EQ(packed.status, 0) << packed.err;
  EXPECT_TRUE(contains(packed.out, "ratio")) << packed.out;
  const Result unpacked = run("unpack " + quote(out("map.eodm.zst")) + " -o " + quote(out("back.eodm")));
  ASSERT_EQ(unpacked.status, 0) << unpacked.err;
  EXPECT_EQ(bytesOf(map), bytesOf(out("back.eodm")));
  const Result info = run("info " + quote(out("map.eodm.zst")));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_TRUE(contains(info.out, "packed")) << info.out;
  // build --zstd writes the same packed map directly.
  const fs::path src = writeInput("again.lin", k3D);
  ASSERT_EQ(run("build " + quote(src) + " -o " + quote(out("direct.eodm.zst")) + " --zstd").status, 0);
  ASSERT_EQ(run("unpack " + quote(out("direct.eodm.zst")) + " -o " + quote(out("direct.eodm"))).status, 0);
  EXPECT_EQ(bytesOf(map), bytesOf(out("direct.eodm")));
}

TEST_F(Cli, VerifyReportsAndCatchesAFlippedBit) {
  const fs::path map = build("map", k3D);
  const Result good = run("verify " + quote(map));
  EXPECT_EQ(good.status, 0) << good.out << good.err;
  EXPECT_TRUE(contains(good.out, "indices     ok")) << good.out;
  std::string bytes = bytesOf(map);
  // The first byte of the Nodes section (padding between sections carries no checksum).
  bytes[reinterpret_cast<const eodm::format::Header*>(bytes.data())->sections[0].offset] ^= 0x10;
  {
    std::ofstream bad(out("bad.eodm"), std::ios::binary);
    bad << bytes;
  }
  const Result bad = run("verify " + quote(out("bad.eodm")));
  EXPECT_EQ(bad.status, 1);
  EXPECT_TRUE(contains(bad.out, "checksum mismatch")) << bad.out;
  EXPECT_TRUE(contains(bad.out, "bad.eodm")) << bad.out;
  EXPECT_TRUE(contains(bad.err, "checksum mismatch")) << "the failure is on stderr too: " << bad.err;
  // A damaged map is neither packed nor unpacked, and nothing is written.
  EXPECT_NE(run("pack " + quote(out("bad.eodm")) + " -o " + quote(out("bad.zst"))).status, 0);
  EXPECT_FALSE(fs::exists(out("bad.zst")));
}

// verify prints its FAILED line on stdout however it refuses: a file it cannot read, a rebuild
// that --max-memory cannot hold (estimated before anything is allocated, in verify's words), a
// rebuild past what the file can hold. A few KiB that pass --quick (hollow_world_map.hpp).
TEST_F(Cli, VerifyRefusesOnStdoutWhateverRefuses) {
  const std::vector<unsigned char> hollow = eodm::test::hollowWorldMap(2048);
  std::ofstream(out("hollow.eodm"), std::ios::binary).write(reinterpret_cast<const char*>(hollow.data()), hollow.size());
  const std::string map = quote(out("hollow.eodm"));
  EXPECT_EQ(run("verify --quick " + map).status, 0);
  Result r = run("verify --threads 1 --max-memory 1G " + map);
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.out, "FAILED      " + out("hollow.eodm").string() + ": eodmc verify's rebuild would need about")) << r.out;
  EXPECT_TRUE(contains(r.err, "eodmc verify's rebuild would need about")) << r.err;
  EXPECT_TRUE(contains(r.err, "more than --max-memory 1.0 GiB; raise --max-memory")) << "the user's cap, as given: " << r.err;
  EXPECT_FALSE(contains(r.err + r.out, "the build")) << r.err;
  for (const std::string& unreadable : {"verify " + quote(out("missing.eodm")), "verify --quick " + quote(out("missing.zst"))}) {
    r = run(unreadable);
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(contains(r.out, "FAILED      ")) << unreadable << ": " << r.out;
  }
}

// Without --max-memory the rebuild is capped by the map's size, the larger of 256 MiB and 96
// bytes per byte of it (map_rebuild.hpp): the few KiB of the hollow world, whose header claims
// a rebuild of millions of obstacle nodes, are refused before anything is allocated, by verify
// and by every command whose --full runs its proof.
TEST_F(Cli, VerifyCapsTheRebuildByTheMapsSizeWithoutMaxMemory) {
  const std::vector<unsigned char> hollow = eodm::test::hollowWorldMap(2048);
  std::ofstream(out("hollow.eodm"), std::ios::binary).write(reinterpret_cast<const char*>(hollow.data()), hollow.size());
  const std::string map = quote(out("hollow.eodm"));
  const std::string cap = "more than 256.0 MiB, the default cap for a map of " + std::to_string(hollow.size()) + " bytes";
  Result r = run("verify --threads 1 " + map);
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.out, "FAILED      " + out("hollow.eodm").string() + ": eodmc verify's rebuild would need about")) << r.out;
  EXPECT_TRUE(contains(r.out, cap)) << r.out;
  EXPECT_TRUE(contains(r.err, "; raise --max-memory")) << r.err;
  r = run("pack --full --threads 1 " + map + " -o " + quote(out("hollow.zst")));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "eodmc pack --full's rebuild would need about")) << r.err;
  EXPECT_TRUE(contains(r.err, cap)) << r.err;
  EXPECT_FALSE(fs::exists(out("hollow.zst")));
  // An honest map passes under its default cap.
  const fs::path good = build("good", k2D);
  r = run("verify " + quote(good));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "rebuild     ok")) << r.out;
}

// A packed file is unpacked by verify only within the default cap of its own bytes (240 per
// byte, at least 256 MiB): a frame of RLE blocks, a few kilobytes declaring 300 MiB of map, is
// refused from its frame header, before anything is allocated or unpacked (docs/cli.md, "verify").
TEST_F(Cli, VerifyUnpacksAPackedMapOnlyWithinItsCap) {
  const uint64_t declared = uint64_t{300} << 20, block = uint64_t{128} << 10;
  std::string frame = "\x28\xB5\x2F\xFD";  // zstd's magic
  frame += '\xE0';                             // single segment, an 8-byte content size, no checksum
  for (int i = 0; i < 8; ++i) frame += static_cast<char>(declared >> (8 * i) & 0xFF);
  for (uint64_t done = 0; done < declared; done += block) {
    const uint32_t header = static_cast<uint32_t>(block << 3 | 1 << 1 | (done + block == declared ? 1 : 0));  // RLE
    for (int i = 0; i < 3; ++i) frame += static_cast<char>(header >> (8 * i) & 0xFF);
    frame += '\0';
  }
  std::ofstream(out("bomb.zst"), std::ios::binary) << frame;
  const std::string bomb = quote(out("bomb.zst"));
  Result r = run("verify " + bomb);
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.out, "FAILED      " + out("bomb.zst").string() + ": unpacks to 314572800 bytes, over 256.0 MiB, "
                              "the default cap for a packed map of " + std::to_string(frame.size()) + " bytes")) << r.out;
  EXPECT_TRUE(contains(r.err, "; raise --max-memory")) << r.err;
  // Past the cap the frame is unpacked, and refused for what it holds.
  r = run("verify --quick --max-memory 1G " + bomb);
  EXPECT_EQ(r.status, 1);
  EXPECT_FALSE(contains(r.out, "over 256.0 MiB")) << r.out;
  // An honest packed map passes under its default cap.
  const fs::path good = build("good", k2D);
  ASSERT_EQ(run("pack " + quote(good) + " -o " + quote(out("good.zst"))).status, 0);
  r = run("verify " + quote(out("good.zst")));
  EXPECT_EQ(r.status, 0) << r.out << r.err;
}

// Past 1.1 MB of packed file its cap is 240 bytes per byte of it, above the 256 MiB floor and the
// 96 per byte of a map: a frame of 2.4 MB (RLE blocks of 512 bytes, a 1 MiB window) declaring
// 300 MiB is within its cap of 562.5 MiB, so it is unpacked, and refused for what its first 512
// bytes hold; 96 per byte would have refused it from its frame header.
TEST_F(Cli, APackedFileIsUnpackedWithin240BytesPerByteOfIt) {
  const uint64_t declared = uint64_t{300} << 20, block = 512;
  std::string frame = "\x28\xB5\x2F\xFD";  // zstd's magic
  frame += '\xC0';                             // an 8-byte content size, a window descriptor, no checksum
  frame += '\x50';                             // a window of 2^20 bytes
  for (int i = 0; i < 8; ++i) frame += static_cast<char>(declared >> (8 * i) & 0xFF);
  frame.reserve(frame.size() + 4 * (declared / block));
  for (uint64_t done = 0; done < declared; done += block) {
    const uint32_t header = static_cast<uint32_t>(block << 3 | 1 << 1 | (done + block == declared ? 1 : 0));  // RLE
    for (int i = 0; i < 3; ++i) frame += static_cast<char>(header >> (8 * i) & 0xFF);
    frame += '\0';
  }
  ASSERT_GT(240 * frame.size(), declared);
  ASSERT_LT(96 * frame.size(), uint64_t{256} << 20);
  std::ofstream(out("zeros.zst"), std::ios::binary) << frame;
  const Result r = run("verify " + quote(out("zeros.zst")));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.out, "FAILED      " + out("zeros.zst").string() + ": the packed data is not a .eodm map (bad magic)"))
      << r.out;
  EXPECT_FALSE(contains(r.out, " over ")) << r.out;
}

TEST_F(Cli, UnpackRefusesWhatIsNotACompletePackedMap) {
  const fs::path map = build("map", k2D);
  ASSERT_EQ(run("pack " + quote(map) + " -o " + quote(out("map.zst"))).status, 0);
  std::string packed = bytesOf(out("map.zst"));
  {
    std::ofstream cut(out("cut.zst"), std::ios::binary);
    cut << packed.substr(0, packed.size() / 2);
  }
  for (const char* input : {"cut.zst", "map.eodm"}) {
    const Result r = run(std::string("unpack ") + quote(out(input)) + " -o " + quote(out("x.eodm")));
    EXPECT_NE(r.status, 0) << input;
    EXPECT_TRUE(contains(r.err, input)) << r.err;
    EXPECT_FALSE(fs::exists(out("x.eodm"))) << input;
  }
}

}  // namespace

namespace {

TEST_F(Cli, GridInputsBuildAndBadGridsLeaveNoOutput) {
  const fs::path good = writeInput("g.map", "type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n");
  const Result r = run("build " + quote(good) + " -o " + quote(out("g.eodm")));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "MovingAI .map grid 3 x 2")) << r.out;
  const fs::path bad = writeInput("bad.map", "type octile\nheight 2\nwidth 3\nmap\n.@.\n..\n");
  const Result b = run("build " + quote(bad) + " -o " + quote(out("bad.eodm")));
  EXPECT_NE(b.status, 0);
  EXPECT_TRUE(contains(b.err, "bad.map:6: row has 2 cells")) << b.err;
  EXPECT_FALSE(fs::exists(out("bad.eodm")));
  const fs::path yaml = writeInput("r.yaml", "image: missing.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  const Result y = run("build " + quote(yaml) + " -o " + quote(out("r.eodm")) + " --unknown occupied");
  EXPECT_NE(y.status, 0);
  EXPECT_TRUE(contains(y.err, "does not exist")) << y.err;
  EXPECT_FALSE(fs::exists(out("r.eodm")));
  EXPECT_NE(run("build " + quote(good) + " -o " + quote(out("x.eodm")) + " --unknown occupied").status, 0)
      << "--unknown does not apply to MovingAI maps";
}

}  // namespace

namespace {

TEST_F(Cli, ConvertWritesALinThatBuildsTheSameMap) {
  const fs::path map = build("map", k3D);
  ASSERT_EQ(run("convert " + quote(writeInput("in.lin", k3D)) + " -o " + quote(out("conv.lin"))).status, 0);
  ASSERT_EQ(run("build " + quote(out("conv.lin")) + " -o " + quote(out("conv.eodm"))).status, 0);
  EXPECT_EQ(bytesOf(map), bytesOf(out("conv.eodm")));
  // A grid converts too (MovingAI maps are in voxel units, so the maps are identical).
  const fs::path grid = writeInput("g.map", "type octile\nheight 3\nwidth 5\nmap\n.@...\n..TT.\n@....\n");
  ASSERT_EQ(run("build " + quote(grid) + " -o " + quote(out("g.eodm"))).status, 0);
  ASSERT_EQ(run("convert " + quote(grid) + " -o " + quote(out("g.lin"))).status, 0);
  ASSERT_EQ(run("build " + quote(out("g.lin")) + " -o " + quote(out("g2.eodm"))).status, 0);
  // The same sections; the headers differ only in how the source was read (a MovingAI grid's
  // rows run downward, which a .lin does not say) and so in their checksum.
  const std::string fromGrid = bytesOf(out("g.eodm")), fromLin = bytesOf(out("g2.eodm"));
  ASSERT_EQ(fromGrid.size(), fromLin.size());
  EXPECT_EQ(fromGrid.substr(512), fromLin.substr(512));
  eodm::format::Header a, b;
  std::memcpy(&a, fromGrid.data(), sizeof a);
  std::memcpy(&b, fromLin.data(), sizeof b);
  EXPECT_EQ(a.sourceFlags, eodm::format::kSourceRowsDown);
  EXPECT_EQ(b.sourceFlags, 0u);
  a.sourceFlags = b.sourceFlags = 0;
  a.headerCrc = b.headerCrc = 0;
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
}

}  // namespace

namespace {

TEST_F(Cli, RenderWritesAPngOfTheRequestedSize) {
  const fs::path map2 = build("map2", k2D);
  std::ofstream(out("q.txt")) << "5 12 1.5\n# a comment\n12 3 0.5\n";
  const Result r = run("render " + quote(map2) + " -o " + quote(out("m.png")) + " --size 64 --queries " +
                       quote(out("q.txt")));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "2 spheres")) << r.out;
  const std::string png = bytesOf(out("m.png"));
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
           (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 64u);  // IHDR width
  EXPECT_EQ(be32(20), 64u);  // IHDR height
  const fs::path map3 = build("map3", k3D);
  EXPECT_EQ(run("render " + quote(map3) + " -o " + quote(out("s.png")) + " --slice z=2.5 --size 32").status, 0);
  EXPECT_NE(run("render " + quote(map3) + " -o " + quote(out("t.png")) + " --slice z=99").status, 0);
  EXPECT_FALSE(fs::exists(out("t.png")));
  EXPECT_NE(run("render " + quote(map2) + " -o " + quote(out("u.png")) + " --slice z=1").status, 0);
  // The Euclidean field differs from the L1 one (and its largest distance is smaller).
  const Result e = run("render " + quote(map2) + " -o " + quote(out("e.png")) + " --size 64 --metric euclidean --queries " +
                       quote(out("q.txt")));
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_NE(bytesOf(out("e.png")), png);
  EXPECT_NE(run("render " + quote(map2) + " -o " + quote(out("f.png")) + " --metric l3").status, 0);
  // The spheres are read as `eodmc query` reads them: what it refuses, render refuses, naming
  // the line, and writes no picture.
  for (const char* bad : {"5 12 1.5 7\n", "5,,12 1.5\n", "5 12 -1\n", "5 12 1.5x\n", "5 12 nan\n"}) {
    std::ofstream(out("bad.txt")) << "1 1 0.5\n" << bad;
    const Result q = run("query " + quote(map2) + " --in " + quote(out("bad.txt")));
    const Result b = run("render " + quote(map2) + " -o " + quote(out("bad.png")) + " --queries " + quote(out("bad.txt")));
    EXPECT_NE(q.status, 0) << bad;
    EXPECT_NE(b.status, 0) << bad;
    EXPECT_TRUE(contains(b.err, "bad.txt:2:")) << bad << ": " << b.err;
    EXPECT_FALSE(fs::exists(out("bad.png"))) << bad;
  }
  // Slices across any axis, inside the extent; the picture frames the extent, not the cube.
  for (const char* slice : {"x=2.5", "y=2.5", "z=2.5"}) {
    const Result s = run("render " + quote(map3) + " -o " + quote(out("x.png")) + " --size 32 --slice " + slice);
    EXPECT_EQ(s.status, 0) << slice << ": " << s.err;
    EXPECT_TRUE(contains(s.out, std::string("slice ") + slice[0] + "=2.5")) << s.out;
  }
  EXPECT_NE(run("render " + quote(map3) + " -o " + quote(out("w.png")) + " --slice w=1").status, 0);
  const fs::path grid = writeInput("wide.map", "type octile\nheight 2\nwidth 8\nmap\n@.......\n........\n");
  ASSERT_EQ(run("build " + quote(grid) + " -o " + quote(out("wide.eodm"))).status, 0);
  const Result w = run("render " + quote(out("wide.eodm")) + " -o " + quote(out("wide.png")) + " --size 64");
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_TRUE(contains(w.out, "64 x 16 pixels")) << "the 8 x 2 image, not its 8 x 8 cube: " << w.out;
  // A MovingAI map is drawn as its viewers draw it, its first row on top.
  EXPECT_TRUE(eodm::Map::open(out("wide.eodm").string()).header().sourceFlags & eodm::format::kSourceRowsDown);
}

// The pixels of a PNG eodmc wrote, decoded with libpng (8-bit RGB, as render writes them).
struct DecodedPng {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;
  bool black(uint32_t x, uint32_t y) const {
    const uint8_t* p = rgb.data() + (static_cast<size_t>(y) * width + x) * 3;
    return p[0] < 40 && p[1] < 40 && p[2] < 40;
  }
};

DecodedPng decodePng(const fs::path& path) {
  DecodedPng out;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return out;
  image.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> rgb(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) {
    out.width = image.width, out.height = image.height;
    out.rgb = std::move(rgb);
  }
  png_image_free(&image);
  return out;
}

// Grids are drawn as their own viewers draw them: a MovingAI map with its first row on top (the
// benchmark's pictures), a ROS map as its image (map_server and rviz: the image's top row is the
// highest y, on top). Both maps here hold one obstacle, in the first row's first cell.
// An atlas directory renders as its single map does: without outlines (an atlas outlines its
// tiles' leaves) the same pixels, distance field, spheres and nearest points, in both metrics.
TEST_F(Cli, RenderTakesAnAtlasDirectory) {
  for (const char* source : {k2D, k3D}) {
    const bool flat = source == k2D;
    const fs::path map = build(flat ? "rmap2" : "rmap3", source);
    const fs::path atlas = out(flat ? "r2.atlas" : "r3.atlas");
    const Result built = run("atlas build " + quote(in(flat ? "rmap2.lin" : "rmap3.lin")) + " -o " + quote(atlas) +
                             " --tile-size " + (flat ? "4" : "2") + " --halo " + (flat ? "1" : "0") + " -q");
    ASSERT_EQ(built.status, 0) << built.err;
    std::ofstream(out("rq.txt")) << (flat ? "5 12 1.5\n12 3 0.5\n8 8 3\n" : "2 2 2.5 1\n6 6 2.5 0.5\n4 4 4 2\n");
    const std::string slice = flat ? "" : " --slice z=2.5";
    for (const char* metric : {"l1", "euclidean"}) {
      SCOPED_TRACE(std::string(flat ? "2D " : "3D ") + metric);
      const std::string args = std::string(" --size 64 --no-outlines --metric ") + metric + slice + " --queries " +
                               quote(out("rq.txt"));
      const Result single = run("render " + quote(map) + " -o " + quote(out("rm.png")) + args);
      const Result tiled = run("render " + quote(atlas) + " -o " + quote(out("ra.png")) + args);
      ASSERT_EQ(single.status, 0) << single.err;
      ASSERT_EQ(tiled.status, 0) << tiled.err;
      EXPECT_EQ(slurp(out("ra.png")), slurp(out("rm.png")));
    }
    EXPECT_EQ(run("render " + quote(atlas) + " -o " + quote(out("ro.png")) + " --size 64" + slice).status, 0);
  }
}

TEST_F(Cli, RenderDrawsGridsAsTheirViewersDo) {
  const fs::path movingAi = writeInput("corner.map", "type octile\nheight 2\nwidth 8\nmap\n@.......\n........\n");
  std::string pgm = "P5\n8 2\n255\n";
  for (int i = 0; i < 16; ++i) pgm.push_back(static_cast<char>(i == 0 ? 0 : 254));
  writeInput("corner.pgm", pgm);
  const fs::path ros = writeInput("corner.yaml", "image: corner.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n");
  for (const fs::path& source : {movingAi, ros}) {
    SCOPED_TRACE(source.filename().string());
    const fs::path map = out(source.stem().string() + source.extension().string() + ".eodm");
    ASSERT_EQ(run("build " + quote(source) + " -o " + quote(map)).status, 0);
    const fs::path png = out(source.filename().string() + ".png");
    const Result r = run("render " + quote(map) + " -o " + quote(png) + " --size 64");
    ASSERT_EQ(r.status, 0) << r.err;
    const DecodedPng image = decodePng(png);
    ASSERT_EQ(image.width, 64u);
    ASSERT_EQ(image.height, 16u);
    ASSERT_FALSE(image.rgb.empty());
    EXPECT_TRUE(image.black(3, 3)) << "the obstacle is not in the top-left cell";
    EXPECT_FALSE(image.black(3, 12)) << "the bottom-left cell is drawn as an obstacle";
    EXPECT_FALSE(image.black(60, 3));
  }
}

// eodmc install replaces a map that a process has mapped: the process keeps the old map's
// answers (its pages stay valid: rewriting the file in place would kill it with SIGBUS), and a
// new open sees the new map. A damaged map is never installed.
TEST_F(Cli, InstallReplacesAMappedMapSafely) {
  const fs::path oldMap = build("old", "4\n16 16 0\n0 2\n");             // a block at the origin
  const fs::path newMap = build("new", "4\n16 16 0\n3 2\n");             // the block at (12, 12)
  const fs::path live = out("live.eodm");
  ASSERT_EQ(run("install " + quote(oldMap) + " " + quote(live)).status, 0);
  const eodm::Map planner = eodm::Map::open(live.string());
  const double p[2] = {0.5, 0.5};
  ASSERT_EQ(planner.distance(p), 0.0);
  const Result r = run("install " + quote(newMap) + " " + quote(live));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "checked     header, checksums, indices and geometry (Verify::Full, as eodmc verify --quick); "
                              "rebuild not run: --full runs it"))
      << r.out;
  EXPECT_EQ(planner.distance(p), 0.0) << "the mapped old map changed under the planner";
  EXPECT_GT(eodm::Map::open(live.string()).distance(p), 0.0);
  // A damaged map is refused and the installed one stays.
  std::string bytes = bytesOf(newMap);
  bytes[512] ^= 1;  // the first node record: its section checksum fails
  std::ofstream(out("bad.eodm"), std::ios::binary) << bytes;
  EXPECT_NE(run("install " + quote(out("bad.eodm")) + " " + quote(live)).status, 0);
  EXPECT_EQ(bytesOf(live), bytesOf(newMap));
}

// A map whose candidate lists were swapped between two list nodes, every checksum recomputed, as
// a hostile writer would: each list still names boxes and each node's bounds still hold, so
// Verify::Full passes it, but the nodes answer from lists that are not theirs. Only the rebuild
// sees it. Returns "" when no swap of `bytes`' list nodes gives such a file.
std::string swappedLists(const std::string& bytes) {
  namespace fmt = eodm::format;
  fmt::Header h;
  std::memcpy(&h, bytes.data(), sizeof h);
  const fmt::SectionEntry& nodes = h.sections[static_cast<uint32_t>(fmt::SectionId::Nodes) - 1];
  std::vector<uint64_t> lists;  // the list nodes, by record
  for (uint64_t i = 0; i < nodes.size / sizeof(fmt::NodeRecord); ++i) {
    fmt::NodeRecord n;
    std::memcpy(&n, bytes.data() + nodes.offset + i * sizeof n, sizeof n);
    if (n.kind() == fmt::NodeKind::List) lists.push_back(i);
  }
  for (size_t k = 0; k + 1 < lists.size(); ++k) {
    std::string lying = bytes;
    fmt::NodeRecord a, b;
    char* at = lying.data() + nodes.offset;
    std::memcpy(&a, at + lists[k] * sizeof a, sizeof a);
    std::memcpy(&b, at + lists[k + 1] * sizeof b, sizeof b);
    if (a.item() == b.item()) continue;
    const fmt::NodeRecord swappedA = fmt::NodeRecord::make(fmt::NodeKind::List, b.item(), a.centre, a.lower);
    const fmt::NodeRecord swappedB = fmt::NodeRecord::make(fmt::NodeKind::List, a.item(), b.centre, b.lower);
    std::memcpy(at + lists[k] * sizeof a, &swappedA, sizeof a);
    std::memcpy(at + lists[k + 1] * sizeof b, &swappedB, sizeof b);
    fmt::Header& lh = *reinterpret_cast<fmt::Header*>(lying.data());
    for (uint32_t i = 0; i < lh.sectionCount; ++i)
      lh.sections[i].crc32c = eodm::crc32c::compute(lying.data() + lh.sections[i].offset, lh.sections[i].size);
    lh.headerCrc = 0;
    lh.headerCrc = eodm::crc32c::compute(&lh, sizeof lh);
    std::vector<uint64_t> aligned((lying.size() + 7) / 8);
    std::memcpy(aligned.data(), lying.data(), lying.size());
    try {
      eodm::Map::view(aligned.data(), lying.size(), eodm::OpenOptions{eodm::Verify::Full, "lying"});
    } catch (const eodm::Error&) {
      continue;  // Verify::Full sees this one: not the case
    }
    return lying;
  }
  return "";
}

// install, pack, unpack and view check a map as Verify::Full does and say so; with --full they
// run eodmc verify's whole proof, the rebuild too, and refuse the map whose lists were swapped,
// which without it they pass on (map_proof.hpp).
TEST_F(Cli, FullRunsTheRebuildVerifyRuns) {
  const fs::path honest = out("rooms.eodm");
  ASSERT_EQ(run("build " + quote(std::string(EODM_MAPS_DIR) + "/rooms-64.lin") + " -o " + quote(honest) + " -q").status, 0);
  const std::string lying = swappedLists(bytesOf(honest));
  ASSERT_FALSE(lying.empty()) << "no swap of rooms-64's lists passes Verify::Full";
  const fs::path swapped = writeInput("swapped.eodm", lying);
  const Result verify = run("verify " + quote(swapped));
  EXPECT_EQ(verify.status, 1);
  EXPECT_TRUE(contains(verify.out, "FAILED")) << verify.out;
  ASSERT_EQ(run("pack " + quote(swapped) + " -o " + quote(in("swapped.zst")) + " --level 1").status, 0);
  ASSERT_EQ(run("pack " + quote(honest) + " -o " + quote(out("rooms.zst")) + " --level 1").status, 0);
  const std::string without = "checked     header, checksums, indices and geometry (Verify::Full, as eodmc verify --quick); "
                              "rebuild not run: --full runs it, as eodmc verify does";
  const std::string with = "checked     header, checksums, indices, geometry and rebuild, as eodmc verify does";
  struct Case {
    std::string command;  // with its input; the output follows
    fs::path output;
  };
  const Case cases[] = {
      {"install " + quote(swapped) + " ", out("installed.eodm")},
      {"pack " + quote(swapped) + " -o ", out("packed.zst")},
      {"unpack " + quote(in("swapped.zst")) + " -o ", out("unpacked.eodm")},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.command);
    Result r = run(c.command + quote(c.output));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(contains(r.out, without)) << r.out;
    fs::remove(c.output);
    r = run(c.command + quote(c.output) + " --full --threads 1");
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(contains(r.err, "eodmc: error: ")) << r.err;
    EXPECT_TRUE(contains(r.err, ": not the map its own boxes build")) << r.err;
    EXPECT_FALSE(fs::exists(c.output)) << "a map the rebuild refuses was written";
  }
  // The honest map passes the whole proof, and each says it ran it.
  for (const std::string& args : {"install " + quote(honest) + " " + quote(out("i.eodm")) + " --full",
                                  "pack " + quote(honest) + " -o " + quote(out("p.zst")) + " --full",
                                  "unpack " + quote(out("rooms.zst")) + " -o " + quote(out("u.eodm")) + " --full"}) {
    SCOPED_TRACE(args);
    const Result r = run(args);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(contains(r.out, with)) << r.out;
  }
  // view: --full refuses the lying map before it serves anything.
  const Result view = run("view " + quote(swapped) + " --port 0 --full");
  EXPECT_EQ(view.status, 1);
  EXPECT_TRUE(contains(view.err, ": not the map its own boxes build")) << view.err;
  // Each says in --help what it checks, and --threads and --max-memory go with --full only.
  for (const char* command : {"install", "pack", "unpack", "view"}) {
    SCOPED_TRACE(command);
    const Result help = run(std::string(command) + " --help");
    EXPECT_TRUE(contains(help.out, "--full")) << help.out;
    EXPECT_TRUE(contains(help.out, "what eodmc verify --quick checks")) << help.out;
  }
  EXPECT_NE(run("pack " + quote(honest) + " -o " + quote(out("t.zst")) + " --threads 1").status, 0);
}

}  // namespace
