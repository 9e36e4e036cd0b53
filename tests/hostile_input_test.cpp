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
