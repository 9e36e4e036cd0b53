// What the atlas tests share about directories and files: a fresh directory, a source made of
// boxes written as a .lin file for eodmc, and what an interrupted writer could leave behind.
#pragma once

#include <dirent.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "eodm/atlas_format.hpp"
#include "eodm/content_hash.hpp"
#include "eodm/crc32c.hpp"
#include "eodmc/node_list.hpp"
#include "oracle.hpp"

namespace eodm::test {

// Removes the directories (and their "-*" siblings) freshAtlasDirectory made once the test
// program ends, unless EODM_KEEP_TEST_DIRS is set (to look at them after a failure).
class TestDirectories : public ::testing::Environment {
 public:
  static TestDirectories& instance() {
    static TestDirectories* const registered =
        static_cast<TestDirectories*>(::testing::AddGlobalTestEnvironment(new TestDirectories));
    return *registered;
  }
  void add(const std::string& dir) { dirs_.push_back(dir); }
  void TearDown() override {
    if (std::getenv("EODM_KEEP_TEST_DIRS") != nullptr) return;
    namespace fs = std::filesystem;
    std::error_code ignored;
    for (const std::string& d : dirs_) {
      const fs::path dir(d);
      for (const fs::directory_entry& e : fs::directory_iterator(dir.parent_path(), ignored))
        if (e.path().filename().string().rfind(dir.filename().string() + "-", 0) == 0) fs::remove_all(e.path(), ignored);
      fs::remove_all(dir, ignored);
    }
  }

 private:
  std::vector<std::string> dirs_;
};

inline std::string freshAtlasDirectory() {
  std::string pattern = ::testing::TempDir() + "eodm_atlas_XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  TestDirectories::instance().add(pattern);
  return pattern;
}

inline std::vector<std::string> namesIn(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d))
      if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") names.push_back(e->d_name);
    ::closedir(d);
  }
  return names;
}

// Temporaries, and generation files newer than the current manifest's generation `current`.
inline std::vector<std::string> debrisIn(const std::string& dir, uint64_t current) {
  std::vector<std::string> found;
  for (const char* sub : {"", "/tiles", "/generations"})
    for (const std::string& n : namesIn(dir + sub))
      if (n.find(".tmp.") != std::string::npos) found.push_back(dir + sub + "/" + n);
  for (const std::string& n : namesIn(dir + "/generations"))
    if (n.find(".tmp.") == std::string::npos && std::stoull(n) > current) found.push_back(dir + "/generations/" + n);
  return found;
}

// An integer box [lo, hi) in voxels.
struct VoxelBox {
  uint32_t lo[3], hi[3];
};

inline eodmc::NodeList listOfBoxes(int d, int levels, const std::vector<VoxelBox>& boxes) {
  eodmc::NodeList list;
  list.dimension = d;
  list.levels = levels;
  for (const VoxelBox& b : boxes) addBox(list, b.lo, b.hi);
  return list;
}

inline std::vector<VoxelBox> randomVoxelBoxes(int d, int levels, int count, uint32_t maxSide, std::mt19937& rng) {
  std::vector<VoxelBox> out;
  const uint32_t n = 1u << levels;
  for (int i = 0; i < count; ++i) {
    VoxelBox b{{0, 0, 0}, {0, 0, 0}};
    for (int a = 0; a < d; ++a) {
      const uint32_t s = std::uniform_int_distribution<uint32_t>(1, std::min(maxSide, n))(rng);
      b.lo[a] = std::uniform_int_distribution<uint32_t>(0, n - s)(rng);
      b.hi[a] = b.lo[a] + s;
    }
    out.push_back(b);
  }
  return out;
}

// The list as a .lin file eodmc reads back to the same nodes (lin_reader.hpp): locational codes
// root first, digits of the Morton code, leading zeros dropped.
inline void writeLinFile(const eodmc::NodeList& list, const std::string& path) {
  std::ofstream out(path);
  const int d = list.dimension, n = list.levels;
  out << "levels " << n << "\n" << (1u << n) << " " << (1u << n) << " " << (d == 3 ? (1u << n) : 0) << "\n";
  for (const eodmc::BlackNode& node : list.nodes) {
    std::string digits;
    for (int j = 0; j < node.depth; ++j) {
      const int digit = static_cast<int>((node.morton >> (d * (n - 1 - j))) & ((1u << d) - 1));
      if (!digits.empty() || digit != 0) digits.push_back(static_cast<char>('0' + digit));
    }
    out << (digits.empty() ? "0" : digits) << " " << node.depth << "\n";
  }
  if (!out) throw std::runtime_error(path + ": cannot write");
}

// A self-consistent lying atlas: `tile` written under its own content hash in DIR/tiles and the
// manifest's record `i` rewritten to name it (hash, size, both checksums), as a hostile writer
// would, so that only the tile's frame or contents can tell.
inline void nameAsTile(const std::string& dir, size_t i, const std::vector<char>& tile) {
  namespace fmt = eodm::format;
  const fmt::ContentHash hash = fmt::contentHash(tile.data(), tile.size());
  const std::string path = dir + "/" + fmt::kTilesDirectory + "/" + fmt::toHex(hash) + ".eodm";
  std::remove(path.c_str());
  std::ofstream(path, std::ios::binary).write(tile.data(), static_cast<std::streamsize>(tile.size()));
  const std::string manifest = dir + "/" + fmt::kManifestName;
  std::vector<char> m;
  {
    std::ifstream in(manifest, std::ios::binary);
    m.assign(std::istreambuf_iterator<char>(in), {});
  }
  fmt::AtlasHeader h;
  std::memcpy(&h, m.data(), sizeof h);
  fmt::TileRecord r;
  const size_t at = h.headerSize + i * h.recordSize;
  std::memcpy(&r, m.data() + at, sizeof r);
  r.hashLo = hash.lo, r.hashHi = hash.hi, r.byteSize = tile.size();
  std::memcpy(m.data() + at, &r, sizeof r);
  h.recordsCrc = eodm::crc32c::compute(m.data() + h.headerSize, size_t{h.tileCount} * h.recordSize);
  h.headerCrc = 0;
  h.headerCrc = eodm::crc32c::compute(&h, sizeof h);
  std::memcpy(m.data(), &h, sizeof h);
  std::remove(manifest.c_str());  // a new file: a mapped one is never rewritten
  std::ofstream(manifest, std::ios::binary).write(m.data(), static_cast<std::streamsize>(m.size()));
}

}  // namespace eodm::test
