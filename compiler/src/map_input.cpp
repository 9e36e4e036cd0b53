#include "map_input.hpp"

#include <cmath>

#include <cctype>
#include <charconv>
#include <cstdio>

#include "eodm/format.hpp"
#include "box_nodes.hpp"
#include "eodmc/input_error.hpp"
#include "grid_input.hpp"
#include "input_checks.hpp"
#include "memory_budget.hpp"
#include "point_cloud_input.hpp"

namespace eodmc {

namespace {

std::string extensionOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// The shortest text that reads back as the same double: 0.05, not 0.050000000000000003.
std::string number(double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::vector<SummaryLine> octomapNotes(const OctomapSummary& s, const OccupancyOptions& o) {
  std::vector<SummaryLine> notes;
  notes.push_back({"input", "OctoMap " + s.treeType + (s.binary ? " (.bt)" : " (.ot)") + ", resolution " +
                                number(s.resolution) + ", " + std::to_string(s.treeNodes) + " nodes, " +
                                std::to_string(s.occupiedLeaves) + " occupied leaves"});
  char threshold[32];  // the library keeps it as a float log-odds: 0.6 reads back as 0.59999999...
  std::snprintf(threshold, sizeof threshold, "%.6g", s.threshold);
  notes.push_back({"occupied", std::string("p >= ") + threshold +
                                   (s.thresholdOverridden ? " (--occupied-threshold)"
                                                          : " (the tree's threshold, liboctomap isNodeOccupied)")});
  notes.push_back({"unknown space", o.unknown.value_or(UnknownSpace::Free) == UnknownSpace::Free
                                        ? std::string("free")
                                        : "occupied (" + std::to_string(s.unknownNodes) + " black nodes)"});
  std::string crop = o.bbox ? "--bbox" : "occupied leaves + " + std::to_string(o.margin.value_or(kDefaultMargin)) + " voxel margin";
  crop += ": voxels";
  for (int a = 0; a < 3; ++a)
    crop += std::string(a ? " x " : " ") + "[" + std::to_string(s.cropLo[a]) + ", " + std::to_string(s.cropHi[a]) + ")";
  notes.push_back({"crop", crop});
  return notes;
}

void readLin(MapInput& in, const std::string& path, const CompileOptions& options, uint64_t) {
  in.list = LinReader(options.levelConvention.value_or(LevelConvention::Depth)).readFile(path);
}

void readOctomap(MapInput& in, const std::string& path, const CompileOptions& options, uint64_t maxMemory) {
  OctomapSummary summary;
  in.list = OctomapReader(options.occupancy, maxMemory).readFile(path, &summary);
  in.notes = octomapNotes(summary, options.occupancy);
}

SummaryLine gridNote(InputFormat format, const OccupancyGrid& grid) {
  return {"input", std::string(inputFormatName(format)) + " grid " + std::to_string(grid.width) + " x " +
                       std::to_string(grid.height) + ", resolution " + number(grid.resolution)};
}

void readMovingAi(MapInput& in, const std::string& path, const CompileOptions&, uint64_t) {
  const OccupancyGrid grid = readMovingAiMap(path);
  in.list = gridToNodeList(grid);
  in.list.sourceFlags = eodm::format::kSourceRowsDown;
  in.notes.push_back(gridNote(InputFormat::MovingAi, grid));
}

void readRos(MapInput& in, const std::string& path, const CompileOptions& options, uint64_t maxMemory) {
  const bool unknownBlocked = options.occupancy.unknown == UnknownSpace::Occupied;
  const OccupancyGrid grid = readRosMap(path, unknownBlocked, maxMemory);
  in.list = gridToNodeList(grid);
  in.files.push_back(grid.imagePath);
  // Beyond the image nothing is known either: with unknown space occupied the padding is
  // black too, so that distances inside the image count the image's border as an obstacle.
  if (unknownBlocked) appendPaddingNodes(in.list);
  in.list.sourceFlags = eodm::format::kSourceHasUnknown | (unknownBlocked ? eodm::format::kSourceUnknownOccupied : 0);
  in.list.occupiedThreshold = grid.occupiedThreshold;
  in.notes.push_back(gridNote(InputFormat::RosMap, grid));
  in.notes.push_back({"unknown space", std::string(unknownBlocked ? "occupied" : "free") + " (" +
                                           std::to_string(grid.unknownCells) + " unknown cells)"});
}

void readCloud(MapInput& in, const std::string& path, const CompileOptions& options, uint64_t maxMemory) {
  in.list = readPointCloud(path, options, maxMemory, &in.notes);
}

const std::vector<InputKind> kInputKinds = {
    {InputFormat::Lin, SourceKind::LinFile, ".lin", {".lin", nullptr}, ".lin", true, readLin},
    {InputFormat::Octomap, SourceKind::OctomapFile, "OctoMap", {".bt", ".ot"}, ".bt, .ot", false, readOctomap},
    {InputFormat::MovingAi, SourceKind::MovingAiFile, "MovingAI .map", {".map", nullptr}, ".map (MovingAI)", true,
     readMovingAi},
    {InputFormat::RosMap, SourceKind::RosMapFile, "ROS map_server", {".yaml", ".yml"}, ".yaml (ROS map_server)", false,
     readRos},
    {InputFormat::PointCloud, SourceKind::PointCloudFile, "PCD point cloud", {".pcd", nullptr}, ".pcd (point clouds)",
     false, readCloud},
};

}  // namespace

const std::vector<InputKind>& inputKinds() { return kInputKinds; }

const InputKind& inputKind(InputFormat format) {
  for (const InputKind& k : kInputKinds)
    if (k.format == format) return k;
  return kInputKinds.front();  // unreachable: every format has its row
}

std::optional<InputFormat> sourceFormatOf(const std::string& path) {
  const std::string ext = extensionOf(path);
  for (const InputKind& k : kInputKinds)
    for (const char* e : k.extensions)
      if (e && ext == e) return k.format;
  return std::nullopt;
}

const char* sourceMapExtensions() {
  static const std::string text = [] {
    std::string s;
    for (size_t i = 0; i < kInputKinds.size(); ++i)
      s += std::string(i == 0 ? "" : i + 1 == kInputKinds.size() ? " and " : ", ") + kInputKinds[i].listed;
    return s;
  }();
  return text.c_str();
}

bool isCompiledMapName(const std::string& path) {
  const std::string ext = extensionOf(path);
  return ext == ".eodm" || (ext == ".zst" && isCompiledMapName(path.substr(0, path.size() - ext.size())));
}

InputFormat inputFormatOf(const std::string& path) {
  if (const std::optional<InputFormat> format = sourceFormatOf(path)) return *format;
  const std::string ext = extensionOf(path);
  throw InputError(path + ": unknown input format " + (ext.empty() ? "(no extension)" : "'" + ext + "'") +
                   "; eodmc build reads " + sourceMapExtensions() + " files");
}

const char* inputFormatName(InputFormat format) { return inputKind(format).name; }

MapInput readMapInput(const std::string& path, InputFormat format, const CompileOptions& options, uint64_t maxMemory) {
  const InputKind& kind = inputKind(format);
  MapInput in;
  in.files.push_back(path);
  kind.read(in, path, options, maxMemory);
  if (kind.voxelUnits) {
    if (options.resolution) in.list.voxelSize = *options.resolution;
    if (!options.origin.empty())
      for (int a = 0; a < 3; ++a)
        in.list.origin[a] = a < in.list.dimension && a < static_cast<int>(options.origin.size()) ? options.origin[a] : 0.0;
    // The readers' one rule (eodm/world_units.hpp), for the units given on the command line.
    if (options.resolution || !options.origin.empty())
      checkWorldUnits(path + " (--resolution, --origin)", in.list.voxelSize, in.list.origin, in.list.dimension);
  }
  checkMemoryBudget(path, in.list.nodes.size(), "black nodes", maxMemory);
  return in;
}

}  // namespace eodmc
