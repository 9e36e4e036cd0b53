// eodm.Map: the runtime over a mapped file or a copy of bytes, with numpy batch calls that
// release the GIL (docs/python.md).
#include <cctype>
#include <cstring>
#include <memory>
#include <string>

#include "bindings.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/aligned_bytes.hpp"
#include "numpy_batch.hpp"
#include "query_calls.hpp"

namespace eodm::python {

namespace {

eodm::Verify verifyOf(const std::string& s) {
  if (s == "header") return eodm::Verify::Header;
  if (s == "full") return eodm::Verify::Full;
  throw py::value_error("verify must be 'header' or 'full', not '" + s + "'");
}

// A map and, when it was made from bytes, its own aligned copy of them.
class PyMap {
 public:
  static PyMap open(const std::string& path, const std::string& verify) {
    checkedPath(path, "path");
    return PyMap(eodm::Map::open(path, eodm::OpenOptions{verifyOf(verify)}), nullptr);
  }

  // The bytes are copied (64-byte aligned, as the runtime reads them): the map never depends on
  // a buffer Python may resize or free.
  static PyMap fromBytes(const py::buffer& buffer, const std::string& verify) {
    const py::buffer_info info = buffer.request();
    if (info.ndim != 1 || info.itemsize != 1 || (info.size > 1 && info.strides[0] != 1))
      throw py::value_error("Map.from_bytes needs bytes, bytearray or a contiguous 1-D memoryview of bytes");
    auto bytes = std::make_unique<eodmc::AlignedBytes>(static_cast<size_t>(info.size));
    if (info.size > 0) std::memcpy(bytes->data(), info.ptr, static_cast<size_t>(info.size));
    eodm::Map map = eodm::Map::view(bytes->data(), bytes->size(), eodm::OpenOptions{verifyOf(verify), "<bytes>"});
    return PyMap(std::move(map), std::move(bytes));  // the bytes move with their address
  }

  PyMap(eodm::Map map, std::unique_ptr<eodmc::AlignedBytes> bytes) : bytes_(std::move(bytes)), map_(std::move(map)) {}

  const eodm::Map& map() const { return map_; }

  py::tuple origin() const {
    py::tuple t(map_.dimension());
    for (int a = 0; a < map_.dimension(); ++a) t[a] = map_.origin()[a];
    return t;
  }

  py::tuple extent() const {
    double lo[3], hi[3];
    map_.extent(lo, hi);
    py::tuple l(map_.dimension()), h(map_.dimension());
    for (int a = 0; a < map_.dimension(); ++a) l[a] = lo[a], h[a] = hi[a];
    return py::make_tuple(l, h);
  }

  const eodm::Map& target() const { return map_; }

  // One point keeps the GIL: releasing it would cost more than the query.
  template <class Query>
  void run(bool single, Query query) const {
    if (single) return query();
    py::gil_scoped_release free;
    query();
  }

  std::string repr() const {
    return "<eodm.Map " + std::to_string(map_.dimension()) + "D, levels " + std::to_string(map_.levels()) +
           ", voxel size " + py::repr(py::float_(map_.voxelSize())).cast<std::string>() + ", " +
           std::to_string(map_.byteSize()) + " bytes>";
  }

 private:
  std::unique_ptr<eodmc::AlignedBytes> bytes_;
  eodm::Map map_;
};

}  // namespace

const eodm::Map& mapOf(const py::handle& object) { return object.cast<const PyMap&>().map(); }

// Any case: "L1" and "Euclidean" are how the names are written in prose.
eodm::Metric metricOf(const std::string& s) {
  std::string name = s;
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name == "l1") return eodm::Metric::L1;
  if (name == "euclidean" || name == "l2") return eodm::Metric::Euclidean;
  throw py::value_error("metric must be 'l1', 'euclidean' or 'l2' (any case), not '" + s + "'");
}

uint8_t statusCode(eodm::Status s) {
  switch (s) {
    case eodm::Status::Free: return kFree;
    case eodm::Status::Collision: return kCollision;
    case eodm::Status::Outside: return kOutside;
  }
  return kOutside;
}

void bindMap(py::module_& m) {
  py::class_<PyMap> map(m, "Map", "A compiled .eodm map, read-only: exact distances and sphere checks (docs/python.md).");
  defineQueryCalls(map);
  map
      .def_static("open", &PyMap::open, py::arg("path"), py::arg("verify") = "header",
                  "Maps a .eodm file read-only (shared between processes); verify='full' also checks every "
                  "section and proves the geometry (eodm::Verify::Full).")
      .def_static("from_bytes", &PyMap::fromBytes, py::arg("data"), py::arg("verify") = "header",
                  "A map over a copy of the bytes of a .eodm file (bytes, bytearray, memoryview).")
      .def_property_readonly("dimension", [](const PyMap& p) { return p.map().dimension(); })
      .def_property_readonly("levels", [](const PyMap& p) { return p.map().levels(); })
      .def_property_readonly("origin", &PyMap::origin, "world coordinates of voxel corner 0")
      .def_property_readonly("voxel_size", [](const PyMap& p) { return p.map().voxelSize(); })
      .def_property_readonly("extent", &PyMap::extent, "(lo, hi): the world corners of the source's extent")
      .def_property_readonly("nbytes", [](const PyMap& p) { return p.map().byteSize(); })
      .def_property_readonly("leaf_count", [](const PyMap& p) { return p.map().leafCount(); })
      .def_property_readonly("node_count", [](const PyMap& p) { return p.map().nodeCount(); })
      .def("locational_code", [](const PyMap& p, uint64_t code, int depth) { return p.map().locationalCode(code, depth); },
           py::arg("code"), py::arg("depth"), "The thesis' locational code of a node (closest()'s code and depth).")
      .def("__repr__", &PyMap::repr);
}

}  // namespace eodm::python
