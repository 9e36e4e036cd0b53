#include "option_table.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "eodmc/input_error.hpp"
#include "map_input.hpp"
#include "memory_budget.hpp"

namespace eodmc {

namespace {

constexpr SourceKinds kLin = kindBit(SourceKind::LinFile);
constexpr SourceKinds kVoxelUnits = kLin | kindBit(SourceKind::MovingAiFile);
constexpr SourceKinds kOctomap = kindBit(SourceKind::OctomapFile) | kindBit(SourceKind::OccupancyTree);
constexpr SourceKinds kCloud = kindBit(SourceKind::PointCloudFile);
constexpr SourceKinds kUnknownSpace = kOctomap | kindBit(SourceKind::RosMapFile) | kCloud;
constexpr SourceKinds kCrop = kOctomap | kCloud;  // --margin, --bbox

std::string flag(const char* name) { return std::string("--") + name; }

std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The value as the option's type holds it; OptionError when the caller gave another type.
template <class T>
const T& as(const OptionValue& value, const char* name) {
  if (const T* v = std::get_if<T>(&value)) return *v;
  throw OptionError(flag(name) + ": a value of the wrong type");
}

const OptionSpec& spec(const char* name) { return *findOption(name); }

uint64_t count(const OptionValue& value, const char* name) {
  const OptionSpec& s = spec(name);
  const uint64_t v = as<uint64_t>(value, name);
  if (v < s.min || v > s.max)
    throw OptionError(flag(name) + " must be between " + std::to_string(static_cast<uint64_t>(s.min)) + " and " +
                      std::to_string(static_cast<uint64_t>(s.max)) + ", not " + std::to_string(v));
  return v;
}

double number(const OptionValue& value, const char* name) {
  const OptionSpec& s = spec(name);
  const double v = as<double>(value, name);
  if (v < s.min || v > s.max)  // NaN passes: the reader refuses it with what the number means
    throw OptionError(flag(name) + " must be between " + text(s.min) + " and " + text(s.max) + ", not " + text(v));
  return v;
}

// True for the first choice, false for the second.
bool first(const OptionValue& value, const char* name) {
  const OptionSpec& s = spec(name);
  const std::string& v = as<std::string>(value, name);
  if (v != s.choices[0] && v != s.choices[1])
    throw OptionError(flag(name) + " must be " + s.choices[0] + " or " + s.choices[1] + ", not '" + v + "'");
  return v == s.choices[0];
}

std::vector<double> numbers(const OptionValue& value, const char* name) {
  const OptionSpec& s = spec(name);
  const std::vector<double>& v = as<std::vector<double>>(value, name);
  const size_t least = static_cast<size_t>(s.min), most = static_cast<size_t>(s.max);
  if (v.size() < least || v.size() > most)
    throw OptionError(flag(name) + " takes " + std::to_string(least) + (least == most ? "" : " or " + std::to_string(most)) +
                      " numbers, not " + std::to_string(v.size()));
  return v;
}

uint64_t bytes(const OptionValue& value, const char* name) {
  if (const uint64_t* n = std::get_if<uint64_t>(&value)) return *n;
  try {
    return parseByteSize(as<std::string>(value, name));
  } catch (const std::invalid_argument& e) {
    throw OptionError(flag(name) + " " + e.what());
  }
}

const std::vector<OptionSpec> kOptions = {
    {"level-convention", OptionType::Choice, "depth|height", "depth", kLin,
     ".lin: how a node line's second number counts: depth from the root (thesis files) or height from the leaves",
     {"depth", "height"}, 0, 0, 0,
     [](CompileOptions& o, const OptionValue& v) {
       o.levelConvention = first(v, "level-convention") ? LevelConvention::Depth : LevelConvention::Height;
     },
     [](const CompileOptions& o) { return o.levelConvention.has_value(); }},
    {"resolution", OptionType::Number, "S", "", kVoxelUnits | kCloud,
     ".lin and MovingAI maps: world units per voxel (default 1: voxels, or a .lin's eodm-world line); point clouds: "
     "the voxels' edge in the cloud's units (required)",
     {}, -HUGE_VAL,
     HUGE_VAL, 0, [](CompileOptions& o, const OptionValue& v) { o.resolution = number(v, "resolution"); },
     [](const CompileOptions& o) { return o.resolution.has_value(); }},
    {"origin", OptionType::Numbers, "X,Y[,Z]", "", kVoxelUnits,
     ".lin and MovingAI maps: the world coordinates of voxel corner 0, as X,Y or X,Y,Z (default 0, or a .lin's "
     "eodm-world line)",
     {}, 2, 3, ',', [](CompileOptions& o, const OptionValue& v) { o.origin = numbers(v, "origin"); },
     [](const CompileOptions& o) { return !o.origin.empty(); }},
    {"max-list-length", OptionType::Count, "N", "16", kEverySource,
     "white leaves whose candidate list has at most this many obstacle boxes store the list, the others face "
     "functions; 0 stores face functions everywhere",
     {}, 0, UINT32_MAX, 0,
     [](CompileOptions& o, const OptionValue& v) {
       o.build.maxListLength = static_cast<uint32_t>(count(v, "max-list-length"));
     },
     nullptr},
    {"max-long-list-length", OptionType::Count, "N", "0", kEverySource,
     "a white leaf that no split turns into short lists may keep a list of up to this many boxes before it falls "
     "back to face functions",
     {}, 0, UINT32_MAX, 0,
     [](CompileOptions& o, const OptionValue& v) {
       o.build.maxLongListLength = static_cast<uint32_t>(count(v, "max-long-list-length"));
     },
     nullptr},
    {"max-euclidean-list-length", OptionType::Count, "N", "1024", kEverySource,
     "every candidate list also stores the further boxes that may be nearest in Euclidean distance, when there "
     "are at most this many; elsewhere Euclidean queries search the box tree (0: everywhere)",
     {}, 0, UINT32_MAX, 0,
     [](CompileOptions& o, const OptionValue& v) {
       o.build.maxEuclideanListLength = static_cast<uint32_t>(count(v, "max-euclidean-list-length"));
     },
     nullptr},
    {"unknown", OptionType::Choice, "free|occupied", "free", kUnknownSpace,
     "OctoMap, ROS maps and point clouds: unmapped space (OctoMap's missing nodes, a ROS map's unknown pixels, the "
     "voxels no ray crossed) is free, or occupied (the conservative choice: every unmapped node in the crop is an "
     "obstacle)",
     {"free", "occupied"}, 0, 0, 0,
     [](CompileOptions& o, const OptionValue& v) {
       o.occupancy.unknown = first(v, "unknown") ? UnknownSpace::Free : UnknownSpace::Occupied;
     },
     [](const CompileOptions& o) { return o.occupancy.unknown.has_value(); }},
    {"occupied-threshold", OptionType::Number, "P", "", kOctomap,
     "OctoMap: a leaf is occupied when its probability is >= P (default: the tree's own threshold)", {}, 0, 1, 0,
     [](CompileOptions& o, const OptionValue& v) { o.occupancy.occupiedThreshold = number(v, "occupied-threshold"); },
     [](const CompileOptions& o) { return o.occupancy.occupiedThreshold.has_value(); }},
    {"margin", OptionType::Count, "N", "1", kCrop,
     "OctoMap and point clouds: free voxels around the occupied leaves' bounding box (not with --bbox)", {}, 0,
     UINT32_MAX, 0,
     [](CompileOptions& o, const OptionValue& v) { o.occupancy.margin = static_cast<uint32_t>(count(v, "margin")); },
     [](const CompileOptions& o) { return o.occupancy.margin.has_value(); }},
    {"bbox", OptionType::Numbers, "XMIN YMIN ZMIN XMAX YMAX ZMAX", "", kCrop,
     "OctoMap and point clouds: crop to this box instead of the margin, world units (metres)", {}, 6, 6, 0,
     [](CompileOptions& o, const OptionValue& v) {
       const std::vector<double> b = numbers(v, "bbox");
       o.occupancy.bbox = std::array<double, 6>{b[0], b[1], b[2], b[3], b[4], b[5]};
     },
     [](const CompileOptions& o) { return o.occupancy.bbox.has_value(); }},
    {"min-points", OptionType::Count, "N", "1", kCloud, "point clouds: a voxel holding at least N points is occupied",
     {}, 1, UINT32_MAX, 0,
     [](CompileOptions& o, const OptionValue& v) {
       o.pointCloud.minPoints = static_cast<uint32_t>(count(v, "min-points"));
     },
     [](const CompileOptions& o) { return o.pointCloud.minPoints.has_value(); }},
    {"free-space", OptionType::Choice, "none|rays", "none", kCloud,
     "point clouds: what is known free: none (every voxel without points is unknown space, free unless --unknown "
     "occupied), or rays (the voxels the rays from the sensor to the points cross; give --unknown occupied to make "
     "the rest obstacles)",
     {"none", "rays"}, 0, 0, 0,
     [](CompileOptions& o, const OptionValue& v) {
       o.pointCloud.freeSpace = first(v, "free-space") ? FreeSpace::None : FreeSpace::Rays;
     },
     [](const CompileOptions& o) { return o.pointCloud.freeSpace.has_value(); }},
    {"sensor-origin", OptionType::Numbers, "X,Y,Z", "", kCloud,
     "point clouds with --free-space rays: where the rays start, world units (default: the cloud's VIEWPOINT)", {}, 3,
     3, ',',
     [](CompileOptions& o, const OptionValue& v) {
       const std::vector<double> p = numbers(v, "sensor-origin");
       o.pointCloud.sensorOrigin = std::array<double, 3>{p[0], p[1], p[2]};
     },
     [](const CompileOptions& o) { return o.pointCloud.sensorOrigin.has_value(); }},
    {"zstd", OptionType::Flag, "", "", kEverySource, "write the map packed with zstd (eodmc unpack restores the .eodm)",
     {}, 0, 0, 0, [](CompileOptions& o, const OptionValue& v) { o.zstd = as<bool>(v, "zstd"); }, nullptr},
    {"threads", OptionType::Count, "N", "0", kEverySource,
     "worker threads for the encoding, 0: one per core (the file is the same for any count)", {}, 0, 1024, 0,
     [](CompileOptions& o, const OptionValue& v) { o.build.threads = static_cast<int>(count(v, "threads")); },
     nullptr},
    {"max-memory", OptionType::ByteSize, "SIZE", "", kEverySource,
     "a cap on the build's memory, bytes or K/M/G/T (default half the physical memory, 0 no limit): refused up "
     "front when estimated (~1 KiB per input node) to need more; eodmc build also stops when its measured use "
     "passes it",
     {}, 0, 0, 0, [](CompileOptions& o, const OptionValue& v) { o.maxMemory = bytes(v, "max-memory"); }, nullptr},
};

}  // namespace

const std::vector<OptionSpec>& optionTable() { return kOptions; }

const OptionSpec* findOption(const std::string& name) {
  std::string dashed = name;
  for (char& c : dashed)
    if (c == '_') c = '-';
  for (const OptionSpec& s : kOptions)
    if (dashed == s.name) return &s;
  return nullptr;
}

SourceKind sourceKindOf(InputFormat format) { return inputKind(format).source; }

const char* sourceKindName(SourceKind kind) {
  for (const InputKind& k : inputKinds())
    if (k.source == kind) return k.name;
  switch (kind) {
    case SourceKind::OccupancyTree: return "occupancy tree";
    case SourceKind::NodeList: return "node list";
    case SourceKind::Grid: return "occupancy grid";
    default: return "?";
  }
}

void checkOptionsApply(const CompileOptions& options, SourceKind kind, const std::string& source) {
  for (const OptionSpec& s : kOptions)
    if (s.isSet && s.isSet(options) && !(s.appliesTo & kindBit(kind)))
      throw OptionError(flag(s.name) + " does not apply to " + sourceKindName(kind) + " input " + source);
  if (options.occupancy.margin && options.occupancy.bbox)
    throw OptionError(source + ": --margin pads the default crop, which --bbox replaces: give one of them");
  if (kind == SourceKind::PointCloudFile) checkPointCloudOptions(options, source);
}

void checkPointCloudOptions(const CompileOptions& options, const std::string& source) {
  if (!options.resolution)
    throw OptionError(source + ": a point cloud needs --resolution, the voxels' edge in the cloud's units");
  const bool rays = options.pointCloud.freeSpace == FreeSpace::Rays;
  const bool unknownOccupied = options.occupancy.unknown == UnknownSpace::Occupied;
  // The two other pairings make no map worth having, so they are refused rather than built.
  if (unknownOccupied && !rays)
    throw OptionError(source + ": --unknown occupied without --free-space rays makes every voxel an obstacle: nothing "
                               "in a point cloud says space is free but the rays to its points; give --free-space rays");
  if (rays && !unknownOccupied)
    throw OptionError(source + ": --free-space rays changes nothing while unknown space is free (the default): give "
                               "--unknown occupied too, which makes every voxel no ray crossed an obstacle");
  if (options.pointCloud.sensorOrigin && !rays)
    throw OptionError(source + ": --sensor-origin is where the rays start: give --free-space rays");
}

}  // namespace eodmc
