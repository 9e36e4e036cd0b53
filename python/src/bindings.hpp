// The parts of the Python module (module.cpp assembles them) and what they share.
#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

#include "eodm/eodm.hpp"

namespace eodm::python {

namespace py = pybind11;

// The one table of status codes the module returns (eodm.FREE, ...): Map.check's, and the
// robot's per-sphere statuses, which add NEAR (the conservative rule's undecided band).
inline constexpr uint8_t kFree = 0, kCollision = 1, kOutside = 2, kNear = 3;

// A path argument, refused with ValueError when it holds a NUL: the file system would see only
// the part before it (eodm.build(src, "out\0.eodm") wrote "out").
inline const std::string& checkedPath(const std::string& path, const char* argument) {
  if (path.find('\0') != std::string::npos)
    throw py::value_error(std::string(argument) + " must not contain a NUL character");
  return path;
}

uint8_t statusCode(eodm::Status s);
eodm::Metric metricOf(const std::string& name);
const eodm::Map& mapOf(const py::handle& object);  // an eodm.Map argument

void bindMap(py::module_& m);
void bindAtlas(py::module_& m);
void bindCompiler(py::module_& m);
void bindRobot(py::module_& m);

}  // namespace eodm::python
