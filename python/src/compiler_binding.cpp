// eodm.build and eodm.info: the compiler library in-process, eodm.build through the front door
// (eodmc.hpp) with the option table's options under Python names, and eodmc's errors
// (docs/python.md).
#include <pybind11/stl.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "eodm/format.hpp"
#include "eodmc/eodmc.hpp"
#include "map_file_io.hpp"
#include "option_table.hpp"

namespace eodm::python {

namespace {

// A keyword argument as the option table's type for it takes it.
eodmc::OptionValue valueOf(const eodmc::OptionSpec& spec, const py::handle& v) {
  switch (spec.type) {
    case eodmc::OptionType::Flag: return v.cast<bool>();
    case eodmc::OptionType::Count: return v.cast<uint64_t>();
    case eodmc::OptionType::Number: return v.cast<double>();
    case eodmc::OptionType::Choice: return v.cast<std::string>();
    case eodmc::OptionType::Numbers: return v.cast<std::vector<double>>();
    case eodmc::OptionType::ByteSize:
      if (py::isinstance<py::str>(v)) return v.cast<std::string>();
      return v.cast<uint64_t>();
  }
  return false;
}

// Compiles `src` into `dst` as `eodmc build src -o dst` with the options does (eodmc::compileFile),
// and returns the summary as a dict. --max-memory is the up-front estimate here: the measured cap
// of the command ends its process, which would end the interpreter's.
py::dict build(const std::string& src, const std::string& dst, const py::kwargs& kwargs) {
  checkedPath(src, "src");
  checkedPath(dst, "dst");
  eodmc::CompileOptions options;
  for (const auto& [key, value] : kwargs) {
    const std::string k = key.cast<std::string>();
    const eodmc::OptionSpec* spec = k.find('-') == std::string::npos ? eodmc::findOption(k) : nullptr;
    if (!spec) throw py::type_error("build() got an unexpected option '" + k + "' (see help(eodm.build))");
    spec->set(options, valueOf(*spec, value));
  }
  eodmc::BuildSummary s;
  {
    py::gil_scoped_release free;
    s = eodmc::compileFile(src, dst, options);
  }
  py::dict d;
  d["dimension"] = s.dimension;
  d["levels"] = s.levels;
  d["leaves"] = s.leaves;
  d["black_leaves"] = s.blackLeaves;
  d["obstacle_boxes"] = s.stats.obstacleBoxes;
  d["nodes"] = s.nodes;
  d["bricks"] = s.stats.bricks;
  py::dict sections;
  for (const eodmc::SectionSize& section : s.sections) sections[section.name.c_str()] = section.bytes;
  d["sections"] = sections;
  d["seconds"] = s.stats.octreeSeconds + s.stats.mergeSeconds + s.stats.facesSeconds;
  return d;
}

// The keyword arguments of eodm.build, for its docstring: the table's names with underscores.
std::string buildDoc() {
  std::string names;
  for (const eodmc::OptionSpec& spec : eodmc::optionTable()) {
    std::string name = spec.name;
    for (char& c : name)
      if (c == '-') c = '_';
    names += (names.empty() ? "" : ", ") + name;
  }
  return "Compiles a map file (.lin, OctoMap .bt/.ot, MovingAI .map, ROS .yaml) into a .eodm file, as `eodmc "
         "build src -o dst` does, in-process; options are eodmc build's with underscores: " + names +
         ". Returns the build summary; raises eodm.Error with eodmc's message, ValueError for an option that "
         "does not apply to the input.";
}

// What `eodmc info` prints, from the header (of a packed file too), as a dict.
py::dict info(const std::string& path) {
  checkedPath(path, "path");
  const eodmc::AlignedBytes head = eodmc::readWholeFile(path, 4);
  const bool packed = eodmc::isZstdFrame(head.data(), head.size());
  // A packed file's header is checked by unpackZstdHeader as `eodmc info` checks it.
  const eodm::format::Header h = packed ? eodmc::unpackZstdHeader(path) : eodm::Map::open(path).header();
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
  static const std::string doc = buildDoc();
  m.def("build", &build, py::arg("src"), py::arg("dst"), doc.c_str());
  m.def("info", &info, py::arg("path"), "What `eodmc info` prints about a map (packed too), as a dict.");
}

}  // namespace eodm::python
