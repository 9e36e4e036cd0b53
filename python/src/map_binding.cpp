// eodm.Map: the runtime over a mapped file or a copy of bytes, with numpy batch calls that
// release the GIL (docs/python.md).
#include <cctype>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "bindings.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/aligned_bytes.hpp"
#include "numpy_batch.hpp"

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

  py::object distance(const PointArray& points, const std::string& metric) const {
    const PointBatch b = pointsOf(points, map_.dimension());
    const eodm::Metric m = metricOf(metric);
    if (b.single) return py::float_(map_.distance(b.data, m));
    py::array_t<double> out(b.n);
    double* o = out.mutable_data();
    {
      py::gil_scoped_release free;
      map_.distance(b.data, b.n, o, m);
    }
    return out;
  }

  py::object collides(const PointArray& points, const py::object& radii, const std::string& metric) const {
    const PointBatch b = pointsOf(points, map_.dimension());
    const RadiusBatch r = radiiOf(radii, b.n);
    const eodm::Metric m = metricOf(metric);
    if (b.single) return py::bool_(map_.collides(b.data, r.data[0], m));
    py::array_t<bool> out(b.n);
    bool* o = out.mutable_data();
    {
      py::gil_scoped_release free;
      map_.collides(b.data, r.data, b.n, o, m);
    }
    return out;
  }

  py::object check(const PointArray& points, const py::object& radii, const std::string& metric) const {
    const PointBatch b = pointsOf(points, map_.dimension());
    const RadiusBatch r = radiiOf(radii, b.n);
    const eodm::Metric m = metricOf(metric);
    if (b.single) return py::int_(statusCode(map_.check(b.data, r.data[0], m)));
    // The runtime writes its Status bytes straight into the array: they are the module's codes.
    static_assert(sizeof(eodm::Status) == sizeof(uint8_t));
    static_assert(static_cast<uint8_t>(eodm::Status::Free) == kFree &&
                  static_cast<uint8_t>(eodm::Status::Collision) == kCollision &&
                  static_cast<uint8_t>(eodm::Status::Outside) == kOutside);
    py::array_t<uint8_t> out(b.n);
    auto* o = reinterpret_cast<eodm::Status*>(out.mutable_data());
    {
      py::gil_scoped_release free;
      map_.check(b.data, r.data, b.n, o, m);
    }
    return out;
  }

  // A Closest(distance, point, depth, code) of arrays, or of scalars and one point.
  py::object closest(const PointArray& points, const std::string& metric) const {
    const int d = map_.dimension();
    const PointBatch b = pointsOf(points, d);
    const eodm::Metric m = metricOf(metric);
    py::array_t<double> distance(b.n), signedDistance(b.n);
    py::array_t<double> point({static_cast<py::ssize_t>(b.n), static_cast<py::ssize_t>(d)});
    py::array_t<int32_t> depth(b.n);
    py::array_t<uint64_t> code(b.n);
    double *dist = distance.mutable_data(), *pt = point.mutable_data(), *sd = signedDistance.mutable_data();
    int32_t* dep = depth.mutable_data();
    uint64_t* cod = code.mutable_data();
    {
      py::gil_scoped_release free;
      for (size_t i = 0; i < b.n; ++i) {
        const eodm::Hit h = map_.closest(b.data + d * i, m);
        dist[i] = h.distance;
        sd[i] = h.signedDistance;
        dep[i] = h.depth;
        cod[i] = h.morton;
        for (int a = 0; a < d; ++a) pt[d * i + a] = h.found() ? h.point[a] : std::nan("");
      }
    }
    const py::object Closest = py::module_::import("eodm").attr("Closest");
    if (b.single)
      return Closest(py::float_(dist[0]), point[py::int_(0)], py::int_(dep[0]), py::int_(cod[0]), py::float_(sd[0]));
    return Closest(distance, point, depth, code, signedDistance);
  }

  py::object signedDistance(const PointArray& points, const std::string& metric) const {
    const PointBatch b = pointsOf(points, map_.dimension());
    const eodm::Metric m = metricOf(metric);
    if (b.single) return py::float_(map_.signedDistance(b.data, m));
    py::array_t<double> out(b.n);
    double* o = out.mutable_data();
    {
      py::gil_scoped_release free;
      map_.signedDistance(b.data, b.n, o, m);
    }
    return out;
  }

  py::object gradient(const PointArray& points, const std::string& metric) const {
    const int d = map_.dimension();
    const PointBatch b = pointsOf(points, d);
    const eodm::Metric m = metricOf(metric);
    py::array_t<double> out({static_cast<py::ssize_t>(b.n), static_cast<py::ssize_t>(d)});
    double* o = out.mutable_data();
    {
      py::gil_scoped_release free;
      for (size_t i = 0; i < b.n; ++i) map_.gradient(b.data + d * i, m, o + d * i);
    }
    if (b.single) return out[py::int_(0)];
    return out;
  }

  // Motion(status, t) for each segment start -> end swept by a sphere of its radius.
  py::object firstContact(const PointArray& start, const PointArray& end, const py::object& radii,
                          const std::string& metric) const {
    const int d = map_.dimension();
    const PointBatch a = pointsOf(start, d), b = pointsOf(end, d);
    if (a.n != b.n || a.single != b.single)
      throw py::value_error("start and end must have the same shape; got " + shapeText(start) + " and " + shapeText(end));
    const RadiusBatch r = radiiOf(radii, a.n);
    const eodm::Metric m = metricOf(metric);
    py::array_t<uint8_t> status(a.n);
    py::array_t<double> t(a.n);
    uint8_t* st = status.mutable_data();
    double* tt = t.mutable_data();
    {
      py::gil_scoped_release free;
      for (size_t i = 0; i < a.n; ++i) {
        const eodm::Motion motion = map_.firstContact(a.data + d * i, b.data + d * i, r.data[i], m);
        st[i] = statusCode(motion.status);
        tt[i] = motion.t;
      }
    }
    const py::object Motion = py::module_::import("eodm").attr("Motion");
    if (a.single) return Motion(py::int_(st[0]), py::float_(tt[0]));
    return Motion(status, t);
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
  // Where a batch call reads `points` from: the array's own buffer when it is C-contiguous
  // float64 (the zero-copy test).
  m.def("_batch_address", [](const PointArray& a) { return reinterpret_cast<uintptr_t>(a.data()); });
  py::class_<PyMap>(m, "Map",
                    "A compiled .eodm map, read-only: exact distances and sphere checks (docs/python.md).")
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
      .def("distance", &PyMap::distance, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "Exact distance to the nearest obstacle: 0 inside one, inf without obstacles, NaN outside the map.")
      .def("signed_distance", &PyMap::signedDistance, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "Exact signed distance: the distance outside obstacles, minus the distance to the nearest free point "
           "inside one, 0 on a surface; NaN outside the map (docs/math.md §10).")
      .def("collides", &PyMap::collides, py::arg("points"), py::arg("radii"), py::kw_only(),
           py::arg("metric") = "l1", "radius >= distance (contact collides); True outside the map.")
      .def("check", &PyMap::check, py::arg("points"), py::arg("radii"), py::kw_only(), py::arg("metric") = "l1",
           "eodm.FREE, eodm.COLLISION or eodm.OUTSIDE for every point (uint8).")
      .def("closest", &PyMap::closest, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "Closest(distance, point, depth, code, signed_distance): the nearest surface point (an obstacle point "
           "outside, a free point inside), the black node at the distance and the signed distance (depth -1 and a "
           "NaN point where there is none).")
      .def("gradient", &PyMap::gradient, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "The signed distance's gradient, a unit vector pointing away from obstacles (outside from a nearest "
           "obstacle point, inside toward a nearest free point); zeros outside the map or without obstacles.")
      .def("first_contact", &PyMap::firstContact, py::arg("start"), py::arg("end"), py::arg("radii"), py::kw_only(),
           py::arg("metric") = "l1",
           "Motion(status, t) of a sphere swept from start to end: COLLISION with t its first contact, OUTSIDE "
           "with t where it leaves the map, FREE with t NaN (docs/math.md §11).")
      .def("locational_code", [](const PyMap& p, uint64_t code, int depth) { return p.map().locationalCode(code, depth); },
           py::arg("code"), py::arg("depth"), "The thesis' locational code of a node (closest()'s code and depth).")
      .def("__repr__", &PyMap::repr);
}

}  // namespace eodm::python
