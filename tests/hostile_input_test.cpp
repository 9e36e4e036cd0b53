// Hostile inputs to eodmc build, one class of malformed input per case: each must fail with a
// message naming the file and what is wrong, exit non-zero, write no output, and do so quickly
// within a memory limit far below what the input claims (docs/cli.md, "Hostile input").
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zstd.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <string>

#include "eodmc_runner.hpp"
#include "pcd_writer.hpp"

namespace {

namespace fs = std::filesystem;
using eodm::test::contains;
using eodm::test::quote;
using eodm::test::RunResult;
using eodm::test::ScratchDir;

// Address space for one build of a tiny hostile file: the binary and its libraries, with room
// to spare, but far below the gigabytes the inputs declare. (Sanitizer builds reserve terabytes
// of shadow memory and run without the limit.)
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr const char* kLimit = "";
#else
constexpr const char* kLimit = "ulimit -v 1048576; ";  // 1 GiB
#endif

class HostileInput : public ::testing::Test {
 protected:
  fs::path file(const std::string& name, const std::string& bytes) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }

  // Builds `input` (with `options`) under the memory limit and a 60 s timeout; expects failure
  // naming `named` (the input unless given) and saying `reason`, and no output.
  void refused(const fs::path& input, const std::string& reason, const std::string& options = "",
               const fs::path& named = {}) {
    SCOPED_TRACE(input.filename().string() + " " + options);
    const fs::path out = dir_ / "never.eodm";
    const std::string cmd = std::string(kLimit) + "exec timeout 60 " + quote(EODMC_PATH) + " build " + quote(input) +
                            " -o " + quote(out) + " " + options;
    const RunResult r = run(cmd);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.status, 124) << "timed out";
    EXPECT_TRUE(contains(r.err, "eodmc: error: ")) << r.err;
    EXPECT_TRUE(contains(r.err, (named.empty() ? input : named).string())) << r.err;
    EXPECT_TRUE(contains(r.err, reason)) << r.err;
    EXPECT_LT(r.err.size(), 600u) << "the message quotes too much";
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(dir_.path()))
      EXPECT_EQ(e.path().filename().string().find("never.eodm.tmp"), std::string::npos) << "a temporary is left";
  }

  RunResult run(const std::string& cmd) const { return dir_.shell(cmd); }

  ScratchDir dir_;
};

// PCD point clouds (docs/cli.md, "Point cloud input"). A good ascii header of `n` points, lines
// 1 (VERSION) to 10 (DATA); the points follow from line 11.
std::string pcdHeader(int n, const std::string& data = "ascii") {
  const std::string w = std::to_string(n);
  return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + w + "\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + w + "\nDATA " + data + "\n";
}

// `text` with its first `from` replaced by `to`.
std::string with(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the text");
  return text.replace(at, from.size(), to);
}

std::string le32(uint32_t v) { return std::string{char(v & 0xFF), char((v >> 8) & 0xFF), char((v >> 16) & 0xFF), char(v >> 24)}; }

// A real cloud's worth of points in each encoding: 300 points, with padding, intensity, rgb and a
// normal riding along.
eodm::test::PcdCloud smallCloud(size_t n = 300) {
  std::vector<std::array<double, 3>> points;
  for (size_t i = 0; i < n; ++i) points.push_back({0.01 * double(i % 17), 0.02 * double(i % 13), 0.03 * double(i % 7)});
  return eodm::test::xyzCloud(points);
}

TEST_F(HostileInput, PcdHeadersAreReadStrictly) {
  const std::string ok = pcdHeader(2) + "0 0 0\n1 1 1\n";
  const fs::path good = file("good.pcd", ok);
  EXPECT_EQ(run(quote(EODMC_PATH) + " build " + quote(good) + " -o " + quote(dir_ / "good.eodm") + " --resolution 0.5 -q").status, 0);
  const std::string r = "--resolution 0.1";
  refused(file("empty.pcd", ""), "empty.pcd:1: empty file", r);
  refused(file("noz.pcd", with(ok, "FIELDS x y z", "FIELDS x y w")), "noz.pcd:2: FIELDS has no 'z'", r);
  refused(file("twox.pcd", with(ok, "FIELDS x y z", "FIELDS x y x")), "FIELDS names 'x' twice", r);
  refused(file("type.pcd", with(ok, "TYPE F F F", "TYPE F F D")), "type.pcd:4: TYPE 'D' of field 'z' is not I, U or F", r);
  refused(file("size.pcd", with(ok, "SIZE 4 4 4", "SIZE 4 4 3")), "size.pcd:3: SIZE '3' of field 'z' is not 1, 2, 4 or 8", r);
  refused(file("f2.pcd", with(ok, "SIZE 4 4 4", "SIZE 4 4 2")), "floats are 4 or 8 bytes", r);
  refused(file("intx.pcd", with(ok, "TYPE F F F", "TYPE U F F")), "intx.pcd:4: field 'x' is TYPE U: x, y and z must be TYPE F", r);
  refused(file("count.pcd", with(ok, "COUNT 1 1 1", "COUNT 1 1")), "count.pcd:5: COUNT has 2 values for the 3 FIELDS", r);
  refused(file("countz.pcd", with(ok, "COUNT 1 1 1", "COUNT 1 1 2")), "field 'z' has COUNT 2", r);
  refused(file("sizes.pcd", with(ok, "SIZE 4 4 4", "SIZE 4 4 4 4")), "SIZE has 4 values for the 3 FIELDS", r);
  refused(file("data.pcd", with(ok, "DATA ascii", "DATA binary_lzma")), "data.pcd:10: DATA 'binary_lzma' is not ascii, binary or binary_compressed", r);
  refused(file("version.pcd", with(ok, "VERSION 0.7", "VERSION 0.6")), "version.pcd:1: VERSION '0.6': eodmc reads PCD v0.7", r);
  refused(file("order.pcd", with(ok, "SIZE 4 4 4\nTYPE F F F", "TYPE F F F\nSIZE 4 4 4")), "order.pcd:3: TYPE where SIZE should come", r);
  refused(file("twice.pcd", with(ok, "HEIGHT 1\n", "HEIGHT 1\nHEIGHT 1\n")), "twice.pcd:8: HEIGHT appears twice (first on line 7)", r);
  refused(file("points.pcd", with(ok, "POINTS 2", "POINTS 5")), "points.pcd:9: POINTS 5 is not WIDTH x HEIGHT = 2 x 1 = 2", r);
  refused(file("hex.pcd", with(ok, "WIDTH 2", "WIDTH 0x2")), "hex.pcd:6: WIDTH '0x2' is not a whole number", r);
  refused(file("zero.pcd", with(ok, "HEIGHT 1", "HEIGHT 0")), "HEIGHT '0' is not a whole number from 1", r);
  refused(file("view.pcd", with(ok, "VIEWPOINT 0 0 0", "VIEWPOINT nan 0 0")), "view.pcd:8: VIEWPOINT value 'nan' is not a decimal number", r);
  refused(file("view6.pcd", with(ok, "VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 1 0 0")), "takes 7 values, not 6", r);
  refused(file("entry.pcd", with(ok, "HEIGHT 1", "HEIGHT 1\nCOLOUR red")), "entry.pcd:8: 'COLOUR' is not a PCD v0.7 header entry", r);
  refused(file("nul.pcd", with(ok, "HEIGHT 1", std::string("HEIGHT 1\0", 9))), "nul.pcd:7: binary data (byte 0x00) in the header", r);
  refused(file("nodata.pcd", "VERSION 0.7\nFIELDS x y z\n# then nothing\n"), "nodata.pcd:3: the file ends after this line, in the header: no SIZE, ..., DATA line", r);
  refused(file("long.pcd", "VERSION 0.7\nFIELDS x y z" + std::string(100000, 'a') + "\n"), "longer than 64 KiB", r);
}

TEST_F(HostileInput, PcdHeadersThatLieAboutTheirData) {
  const eodm::test::PcdCloud cloud = smallCloud(10);
  const std::string binary = eodm::test::pcdBinary(cloud), compressed = eodm::test::pcdCompressed(cloud);
  const std::string r = "--resolution 0.1";
  // POINTS larger than the data.
  refused(file("more.pcd", with(with(binary, "WIDTH 10", "WIDTH 1000"), "POINTS 10", "POINTS 1000")),
          "more.pcd:10: POINTS 1000 of 36 bytes each need 36000 bytes of binary data, but the file holds 360 after its header", r);
  // WIDTH x HEIGHT of 2^64 points, in a few hundred bytes: nothing is allocated for them.
  const std::string huge = "WIDTH 4294967295\nHEIGHT 4294967295";
  const std::string hugePoints = "POINTS 18446744065119617025";
  refused(file("huge.pcd", with(with(binary, "WIDTH 10\nHEIGHT 1", huge), "POINTS 10", hugePoints)),
          "need more than 2^64 bytes of binary data", r);
  refused(file("huge-ascii.pcd",
               with(with(pcdHeader(2) + "0 0 0\n1 1 1\n", "WIDTH 2\nHEIGHT 1", huge), "POINTS 2", hugePoints)),
          "huge-ascii.pcd:12: the file ends after 2 of POINTS 18446744065119617025 points", r);
  refused(file("huge-compressed.pcd", with(with(compressed, "WIDTH 10\nHEIGHT 1", huge), "POINTS 10", hugePoints)),
          "but POINTS 18446744065119617025 of 32 bytes each (the fields but padding) make more than 2^64", r);
  // Bytes after the data other than PCL 1.7's zero padding; the padding itself is read.
  refused(file("trailing.pcd", binary + "junk"), "trailing.pcd: byte " + std::to_string(binary.size()) + ": 4 bytes after the point data", r);
  const RunResult padded = run(quote(EODMC_PATH) + " build " + quote(file("padded.pcd", binary + std::string(3000, '\0'))) +
                               " -o " + quote(dir_ / "padded.eodm") + " -q " + r);
  EXPECT_EQ(padded.status, 0) << padded.err;
  // ascii lines that are not points of the FIELDS.
  const std::string head = pcdHeader(2);
  refused(file("values.pcd", head + "0 0 0\n1 1\n"), "values.pcd:12: a point of 2 values, where the FIELDS make 3", r);
  refused(file("float.pcd", head + "0 0 0\n1 1e 1\n"), "float.pcd:12: y '1e' is not a 4-byte float", r);
  refused(file("beyond.pcd", head + "0 0 0\n1 1 1\n2 2 2\n"), "beyond.pcd:13: a point beyond POINTS 2", r);
  refused(file("cut.pcd", head + "0 0 0\n1 1 1"), "cut.pcd:12: the last point's line has no newline at its end", r);
  refused(file("control.pcd", head + "0 0 0\n1 \x01 1\n"), "control.pcd:12: binary data (byte 0x01)", r);
}

TEST_F(HostileInput, PcdCompressedSizesThatLie) {
  const eodm::test::PcdCloud cloud = smallCloud(300);
  const std::string compressed = eodm::test::pcdCompressed(cloud);
  const size_t data = compressed.find("DATA binary_compressed\n") + 23;
  const std::string header = compressed.substr(0, data), body = compressed.substr(data + 8);
  const uint32_t unpacked = 300 * 32, packed = static_cast<uint32_t>(body.size());
  const std::string at = "byte " + std::to_string(data);
  const std::string r = "--resolution 0.1";
  refused(file("c-long.pcd", header + le32(packed + 100) + le32(unpacked) + body),
          at + ": binary_compressed data of " + std::to_string(packed + 100) + " compressed bytes, but the file holds " +
              std::to_string(packed),
          r);
  refused(file("c-zero.pcd", header + le32(0) + le32(unpacked) + body), "data of 0 compressed bytes", r);
  refused(file("u-wrong.pcd", header + le32(packed) + le32(unpacked + 4) + body),
          at + ": binary_compressed data of 9604 bytes, but POINTS 300 of 32 bytes each (the fields but padding) make 9600", r);
  refused(file("ratio.pcd", header + le32(2) + le32(unpacked) + body.substr(0, 2)),
          "2 compressed bytes cannot unpack to 9600: LZF unpacks at most 88 bytes from each", r);
  refused(file("short.pcd", header + le32(packed / 2) + le32(unpacked) + body.substr(0, packed / 2)),
          "the binary_compressed data", r);
  refused(file("garbage.pcd", header + le32(packed) + le32(unpacked) + std::string(packed, char(0xE7))),
          "the binary_compressed data", r);
  refused(file("c-trailing.pcd", header + le32(packed - 8) + le32(unpacked) + body), "8 bytes after the point data", r);
  refused(file("sizes.pcd", header + "\x01\x02"), at + ": the file ends before the binary_compressed sizes", r);
  // The compressed and unpacked bytes are held at once, within --max-memory (which the reader
  // checks before it allocates them: PcdInput.MemoryStaysWithinMaxMemory).
  refused(file("memory.pcd", compressed), "more than --max-memory 4.0 KiB", "--resolution 0.1 --max-memory 4K");
}

TEST_F(HostileInput, PcdTruncatedAtEveryTenthOfItsLength) {
  const eodm::test::PcdCloud cloud = smallCloud(300);
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"ascii", eodm::test::pcdAscii(cloud)},
                                    {"binary", eodm::test::pcdBinary(cloud)},
                                    {"compressed", eodm::test::pcdCompressed(cloud)}}) {
    const RunResult whole = run(quote(EODMC_PATH) + " build " + quote(file(name + ".pcd", bytes)) + " -o " +
                                quote(dir_ / (name + ".eodm")) + " --resolution 0.1 -q");
    EXPECT_EQ(whole.status, 0) << whole.err;
    for (int tenth = 1; tenth <= 9; ++tenth)
      refused(file(name + "-" + std::to_string(tenth) + ".pcd", bytes.substr(0, bytes.size() * tenth / 10)), "",
              "--resolution 0.1");
  }
}

TEST_F(HostileInput, PcdPointsWithoutAReturnAndInfinitePoints) {
  const std::string r = "--resolution 0.1";
  refused(file("nan.pcd", pcdHeader(2) + "nan 0 0\n0 nan 0\n"), "no point has finite coordinates: all 2 are NaN", r);
  refused(file("inf.pcd", pcdHeader(3) + "0 0 0\nnan 0 inf\n1 -inf 1\n"),
          "inf.pcd:13: point 2 has y = -inf: only NaN marks a point without a return", r);
  std::vector<std::array<double, 3>> points = {{0, 0, 0}, {1, 1, 1}, {2, HUGE_VAL, 2}};
  refused(file("inf-binary.pcd", eodm::test::pcdBinary(eodm::test::xyzCloud(points))), "byte ", r);
  // NaN points are skipped and counted, the others built.
  const RunResult ok = run(quote(EODMC_PATH) + " build " + quote(file("some.pcd", pcdHeader(3) + "nan 0 0\n0 0 0\n1 1 1\n")) +
                           " -o " + quote(dir_ / "some.eodm") + " " + r);
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_TRUE(contains(ok.out, "2 binned, 1 without a return (NaN) skipped")) << ok.out;
}

TEST_F(HostileInput, PcdWorldsTooLargeAndOptionsThatMakeNoMap) {
  refused(file("far.pcd", pcdHeader(2) + "0 0 0\n1000 0 0\n"),
          "far.pcd: the occupied voxels span 100003 voxels along x with the margin, more than the 65536 a map holds",
          "--resolution 0.01");
  refused(file("farther.pcd", pcdHeader(2) + "0 0 0\n0 0 100000\n"), "farther.pcd:12: the cloud reaches 2^20 voxels",
          "--resolution 0.01");
  refused(file("beyond.pcd", pcdHeader(1) + "1e30 0 0\n"), "beyond.pcd:11: x = 1.0000000150474662e+30 lies beyond 2^40 voxels", "--resolution 0.1");
  const fs::path ok = file("ok.pcd", pcdHeader(2) + "0 0 0\n1 1 1\n");
  refused(ok, "ok.pcd: a point cloud needs --resolution");
  refused(ok, "the resolution (voxel size) must be a positive number", "--resolution 1e-320");
  refused(ok, "--unknown occupied without --free-space rays makes every voxel an obstacle", "--resolution 0.1 --unknown occupied");
  refused(ok, "--free-space rays changes nothing while unknown space is free", "--resolution 0.1 --free-space rays");
  refused(ok, "--sensor-origin is where the rays start", "--resolution 0.1 --sensor-origin 0,0,0");
  refused(ok, "--origin does not apply to PCD point cloud input", "--resolution 0.1 --origin 0,0,0");
  refused(ok, "no voxel holds --min-points 2 points (the fullest holds 1)", "--resolution 0.1 --min-points 2");
  // The distinct voxels are counted against --max-memory as they are binned (as the reader
  // counts them: PcdInput.MemoryStaysWithinMaxMemory).
  std::string many = pcdHeader(20000);
  for (int i = 0; i < 20000; ++i) many += std::to_string(i % 100) + " " + std::to_string(i / 100) + " 0\n";
  refused(file("many.pcd", many), "more than --max-memory 256.0 KiB", "--resolution 0.5 --max-memory 256K");
}

// A .lin world of 2^levels voxels a side with `count` voxels scattered at random: cheap to
// describe, costly to build.
std::string scatteredVoxels(int levels, int count) {
  const uint32_t edge = 1u << levels;
  std::string lin = std::to_string(levels) + "\n" + std::to_string(edge) + " " + std::to_string(edge) + " " +
                    std::to_string(edge) + "\n";
  uint32_t seed = 1;
  for (int i = 0; i < count; ++i) {
    std::string code;
    uint32_t xyz[3];
    for (uint32_t& c : xyz) c = (seed = seed * 1103515245u + 12345u) >> 7 & (edge - 1);
    for (int l = levels - 1; l >= 0; --l)
      code += char('0' + (((xyz[2] >> l) & 1) * 4 + ((xyz[1] >> l) & 1) * 2 + ((xyz[0] >> l) & 1)));
    lin += code + " " + std::to_string(levels) + "\n";
  }
  return lin;
}

std::string btHeader(const std::string& lines) { return "# Octomap OcTree binary file\n" + lines + "data\n"; }

TEST_F(HostileInput, OctomapHeadersAreReadStrictly) {
  const std::string node(2, '\0');  // one node with no children
  refused(file("hex.bt", btHeader("id OcTree\nsize 0x08\nres 0.1\n") + node), "size '0x08' is not a node count");
  refused(file("frac.bt", btHeader("id OcTree\nsize 1.5\nres 0.1\n") + node), "size '1.5' is not a node count");
  refused(file("neg.bt", btHeader("id OcTree\nsize -1\nres 0.1\n") + node), "is not a node count");
  refused(file("big.bt", btHeader("id OcTree\nsize 99999999999\nres 0.1\n") + node), "is not a node count");
  refused(file("hexres.bt", btHeader("id OcTree\nsize 1\nres 0x1p-3\n") + node), "res '0x1p-3' is not a decimal number");
  refused(file("nan.bt", btHeader("id OcTree\nsize 1\nres nan\n") + node), "is not a decimal number");
  refused(file("huge.bt", btHeader("id OcTree\nsize 1\nres 1e307\n") + node), "resolution");
  refused(file("tiny.bt", btHeader("id OcTree\nsize 1\nres 1e-320\n") + node), "resolution");
  refused(file("twice.bt", btHeader("id OcTree\nsize 1\nres 0.1\nres 0.2\n") + node), "'res' appears twice");
  refused(file("bogus.bt", btHeader("id Bogus\nsize 1\nres 0.1\n") + node), "tree type 'Bogus'");
  // A .ot of a type liboctomap does not know: its complaint on the C stream stays out of the
  // one error line.
  const fs::path ot = file("bogus.ot", std::string("# Octomap OcTree file\nid Bogus\nsize 1\nres 0.1\ndata\n") +
                                           std::string{0, 0, char(0x80), 0x3f, 0});
  refused(ot, "liboctomap cannot read tree type 'Bogus'");
  const RunResult r = run(quote(EODMC_PATH) + " build " + quote(ot) + " -o " + quote(dir_ / "never.eodm"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // A declared node count the stream does not hold.
  refused(file("short.bt", btHeader("id OcTree\nsize 4000000000\nres 0.1\n") + node), "nodes");
}

TEST_F(HostileInput, GridImagesAreBoundedByTheirBytes) {
  file("huge.pgm", "P5\n65536 65536\n255\n" + std::string(80, '\0'));
  refused(file("huge.yaml", "image: huge.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "PGM pixel data is truncated",
          "", dir_ / "huge.pgm");
  file("text.pgm", "P2\n60000 60000\n255\n0 0 0\n");
  refused(file("text.yaml", "image: text.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "truncated", "",
          dir_ / "text.pgm");
  file("wide.pgm", "P5\n70000 1\n255\n" + std::string(70000, '\0'));
  refused(file("wide.yaml", "image: wide.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "out of range", "",
          dir_ / "wide.pgm");
  // A PNG header that declares 60000 x 60000 pixels, then nothing: refused before decoding.
  auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  // The chunk's CRC is right, so that libpng accepts the header and the size check itself is
  // what refuses it (a bad CRC would be refused by libpng first, and hide a missing check).
  auto crc32 = [](const std::string& bytes) {
    uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : bytes) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  const std::string ihdr = "IHDR" + be32(60000) + be32(60000) + std::string{8, 0, 0, 0, 0};
  // Then the start of a deflate stream and the end: libpng reads the header up to the first
  // IDAT, and the pixels are never reached.
  const std::string idat = "IDAT" + std::string("\x78\x9c", 2), iend = "IEND";
  std::string png = "\x89PNG\r\n\x1a\n" + be32(13) + ihdr + be32(crc32(ihdr)) + be32(2) + idat + be32(crc32(idat)) +
                    be32(0) + iend + be32(crc32(iend));
  file("bomb.png", png);
  const RunResult r = run(std::string(kLimit) + "exec timeout 60 " + quote(EODMC_PATH) + " build " +
                          quote(file("bomb.yaml", "image: bomb.png\nresolution: 0.05\norigin: [0, 0, 0]\n")) + " -o " +
                          quote(dir_ / "never.eodm"));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "bomb.png")) << r.err;
  EXPECT_TRUE(contains(r.err, "declares 60000 x 60000")) << r.err;  // the size check, not libpng
  EXPECT_FALSE(fs::exists(dir_ / "never.eodm"));
}

// Query files may be pipes and devices (docs/cli.md), read to their end; a line is at most 4096
// bytes, so an endless one (/dev/zero: no newline ever) is refused at that length, in bounded
// memory and time, writing nothing.
TEST_F(HostileInput, AnEndlessQueryLineIsRefusedAtItsLength) {
  const fs::path lin = file("one.lin", "levels 3\n8 8 8\n0 1\n");
  const std::string map = (dir_ / "one.eodm").string();
  ASSERT_EQ(run(quote(EODMC_PATH) + " build " + quote(lin) + " -o " + quote(map) + " -q").status, 0);
  for (const char* flag : {"--in", "--segments"}) {
    const RunResult r = run(std::string(kLimit) + "exec timeout 60 " + quote(EODMC_PATH) + " query " + quote(map) + " " +
                            flag + " /dev/zero --out " + quote(dir_ / "never.csv"));
    EXPECT_EQ(r.status, 1) << flag << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "/dev/zero:1: longer than 4096 bytes")) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "never.csv"));
  }
  // A line of 4096 bytes is read; the last line needs no newline. One of 4097 is refused, on a
  // line of its own or the last one.
  const std::string longLine = "1 2 3 0.5" + std::string(4096 - 9, ' ');
  RunResult r = run(quote(EODMC_PATH) + " query " + quote(map) + " --in " +
                    quote(file("long.txt", longLine + "\n4 4 4 1")) + " --out " + quote(dir_ / "ok.csv"));
  EXPECT_EQ(r.status, 0) << r.err;
  for (const std::string& lines : {"4 4 4 1\n" + longLine + " \n4 4 4 1\n", "4 4 4 1\n" + longLine + " "}) {
    r = run(quote(EODMC_PATH) + " query " + quote(map) + " --in " + quote(file("longer.txt", lines)) + " --out " +
            quote(dir_ / "never.csv"));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(contains(r.err, "longer.txt:2: longer than 4096 bytes")) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "never.csv"));
  }
}

// Numbers in a map's .yaml are written in full: an exponent needs its digits.
TEST_F(HostileInput, YamlNumbersNeedTheirExponentDigits) {
  file("two.pgm", std::string("P5\n2 2\n255\n") + std::string(4, char(255)));
  for (const char* resolution : {"0.05e", "1e+", "5E-"})
    refused(file(std::string("e") + resolution + ".yaml",
                 std::string("image: two.pgm\nresolution: ") + resolution + "\norigin: [0, 0, 0]\n"),
            "resolution");
}

// A pixel above maxval is refused in a binary PGM as in a text one (it would scale past 255
// and wrap into an obstacle), naming the pixel.
TEST_F(HostileInput, PgmPixelsAboveMaxvalAreRefusedInBothEncodings) {
  file("p5.pgm", std::string("P5\n2 2\n100\n") + std::string{0, 0, char(200), 0});
  refused(file("p5.yaml", "image: p5.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"),
          "PGM pixel 2 (row 1, column 0) is 200, above maxval 100", "", dir_ / "p5.pgm");
  file("p5wide.pgm", "P5\n2 1\n300\n" + std::string{0, 0, char(0x01), char(0x2D)});
  refused(file("p5wide.yaml", "image: p5wide.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"),
          "PGM pixel 1 (row 0, column 1) is 301, above maxval 300", "", dir_ / "p5wide.pgm");
  file("p2.pgm", "P2\n2 2\n100\n0 0 200 0\n");
  refused(file("p2.yaml", "image: p2.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"),
          "PGM pixel 2 (row 1, column 0) is 200, above maxval 100", "", dir_ / "p2.pgm");
}

// A ROS .yaml's image name is read whole or refused: an unterminated quote, or a '#' in an
// unquoted name, is an error rather than a name cut short; a quoted '#' and comments are fine.
TEST_F(HostileInput, YamlImageNamesAreNeverCutShort) {
  file("a#b.pgm", std::string("P5\n2 2\n255\n") + std::string{0, char(254), char(254), char(254)});
  refused(file("open.yaml", "image: \"a#b.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "open.yaml:1: the image name");
  refused(file("open.yaml", "image: \"a#b.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "unterminated quote");
  refused(file("hash.yaml", "image: a#b.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "holds a '#': quote the name");
  refused(file("after.yaml", "image: 'a#b.pgm' x\nresolution: 0.05\norigin: [0, 0, 0]\n"), "unterminated quote");
  const fs::path ok = file("ok.yaml", "image: \"a#b.pgm\"  # the image\nresolution: 0.05 # metres\norigin: [0, 0, 0]\n");
  const RunResult r = run(quote(EODMC_PATH) + " build " + quote(ok) + " -o " + quote(dir_ / "ok.eodm") + " -q");
  EXPECT_EQ(r.status, 0) << r.err;
}

// info reads a packed map's frame to its end as unpack does: what unpack refuses, info refuses.
TEST_F(HostileInput, InfoRefusesThePackedFilesUnpackRefuses) {
  const fs::path lin = file("one.lin", "2\n4 4 0\n0 2\n"), packed = dir_ / "one.zst";
  ASSERT_EQ(run(quote(EODMC_PATH) + " build " + quote(lin) + " -o " + quote(packed) + " --zstd -q").status, 0);
  const std::string frame = eodm::test::slurpFile(packed);
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"two.zst", frame + frame},
                                    {"trailing.zst", frame + "junk"}}) {
    const fs::path p = file(name, bytes);
    for (const char* command : {" info ", " unpack "}) {
      SCOPED_TRACE(name + command);
      const RunResult r = run(quote(EODMC_PATH) + command + quote(p) +
                              (std::string(command) == " unpack " ? " -o " + quote(dir_ / "never.eodm") : ""));
      EXPECT_EQ(r.status, 1);
      EXPECT_TRUE(contains(r.err, p.string() + ": bytes after the zstd frame")) << r.err;
    }
  }
  EXPECT_EQ(run(quote(EODMC_PATH) + " info " + quote(packed)).status, 0);
  EXPECT_FALSE(fs::exists(dir_ / "never.eodm"));
}

TEST_F(HostileInput, YamlKeysThresholdsAndModes) {
  file("ok.pgm", std::string("P5\n2 2\n255\n") + std::string{0, char(254), char(254), char(254)});
  auto yaml = [&](const std::string& name, const std::string& extra) {
    return file(name, "image: ok.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n" + extra);
  };
  refused(yaml("dup.yaml", "resolution: 0.1\n"), "'resolution' appears twice");
  refused(yaml("occ.yaml", "occupied_thresh: 5\n"), "thresholds must lie in [0, 1]");
  refused(yaml("order.yaml", "occupied_thresh: 0.2\nfree_thresh: 0.3\n"), "free_thresh < occupied_thresh");
  refused(yaml("raw.yaml", "mode: raw\n"), "mode 'raw' is not supported");
  refused(file("res.yaml", "image: ok.pgm\nresolution: 1e-320\norigin: [0, 0, 0]\n"), "resolution");
  refused(file("hex.yaml", "image: ok.pgm\nresolution: 0x10\norigin: [0, 0, 0]\n"), "is not a decimal number");
  refused(file("org.yaml", "image: ok.pgm\nresolution: 0.05\norigin: [1e308, 0, 0]\n"), "origin");
}

// --resolution and --origin follow the readers' one rule for units (eodm/world_units.hpp), which
// Map::open applies to a header too: no map whose every point is outside.
TEST_F(HostileInput, VoxelUnitsOnTheCommandLineFollowTheReadersRule) {
  const fs::path lin = file("one.lin", "2\n4 4 0\n0 2\n"), map = file("one.map", "type octile\nheight 1\nwidth 1\nmap\n@\n");
  for (const fs::path& input : {lin, map}) {
    refused(input, "the resolution (voxel size) must be a positive number", "--resolution 1e-320");
    refused(input, "the resolution (voxel size) must be a positive number", "--resolution 1e305");
    refused(input, "the origin must be finite and within 2^40 voxels of 0", "--origin 1e300,0");
    refused(input, "the origin must be finite and within 2^40 voxels of 0", "--resolution 0.001 --origin 0,2e9");
  }
}

TEST_F(HostileInput, MovingAiHeadersAndRows) {
  refused(file("frac.map", "type octile\nheight 2.5\nwidth 2\nmap\n..\n..\n"), "height must be a whole number");
  refused(file("dup.map", "type octile\nheight 2\nheight 3\nwidth 2\nmap\n..\n..\n"), "height appears twice");
  refused(file("claim.map", "type octile\nheight 65536\nwidth 65536\nmap\n"), "the map has 0 rows");
  refused(file("more.map", "type octile\nheight 1\nwidth 2\nmap\n..\n..\n"), "more rows than the header's height");
}

TEST_F(HostileInput, NonRegularFilesAndLongTokens) {
  const fs::path fifo = dir_ / "pipe.map";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  refused(fifo, "not a regular file");
  const fs::path fifoImage = dir_ / "pipe.pgm";
  ASSERT_EQ(::mkfifo(fifoImage.c_str(), 0600), 0);
  refused(file("pipe.yaml", "image: pipe.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "not a regular file", "",
          fifoImage);
  // A 3 MB token is quoted shortened, with its length.
  refused(file("long.lin", "4\n16 16 0\n" + std::string(3000000, '7') + " 4\n"), "(3000000 bytes)");
}

// A FIFO as the input of every command that reads a map or a .lin is refused before it is
// opened, with the message naming it; under a timeout, since opening one would block for ever.
TEST_F(HostileInput, EveryReaderRefusesAFifoWithoutBlocking) {
  const fs::path map = dir_ / "pipe.eodm", lin = dir_ / "pipe.lin", out = dir_ / "never.eodm";
  ASSERT_EQ(::mkfifo(map.c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(lin.c_str(), 0600), 0);
  const std::string m = quote(map), o = quote(out);
  for (const std::string& args :
       {"build " + quote(lin) + " -o " + o, "verify " + m, "verify --quick " + m, "info " + m, "pack " + m + " -o " + o,
        "unpack " + m + " -o " + o, "install " + m + " " + o, "query " + m + " --random 3 --radius 1",
        "render " + m + " -o " + quote(dir_ / "never.png"), "view " + m + " --port 0"}) {
    SCOPED_TRACE(args);
    const RunResult r = run("exec timeout 20 " + quote(EODMC_PATH) + " " + args);
    EXPECT_NE(r.status, 124) << "blocked on the FIFO";
    EXPECT_EQ(r.status, 1);
    const fs::path named = args.rfind("build", 0) == 0 ? lin : map;
    EXPECT_TRUE(contains(r.err, named.string() + ": not a regular file (a FIFO)")) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }

  // An atlas whose manifest is a FIFO, for every command that reads or writes an atlas: the
  // manifest is opened as a map is (eodm/regular_file.hpp), by readers and writers alike.
  const fs::path lin2 = file("one.lin", "2\n4 4 0\n0 2\n"), spheres = file("q.txt", "1 1 0.5\n");
  const fs::path good = dir_ / "good.atlas", fifoAtlas = dir_ / "fifo.atlas";
  ASSERT_EQ(run(quote(EODMC_PATH) + " atlas build " + quote(lin2) + " -o " + quote(good) + " --tile-size 2 -q").status, 0);
  fs::create_directories(fifoAtlas / "tiles");
  const fs::path manifest = fifoAtlas / "manifest.eodm-atlas";
  ASSERT_EQ(::mkfifo(manifest.c_str(), 0600), 0);
  const std::string f = quote(fifoAtlas), g = quote(good), q = quote(spheres), png = quote(dir_ / "never.png");
  // A tile that is a FIFO, for every command that reads tiles: every tile of a copy replaced by one.
  const fs::path fifoTiles = dir_ / "tiles.atlas";
  fs::copy(good, fifoTiles, fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(fifoTiles / "tiles")) {
    fs::remove(e.path());
    ASSERT_EQ(::mkfifo(e.path().c_str(), 0600), 0);
  }
  const std::string t = quote(fifoTiles);
  struct Case {
    std::string args;
    std::string named;  // the FIFO the message names
  };
  const std::string tiles = (fifoTiles / "tiles").string() + "/";
  const Case cases[] = {
      {"verify " + f, manifest},
      {"verify --quick " + f, manifest},
      {"info " + f, manifest},
      {"query " + f + " --in " + q, manifest},
      {"query " + f + " --segments " + q, manifest},
      {"render " + f + " -o " + png, manifest},
      {"atlas info " + f, manifest},
      {"atlas query " + f + " --in " + q, manifest},
      {"atlas update " + f + " " + quote(lin2), manifest},
      {"atlas gc " + f + " --keep 1", manifest},
      {"atlas diff " + f + " " + g, manifest},
      {"atlas diff " + g + " " + f, manifest},
      {"atlas pull " + f + " " + quote(dir_ / "never.atlas"), manifest},
      {"atlas pull " + g + " " + f, manifest},
      {"atlas build " + quote(lin2) + " -o " + f + " --tile-size 2", manifest},
      {"verify " + t, tiles},
      {"verify --quick " + t, tiles},
      {"query " + t + " --in " + q, tiles},
      {"render " + t + " -o " + png, tiles},
      {"atlas query " + t + " --in " + q, tiles},
      {"atlas pull " + t + " " + quote(dir_ / "never.atlas"), tiles},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const RunResult r = run("exec timeout 20 " + quote(EODMC_PATH) + " " + c.args);
    EXPECT_NE(r.status, 124) << "blocked on the FIFO";
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(contains(r.err, c.named)) << r.err;
    EXPECT_TRUE(contains(r.err, ": not a regular file (a FIFO)")) << r.err;
    EXPECT_TRUE(fs::is_fifo(manifest));
    EXPECT_FALSE(fs::exists(dir_ / "never.png"));
  }

  // The files of spheres and segments are text streams: a FIFO (or a pipe, or `-`) is read.
  const fs::path mapFile = dir_ / "one.eodm", fifoIn = dir_ / "spheres.fifo";
  ASSERT_EQ(run(quote(EODMC_PATH) + " build " + quote(lin2) + " -o " + quote(mapFile) + " -q").status, 0);
  ASSERT_EQ(::mkfifo(fifoIn.c_str(), 0600), 0);
  const RunResult piped = run("printf '1 1 0.5\\n' > " + quote(fifoIn) + " & timeout 20 " + quote(EODMC_PATH) + " query " +
                              quote(mapFile) + " --in " + quote(fifoIn) + "; s=$?; wait; exit $s");
  EXPECT_EQ(piped.status, 0) << piped.err;
  EXPECT_TRUE(contains(piped.out, "1,1,0.5,")) << piped.out;
}

// Every command writes its output by one rule (temporary_file.hpp): a device or FIFO in place,
// symbolic links followed to the file they name (which is replaced, the links kept), a link to
// nothing refused, the replaced file's mode and owner kept, the input itself never the output.
TEST_F(HostileInput, OutputsAreReplacedByOneRule) {
  const fs::path lin = file("one.lin", "2\n4 4 0\n0 2\n"), map = dir_ / "one.eodm", packed = dir_ / "one.zst";
  ASSERT_EQ(run(quote(EODMC_PATH) + " build " + quote(lin) + " -o " + quote(map) + " --zstd -q").status, 0);
  fs::rename(map, packed);
  ASSERT_EQ(run(quote(EODMC_PATH) + " unpack " + quote(packed) + " -o " + quote(map)).status, 0);
  const std::string bytes = eodm::test::slurpFile(map);

  // A FIFO gets the bytes and stays a FIFO; /dev/null stays a device; /dev/full says it is full.
  const fs::path fifo = dir_ / "out.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // The reader is waited for before "got" is read: it may still be writing when unpack ends.
  RunResult r = run("cat " + quote(fifo) + " > " + quote(dir_ / "got") + " & timeout 20 " + quote(EODMC_PATH) +
                    " unpack " + quote(packed) + " -o " + quote(fifo) + "; s=$?; wait; exit $s");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(eodm::test::slurpFile(dir_ / "got"), bytes);
  EXPECT_EQ(run(quote(EODMC_PATH) + " unpack " + quote(packed) + " -o /dev/null").status, 0);
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  if (fs::exists("/dev/full")) {
    r = run(quote(EODMC_PATH) + " unpack " + quote(packed) + " -o /dev/full");
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(contains(r.err, "/dev/full")) << r.err;
    EXPECT_TRUE(fs::is_character_file("/dev/full"));
  }

  // Through a symbolic link: the file it names is replaced, the link stays, for every command.
  const fs::path real = file("real.eodm", "old"), link = dir_ / "link.eodm";
  fs::create_symlink(real, link);
  for (const std::string& args : {"build " + quote(lin) + " -o " + quote(link) + " -q", "unpack " + quote(packed) + " -o " + quote(link),
                                  "install " + quote(map) + " " + quote(link),
                                  "pack " + quote(map) + " -o " + quote(link),
                                  "query " + quote(map) + " --random 2 --radius 1 --out " + quote(link)}) {
    SCOPED_TRACE(args);
    std::ofstream(real) << "old";
    r = run(quote(EODMC_PATH) + " " + args);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_NE(eodm::test::slurpFile(real), "old");
  }
  fs::create_symlink(dir_ / "nowhere.eodm", dir_ / "dangling.eodm");
  r = run(quote(EODMC_PATH) + " build " + quote(lin) + " -o " + quote(dir_ / "dangling.eodm"));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "a symbolic link to nothing")) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "nowhere.eodm"));

  // install keeps the mode (and, as root, the owner) of the map it replaces.
  const fs::path kept = dir_ / "kept.eodm";
  std::ofstream(kept) << "old";
  fs::permissions(kept, fs::perms::owner_read | fs::perms::owner_write);
  const bool root = ::geteuid() == 0;
  if (root) {
    ASSERT_EQ(::chown(kept.c_str(), 65534, 65534), 0);
  }
  EXPECT_EQ(run(quote(EODMC_PATH) + " install " + quote(map) + " " + quote(kept)).status, 0);
  struct stat st {};
  ASSERT_EQ(::stat(kept.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  if (root) {
    EXPECT_EQ(st.st_uid, 65534u);
  }
  EXPECT_EQ(eodm::test::slurpFile(kept), bytes);

  // Nor is any file the input names: a ROS map's image.
  const std::string image = std::string("P5\n2 2\n255\n") + std::string{0, char(254), char(254), char(254)};
  file("image.pgm", image);
  const fs::path yaml = file("image.yaml", "image: image.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  r = run(quote(EODMC_PATH) + " build " + quote(yaml) + " -o " + quote(dir_ / "image.pgm"));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "is the input " + (dir_ / "image.pgm").string() + " itself")) << r.err;
  EXPECT_EQ(eodm::test::slurpFile(dir_ / "image.pgm"), image);

  // The input is never the output, by its own name, a hard link or a symbolic link.
  fs::create_hard_link(lin, dir_ / "hard.lin");
  fs::create_symlink(lin, dir_ / "soft.lin");
  const std::string source = eodm::test::slurpFile(lin);
  for (const fs::path& out : {lin, dir_ / "hard.lin", dir_ / "soft.lin"}) {
    for (const char* command : {" build ", " convert "}) {
      SCOPED_TRACE(std::string(command) + out.string());
      r = run(quote(EODMC_PATH) + command + quote(lin) + " -o " + quote(out));
      EXPECT_EQ(r.status, 1);
      EXPECT_TRUE(contains(r.err, "is the input " + lin.string() + " itself")) << r.err;
      EXPECT_EQ(eodm::test::slurpFile(lin), source);
    }
  }

  // By one rule in every command that reads a file and writes one (Command::checkFiles): no
  // output may be any file the command reads, an atlas directory's manifest, tiles and kept
  // generations included, nor the directory it reads. Refused before anything is read or written.
  const fs::path spheres = file("q.txt", "1 1 0.5\n"), segments = file("s.txt", "0.5 0.5 3 3 0.25\n");
  const fs::path urdf = file("r.urdf", "<robot name=\"r\"/>\n"), atlas = dir_ / "one.atlas";
  ASSERT_EQ(run(quote(EODMC_PATH) + " atlas build " + quote(lin) + " -o " + quote(atlas) + " --tile-size 2 -q").status, 0);
  const fs::path manifest = atlas / "manifest.eodm-atlas";
  const fs::path tile = fs::directory_iterator(atlas / "tiles")->path();
  const fs::path generation = atlas / "generations" / "1.eodm-atlas";  // the build's, kept
  ASSERT_TRUE(fs::is_regular_file(generation));
  const std::string m = quote(map), q = quote(spheres), a = quote(atlas);
  struct Case {
    std::string args;
    fs::path source;  // what the output names, which must stay as it was
  };
  const Case cases[] = {
      {"pack " + m + " -o " + m, map},
      {"unpack " + quote(packed) + " -o " + quote(packed), packed},
      {"install " + m + " " + m, map},
      {"query " + m + " --random 2 --radius 1 --out " + m, map},
      {"query " + m + " --in " + q + " --out " + q, spheres},
      {"query " + m + " --segments " + quote(segments) + " --out " + quote(segments), segments},
      {"query " + m + " --robot " + quote(urdf) + " --joints 0 --out " + quote(urdf), urdf},
      {"render " + m + " -o " + m, map},
      {"render " + m + " --queries " + q + " -o " + q, spheres},
      {"query " + a + " --in " + q + " --out " + quote(manifest), manifest},
      {"render " + a + " -o " + quote(tile), tile},
      {"query " + a + " --in " + q + " --out " + quote(generation), generation},
      {"atlas query " + a + " --in " + q + " -o " + q, spheres},
      {"atlas query " + a + " --in " + q + " -o " + quote(manifest), manifest},
      {"atlas build " + quote(lin) + " -o " + quote(lin) + " --tile-size 2", lin},
      {"atlas update " + quote(lin) + " " + quote(lin), lin},
      {"atlas pull " + a + " " + a, atlas},
      {"atlas pull " + a + " " + quote(dir_ / "soft.atlas"), atlas},
  };
  fs::create_directory_symlink(atlas, dir_ / "soft.atlas");
  const std::string manifestBytes = eodm::test::slurpFile(manifest);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const std::string before = fs::is_directory(c.source) ? manifestBytes : eodm::test::slurpFile(c.source);
    r = run("exec timeout 20 " + quote(EODMC_PATH) + " " + c.args);
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(contains(r.err, "is the input " + c.source.string() + " itself")) << r.err;
    EXPECT_EQ(fs::is_directory(c.source) ? eodm::test::slurpFile(manifest) : eodm::test::slurpFile(c.source), before);
    EXPECT_EQ(eodm::test::slurpFile(manifest), manifestBytes);
  }
}

// A build interrupted by TERM, INT, HUP or KILL at any moment leaves no temporary beside its
// output, and an existing output keeps its old bytes.
TEST_F(HostileInput, InterruptedBuildsLeaveNothing) {
  // 40,000 scattered voxels in a 512^3 world: about a second to build, so that the signals land
  // in every stage, the write included.
  const fs::path input = file("big.lin", scatteredVoxels(9, 40000));
  const fs::path out = dir_ / "out.eodm";
  std::ofstream(out) << "old";
  // Unnamed temporaries (O_TMPFILE) leave nothing even after KILL; named ones, the fallback
  // where the filesystem has none, are removed by the TERM, INT and HUP handlers.
  for (const bool named : {false, true})
  for (const char* sig : {"TERM", "INT", "HUP", "KILL"})
    for (const char* after : {"0.05", "0.3", "0.6", "0.9"}) {
      if (named && std::string(sig) == "KILL") continue;
      SCOPED_TRACE(std::string(sig) + " after " + after + " s" + (named ? ", named temporaries" : ""));
      const RunResult r = run(std::string(named ? "EODMC_NAMED_TEMPORARIES=1 " : "") + quote(EODMC_PATH) + " build " +
                              quote(input) + " -o " + quote(out) + " --quiet & pid=$!; sleep " + after + "; kill -" +
                              sig + " $pid; wait $pid");
      for (const auto& e : fs::directory_iterator(dir_.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path().filename() << " is left";
      const std::string now = eodm::test::slurpFile(out);
      EXPECT_TRUE(now == "old" || now.substr(0, 4) == "EODM") << "a partial output";
      if (now != "old") std::ofstream(out) << "old";
    }
}

// A zstd frame declaring `declared` bytes: `head`, then zeros, compressed as a stream (the test
// never holds the unpacked bytes either).
std::string zstdFrame(const std::string& head, uint64_t declared) {
  ZSTD_CCtx* ctx = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(ctx, ZSTD_c_compressionLevel, 3);
  ZSTD_CCtx_setPledgedSrcSize(ctx, declared);
  std::string out, chunk(1 << 20, '\0'), buf(ZSTD_CStreamOutSize(), '\0');
  uint64_t fed = 0;
  while (fed < declared) {
    std::string piece = fed == 0 ? head + chunk.substr(head.size()) : chunk;
    piece.resize(std::min<uint64_t>(piece.size(), declared - fed));
    fed += piece.size();
    ZSTD_inBuffer in{piece.data(), piece.size(), 0};
    const ZSTD_EndDirective mode = fed == declared ? ZSTD_e_end : ZSTD_e_continue;
    for (bool done = false; !done;) {
      ZSTD_outBuffer o{buf.data(), buf.size(), 0};
      const size_t left = ZSTD_compressStream2(ctx, &o, &in, mode);
      out.append(buf.data(), o.pos);
      done = mode == ZSTD_e_end ? left == 0 : in.pos == in.size;
    }
  }
  ZSTD_freeCCtx(ctx);
  return out;
}

// eodmc unpack streams through a fixed buffer: a frame that declares 2 GiB is refused at its
// first bytes when they are not the .eodm header that declares the same size, within 1 GiB of
// address space; --max-size refuses larger maps before anything is unpacked.
TEST_F(HostileInput, UnpackIsBoundedWhateverTheFrameDeclares) {
  auto unpack = [&](const fs::path& packed, const std::string& options) {
    return run(std::string(kLimit) + "exec timeout 60 " + quote(EODMC_PATH) + " unpack " + quote(packed) + " -o " +
               quote(dir_ / "never.eodm") + " " + options);
  };
  const uint64_t twoGiB = uint64_t{2} << 30;
  const fs::path zeros = file("zeros.zst", zstdFrame("", twoGiB));
  EXPECT_LT(fs::file_size(zeros), 200000u);
  RunResult r = unpack(zeros, "");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "not a .eodm map (bad magic)")) << r.err;

  // A real map's header (its own fileSize) in front of 2 GiB.
  const fs::path lin = file("one.lin", "2\n4 4 0\n0 2\n");
  ASSERT_EQ(run(quote(EODMC_PATH) + " build " + quote(lin) + " -o " + quote(dir_ / "one.eodm") + " --quiet").status, 0);
  const std::string map = eodm::test::slurpFile(dir_ / "one.eodm");
  r = unpack(file("lie.zst", zstdFrame(map.substr(0, 512), twoGiB)), "");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "the frame declares 2147483648 bytes, the map's header " + std::to_string(map.size())))
      << r.err;

  const fs::path packed = file("one.zst", zstdFrame(map, map.size()));
  r = unpack(packed, "--max-size 513");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "over --max-size 513")) << r.err;
  // info reads only the header of a packed map, with the same checks.
  r = run(std::string(kLimit) + quote(EODMC_PATH) + " info " + quote(zeros));
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(contains(r.err, "not a .eodm map (bad magic)")) << r.err;
  r = run(quote(EODMC_PATH) + " info " + quote(packed));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "header only")) << r.out;
  EXPECT_TRUE(contains(r.out, "file         " + std::to_string(map.size()) + " bytes")) << r.out;

  r = unpack(packed, "");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(eodm::test::slurpFile(dir_ / "never.eodm"), map);
  fs::remove(dir_ / "never.eodm");
  EXPECT_FALSE(fs::exists(dir_ / "never.eodm"));
}

// --max-memory is a hard cap on measured use: 20,000 scattered voxels with face functions
// everywhere pass the up-front estimate (20 MiB) but would grow to most of a gigabyte; the
// build stops at the cap with the error, and writes nothing.
TEST_F(HostileInput, MaxMemoryIsAHardCap) {
  refused(file("scattered.lin", scatteredVoxels(10, 20000)), "more than --max-memory 100.0 MiB",
          "--max-list-length 0 --max-memory 100M");
}

}  // namespace
