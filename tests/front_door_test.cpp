// The front door (eodmc/eodmc.hpp) and the option table behind it: every way in gives the bytes
// of the one build, an option a source does not take is refused there, and the table's setters
// check what they are given.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "eodm/eodm.hpp"
#include "eodmc/eodmc.hpp"
#include "option_table.hpp"

namespace {

namespace fs = std::filesystem;

class FrontDoor : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eodm_front_door_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // An 8^3 world: octant 7 black, and one voxel of octant 0.
    lin_ = write("world.lin", "levels 3\n8 8 8\n7 1\n3 3\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  static std::string bytesOf(const eodmc::AlignedBytes& b) { return std::string(reinterpret_cast<const char*>(b.data()), b.size()); }
  static std::string fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  fs::path dir_;
  std::string lin_;
};

TEST_F(FrontDoor, EveryWayInBuildsTheSameBytes) {
  const std::string out = (dir_ / "world.eodm").string();
  const eodmc::BuildSummary summary = eodmc::compileFile(lin_, out);
  const std::string written = fileBytes(out);
  EXPECT_EQ(summary.fileBytes, written.size());
  EXPECT_EQ(summary.dimension, 3);
  EXPECT_EQ(summary.levels, 3);
  EXPECT_EQ(bytesOf(eodmc::compile(lin_)), written);
  // What a caller that cuts its own regions does: read the source, then compile the node list.
  const eodmc::NodeList nodes = eodmc::readSource(lin_);
  EXPECT_EQ(bytesOf(eodmc::compile(nodes)), written);
  const std::string fromList = (dir_ / "list.eodm").string();
  eodmc::compileToFile(nodes, fromList);
  EXPECT_EQ(fileBytes(fromList), written);
}

TEST_F(FrontDoor, ASubRegionCompilesWithItsOwnExtent) {
  eodmc::NodeList region = eodmc::readSource(lin_);
  region.extent = eodmc::Extent{{0, 0, 0}, {4, 4, 4}};
  const eodmc::AlignedBytes bytes = eodmc::compile(region);
  const eodm::Map map = eodm::Map::view(bytes.data(), bytes.size());
  double lo[3], hi[3];
  map.extent(lo, hi);
  EXPECT_EQ(hi[0], 4.0);
  const double inside[3] = {1.5, 1.5, 0.5};  // the voxel of node "3 3"
  EXPECT_TRUE(map.collides(inside, 0.0));
}

TEST_F(FrontDoor, RefusesWhatTheSourceDoesNotTake) {
  auto refuses = [](auto&& call, const std::string& what) {
    try {
      call();
      ADD_FAILURE() << "accepted; wanted: " << what;
    } catch (const eodmc::OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  eodmc::CompileOptions unknown;
  unknown.occupancy.unknown = eodmc::UnknownSpace::Occupied;
  refuses([&] { eodmc::compileFile(lin_, (dir_ / "never.eodm").string(), unknown); },
          "--unknown does not apply to .lin input " + lin_);
  const eodmc::NodeList nodes = eodmc::readSource(lin_);
  eodmc::CompileOptions bbox;
  bbox.occupancy.bbox = std::array<double, 6>{0, 0, 0, 1, 1, 1};
  refuses([&] { eodmc::compile(nodes, bbox); }, "--bbox does not apply to node list input");
  eodmc::CompileOptions resolution;
  resolution.resolution = 0.5;
  refuses([&] { eodmc::compile(eodmc::OccupancyGrid{}, resolution); }, "--resolution does not apply to occupancy grid");
  eodmc::CompileOptions origin;
  origin.origin = {1, 2, 3};
  const std::string flat = write("flat.lin", "levels 2\n4 4 0\n3 2\n");
  refuses([&] { eodmc::readSource(flat, origin); }, "is a 2D map, give X,Y");
  eodmc::CompileOptions zstd;
  zstd.zstd = true;
  refuses([&] { eodmc::compile(nodes, zstd); }, "--zstd packs a file");
  EXPECT_FALSE(fs::exists(dir_ / "never.eodm"));
}

TEST(OptionTable, NamesAreUniqueAndFoundEitherWay) {
  std::set<std::string> names;
  for (const eodmc::OptionSpec& s : eodmc::optionTable()) {
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
    EXPECT_NE(s.set, nullptr) << s.name;
    EXPECT_NE(*s.help, '\0') << s.name;
    EXPECT_EQ(s.isSet == nullptr, s.appliesTo == eodmc::kEverySource) << s.name;
    std::string python = s.name;
    for (char& c : python)
      if (c == '-') c = '_';
    EXPECT_EQ(eodmc::findOption(python), &s);
  }
  EXPECT_EQ(eodmc::findOption("max_lists"), nullptr);
}

TEST(OptionTable, SettersCheckTheirValues) {
  auto set = [](const char* name, const eodmc::OptionValue& v) {
    eodmc::CompileOptions o;
    eodmc::findOption(name)->set(o, v);
    return o;
  };
  EXPECT_EQ(set("max-list-length", uint64_t{3}).build.maxListLength, 3u);
  EXPECT_EQ(set("level-convention", std::string("height")).levelConvention, eodmc::LevelConvention::Height);
  EXPECT_EQ(set("unknown", std::string("occupied")).occupancy.unknown, eodmc::UnknownSpace::Occupied);
  EXPECT_EQ(set("max-memory", std::string("2K")).maxMemory, uint64_t{2048});
  EXPECT_EQ(set("max-memory", uint64_t{5}).maxMemory, uint64_t{5});
  EXPECT_TRUE(eodmc::findOption("bbox")->isSet(set("bbox", std::vector<double>{0, 0, 0, 1, 1, 1})));
  EXPECT_THROW(set("level-convention", std::string("sideways")), eodmc::OptionError);
  EXPECT_THROW(set("threads", uint64_t{5000}), eodmc::OptionError);
  EXPECT_THROW(set("occupied-threshold", 1.5), eodmc::OptionError);
  EXPECT_THROW(set("origin", std::vector<double>{1}), eodmc::OptionError);
  EXPECT_THROW(set("margin", std::string("2")), eodmc::OptionError);  // the wrong type
  EXPECT_THROW(set("max-memory", std::string("12Q")), eodmc::OptionError);
}

}  // namespace
