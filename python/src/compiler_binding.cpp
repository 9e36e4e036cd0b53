// eodm.build and eodm.info: the compiler library in-process, with eodmc build's options under
// Python names and its errors (docs/python.md).
#include <pybind11/stl.h>

#include <array>
#include <cstddef>
#include <cstdio>
#include <vector>
#include <string>

#include "bindings.hpp"
#include "eodm/format.hpp"
#include "eodmc/eodm_builder.hpp"
#include "eodmc/compiled_map.hpp"
#include "eodmc/map_input.hpp"
#include "eodmc/memory_budget.hpp"
#include "eodmc/map_file_io.hpp"

namespace eodm::python {

namespace {

using eodmc::InputFormat;

uint64_t memoryOf(const py::handle& v) {
  if (py::isinstance<py::str>(v)) {
    try {
      return eodmc::parseByteSize(v.cast<std::string>());
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("max_memory ") + e.what());
    }
  }
  return v.cast<uint64_t>();
}

bool is(const py::handle& v, const char* name, const char* yes, const char* no) {
  const std::string s = v.cast<std::string>();
  if (s != yes && s != no) throw py::value_error(std::string(name) + " must be '" + yes + "' or '" + no + "', not '" + s + "'");
  return s == yes;
}

std::vector<double> coordinates(const py::handle& v, const char* name, size_t least, size_t most) {
  const std::vector<double> c = v.cast<std::vector<double>>();
  if (c.size() < least || c.size() > most)
    throw py::value_error(std::string(name) + " must have " + std::to_string(least) +
                          (least == most ? "" : " to " + std::to_string(most)) + " numbers");
  return c;
}

struct BuildRequest {
  eodmc::InputOptions in;
  eodmc::BuildOptions options;
  bool zstd = false;
};

bool any(InputFormat) { return true; }
bool linOnly(InputFormat f) { return f == InputFormat::Lin; }
bool voxelUnits(InputFormat f) { return f == InputFormat::Lin || f == InputFormat::MovingAi; }
bool octomapOnly(InputFormat f) { return f == InputFormat::Octomap; }
bool hasUnknown(InputFormat f) { return f == InputFormat::Octomap || f == InputFormat::RosMap; }

// eodmc build's options by their Python names: the flag each one is, the input formats it
// applies to, and how it sets the request.
struct BuildOption {
  const char* name;
  const char* flag;
  bool (*appliesTo)(InputFormat);
  void (*set)(BuildRequest&, const py::handle&);
};
constexpr BuildOption kBuildOptions[] = {
    {"max_list_length", "--max-list-length", any,
     [](BuildRequest& r, const py::handle& v) { r.options.maxListLength = v.cast<uint32_t>(); }},
    {"max_long_list_length", "--max-long-list-length", any,
     [](BuildRequest& r, const py::handle& v) { r.options.maxLongListLength = v.cast<uint32_t>(); }},
    {"level_convention", "--level-convention", linOnly,
     [](BuildRequest& r, const py::handle& v) {
       r.in.convention = is(v, "level_convention", "height", "depth") ? eodmc::LevelConvention::Height
                                                                      : eodmc::LevelConvention::Depth;
     }},
    {"resolution", "--resolution", voxelUnits,
     [](BuildRequest& r, const py::handle& v) { r.in.resolution = v.cast<double>(); }},
    {"origin", "--origin", voxelUnits,
     [](BuildRequest& r, const py::handle& v) {
       const std::vector<double> o = coordinates(v, "origin", 2, 3);
       r.in.origin = std::array<double, 3>{o[0], o[1], o.size() > 2 ? o[2] : 0.0};
     }},
    {"unknown", "--unknown", hasUnknown,
     [](BuildRequest& r, const py::handle& v) {
       r.in.occupancy.unknown =
           is(v, "unknown", "occupied", "free") ? eodmc::UnknownSpace::Occupied : eodmc::UnknownSpace::Free;
     }},
    {"occupied_threshold", "--occupied-threshold", octomapOnly,
     [](BuildRequest& r, const py::handle& v) { r.in.occupancy.occupiedThreshold = v.cast<double>(); }},
    {"margin", "--margin", octomapOnly,
     [](BuildRequest& r, const py::handle& v) { r.in.occupancy.margin = v.cast<uint32_t>(); }},
    {"bbox", "--bbox", octomapOnly,
     [](BuildRequest& r, const py::handle& v) {
       const std::vector<double> b = coordinates(v, "bbox", 6, 6);
       r.in.occupancy.bbox = std::array<double, 6>{b[0], b[1], b[2], b[3], b[4], b[5]};
     }},
    {"zstd", "--zstd", any, [](BuildRequest& r, const py::handle& v) { r.zstd = v.cast<bool>(); }},
    {"threads", "--threads", any, [](BuildRequest& r, const py::handle& v) { r.options.threads = v.cast<int>(); }},
    {"max_memory", "--max-memory", any, [](BuildRequest& r, const py::handle& v) { r.in.maxMemory = memoryOf(v); }},
};

// Compiles `src` into `dst` as `eodmc build src -o dst` with the options does, and returns the
// summary as a dict. --max-memory is the up-front estimate here: the measured cap of the command
// ends its process, which would end the interpreter's.
py::dict build(const std::string& src, const std::string& dst, const py::kwargs& kwargs) {
  const InputFormat format = eodmc::inputFormatOf(src);
  BuildRequest r;
  r.in.maxMemory = eodmc::defaultMemoryBudget();
  for (const auto& [key, value] : kwargs) {
    const std::string k = key.cast<std::string>();
    const BuildOption* o = nullptr;
    for (const BuildOption& b : kBuildOptions)
      if (k == b.name) o = &b;
    if (!o) throw py::type_error("build() got an unexpected option '" + k + "' (see help(eodm.build))");
    if (!o->appliesTo(format))
      throw py::value_error(k + " (" + o->flag + ") does not apply to " + eodmc::inputFormatName(format) + " input " + src);
    o->set(r, value);
  }
  r.in.occupancy.maxMemory = r.in.maxMemory;

  eodmc::BuildStats stats;
  eodmc::CompiledMap image;
  {
    py::gil_scoped_release free;
    const eodmc::MapInput input = eodmc::readMapInput(src, format, r.in);
    image = eodmc::buildEodm(input.list, &stats, r.options);
    eodmc::writeMapFile(dst, image, r.zstd);
  }
  py::dict d;
  d["dimension"] = image.dimension;
  d["levels"] = image.levels;
  d["leaves"] = image.leafCount;
  d["black_leaves"] = image.blackCount;
  d["obstacle_boxes"] = stats.obstacleBoxes;
  d["nodes"] = image.nodes.size();
  d["bricks"] = stats.bricks;
  py::dict sections;
  uint64_t total = 0;
  for (const eodmc::SectionBytes& s : eodmc::sectionBytes(image)) sections[s.info->name] = s.bytes, total += s.bytes;
  d["sections"] = sections;
  d["seconds"] = stats.octreeSeconds + stats.mergeSeconds + stats.facesSeconds;
  return d;
}

// What `eodmc info` prints, from the header (of a packed file too), as a dict.
py::dict info(const std::string& path) {
  const eodmc::AlignedBytes head = eodmc::readWholeFile(path, 4);
  const bool packed = eodmc::isZstdFrame(head.data(), head.size());
  const eodm::format::Header h = packed ? eodmc::unpackZstdHeader(path) : eodm::Map::open(path).header();
  // A packed file's header is checked only for its magic and size by the unpacker: refuse the
  // rest of what Map::open would refuse before reading per-axis fields.
  if (h.dimension != 2 && h.dimension != 3)
    throw eodm::Error(path + ": byte " + std::to_string(offsetof(eodm::format::Header, dimension)) + ": dimension " +
                      std::to_string(h.dimension));
  const int d = h.dimension;
  py::dict out;
  out["path"] = path;
  out["packed"] = packed;
  out["format"] = std::to_string(h.versionMajor) + "." + std::to_string(h.versionMinor);
  out["dimension"] = d;
  out["levels"] = int{h.levels};
  py::tuple origin(d), lo(d), hi(d);
  for (int a = 0; a < d; ++a) {
    origin[a] = h.origin[a];
    lo[a] = h.origin[a] + h.extentLo[a] * h.voxelSize;
    hi[a] = h.origin[a] + h.extentHi[a] * h.voxelSize;
  }
  out["origin"] = origin;
  out["voxel_size"] = h.voxelSize;
  out["extent"] = py::make_tuple(lo, hi);
  out["leaves"] = h.leafCount;
  out["white_leaves"] = h.whiteCount;
  out["black_leaves"] = h.blackCount;
  out["nodes"] = h.nodeCount;
  out["bricks"] = h.brickCount;
  out["faces"] = h.faceCount;
  out["obstacle_boxes"] = h.boxCount;
  out["top_levels"] = int{h.topLevels};
  out["file_bytes"] = h.fileSize;
  out["unknown_occupied"] = (h.sourceFlags & eodm::format::kSourceUnknownOccupied) != 0;
  if (h.sourceFlags & eodm::format::kSourceHasUnknown) out["occupied_threshold"] = h.occupiedThreshold;
  py::dict sections;
  for (uint32_t i = 0; i < h.sectionCount && i < eodm::format::kMaxSections; ++i) {
    const char* name = eodm::format::sectionName(h.sections[i].id);
    sections[name ? name : ("section " + std::to_string(h.sections[i].id)).c_str()] = h.sections[i].size;
  }
  out["sections"] = sections;
  return out;
}

}  // namespace

void bindCompiler(py::module_& m) {
  m.def("build", &build, py::arg("src"), py::arg("dst"),
        "Compiles a map file (.lin, OctoMap .bt/.ot, MovingAI .map, ROS .yaml) into a .eodm file, as `eodmc "
        "build src -o dst` does, in-process; options are eodmc build's with underscores: max_list_length, "
        "max_long_list_length, level_convention, resolution, origin, unknown, occupied_threshold, margin, bbox, "
        "zstd, threads, max_memory. Returns the build summary; raises eodm.Error with eodmc's message.");
  m.def("info", &info, py::arg("path"), "What `eodmc info` prints about a map (packed too), as a dict.");
}

}  // namespace eodm::python
