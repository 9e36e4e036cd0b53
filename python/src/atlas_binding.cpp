// eodm.Atlas: the runtime's atlas (eodm/atlas.hpp, docs/atlas.md) with the numpy batch calls of
// eodm.Map, releasing the GIL as they do, and refresh().
#include <pybind11/numpy.h>

#include <cmath>
#include <mutex>
#include <shared_mutex>
#include <string>

#include "bindings.hpp"
#include "eodm/atlas.hpp"
#include "numpy_batch.hpp"

namespace eodm::python {

namespace {

// An atlas and the lock that keeps refresh() from running during a query: queries run with the
// GIL released, so another Python thread may call refresh() meanwhile. Queries share the lock.
class PyAtlas {
 public:
  PyAtlas(const std::string& dir, uint64_t maxMappedBytes, bool checkTileHashes)
      : atlas_(eodm::Atlas::open(checkedPath(dir, "dir"), options(maxMappedBytes, checkTileHashes))) {}

  const eodm::Atlas& atlas() const { return atlas_; }

  bool refresh() {
    py::gil_scoped_release free;
    std::unique_lock<std::shared_mutex> lock(queries_);
    return atlas_.refresh();
  }

  py::tuple origin() const {
    py::tuple t(atlas_.dimension());
    for (int a = 0; a < atlas_.dimension(); ++a) t[a] = atlas_.origin()[a];
    return t;
  }

  py::tuple extent() const {
    double lo[3], hi[3];
    atlas_.extent(lo, hi);
    py::tuple l(atlas_.dimension()), h(atlas_.dimension());
    for (int a = 0; a < atlas_.dimension(); ++a) l[a] = lo[a], h[a] = hi[a];
    return py::make_tuple(l, h);
  }

  template <class Query>
  void run(Query query) const {
    py::gil_scoped_release free;
    std::shared_lock<std::shared_mutex> lock(queries_);
    query();
  }

  py::object distance(const PointArray& points, const std::string& metric) const {
    const PointBatch b = pointsOf(points, atlas_.dimension());
    const eodm::Metric m = metricOf(metric);
    py::array_t<double> out(b.n);
    double* o = out.mutable_data();
    run([&] { atlas_.distance(b.data, b.n, o, m); });
    if (b.single) return py::float_(o[0]);
    return out;
  }

  py::object collides(const PointArray& points, const py::object& radii, const std::string& metric) const {
    const PointBatch b = pointsOf(points, atlas_.dimension());
    const RadiusBatch r = radiiOf(radii, b.n);
    const eodm::Metric m = metricOf(metric);
    py::array_t<bool> out(b.n);
    bool* o = out.mutable_data();
    run([&] { atlas_.collides(b.data, r.data, b.n, o, m); });
    if (b.single) return py::bool_(o[0]);
    return out;
  }

  py::object check(const PointArray& points, const py::object& radii, const std::string& metric) const {
    const PointBatch b = pointsOf(points, atlas_.dimension());
    const RadiusBatch r = radiiOf(radii, b.n);
    const eodm::Metric m = metricOf(metric);
    static_assert(sizeof(eodm::Status) == sizeof(uint8_t));
    py::array_t<uint8_t> out(b.n);
    auto* o = reinterpret_cast<eodm::Status*>(out.mutable_data());
    run([&] { atlas_.check(b.data, r.data, b.n, o, m); });
    if (b.single) return py::int_(statusCode(o[0]));
    return out;
  }

  // As Map.closest: a Closest of arrays, or of scalars and one point.
  py::object closest(const PointArray& points, const std::string& metric) const {
    const int d = atlas_.dimension();
    const PointBatch b = pointsOf(points, d);
    const eodm::Metric m = metricOf(metric);
    py::array_t<double> distance(b.n), signedDistance(b.n);
    py::array_t<double> point({static_cast<py::ssize_t>(b.n), static_cast<py::ssize_t>(d)});
    py::array_t<int32_t> depth(b.n);
    py::array_t<uint64_t> code(b.n);
    double *dist = distance.mutable_data(), *pt = point.mutable_data(), *sd = signedDistance.mutable_data();
    int32_t* dep = depth.mutable_data();
    uint64_t* cod = code.mutable_data();
    run([&] {
      for (size_t i = 0; i < b.n; ++i) {
        const eodm::Hit h = atlas_.closest(b.data + d * i, m);
        dist[i] = h.distance;
        sd[i] = h.signedDistance;
        dep[i] = h.depth;
        cod[i] = h.morton;
        for (int a = 0; a < d; ++a) pt[d * i + a] = h.found() ? h.point[a] : std::nan("");
      }
    });
    const py::object Closest = py::module_::import("eodm").attr("Closest");
    if (b.single)
      return Closest(py::float_(dist[0]), point[py::int_(0)], py::int_(dep[0]), py::int_(cod[0]), py::float_(sd[0]));
    return Closest(distance, point, depth, code, signedDistance);
  }

  std::string repr() const {
    return "<eodm.Atlas " + std::to_string(atlas_.dimension()) + "D, " + std::to_string(atlas_.tileCount()) +
           " tiles, generation " + std::to_string(atlas_.generation()) + ">";
  }

 private:
  static eodm::AtlasOptions options(uint64_t maxMappedBytes, bool checkTileHashes) {
    eodm::AtlasOptions o;
    o.maxMappedBytes = maxMappedBytes;
    o.checkTileHashes = checkTileHashes;
    return o;
  }

  eodm::Atlas atlas_;
  mutable std::shared_mutex queries_;
};

}  // namespace

void bindAtlas(py::module_& m) {
  py::class_<PyAtlas>(m, "Atlas",
                      "An atlas directory (eodmc atlas build): tiles plus a manifest, answering as the single map of "
                      "the same source. Tiles are mapped on first touch.")
      .def(py::init<const std::string&, uint64_t, bool>(), py::arg("dir"), py::kw_only(), py::arg("max_mapped_bytes") = 0,
           py::arg("check_tile_hashes") = true,
           "Maps and checks DIR/manifest.eodm-atlas only. max_mapped_bytes > 0 unmaps the least recently used tiles "
           "past it; check_tile_hashes hashes each tile when first mapped.")
      .def_property_readonly("dimension", [](const PyAtlas& p) { return p.atlas().dimension(); })
      .def_property_readonly("levels", [](const PyAtlas& p) { return p.atlas().levels(); })
      .def_property_readonly("origin", &PyAtlas::origin, "world coordinates of voxel corner 0")
      .def_property_readonly("voxel_size", [](const PyAtlas& p) { return p.atlas().voxelSize(); })
      .def_property_readonly("extent", &PyAtlas::extent, "(lo, hi): the world corners of the source's extent")
      .def_property_readonly("tile_count", [](const PyAtlas& p) { return p.atlas().tileCount(); })
      .def_property_readonly("mapped_tiles", [](const PyAtlas& p) { return p.atlas().mappedTiles(); })
      .def_property_readonly("mapped_bytes", [](const PyAtlas& p) { return p.atlas().mappedBytes(); })
      .def_property_readonly("generation", [](const PyAtlas& p) { return p.atlas().generation(); })
      .def("refresh", &PyAtlas::refresh,
           "Moves to the newest generation (waiting for queries of other threads to end); True when it moved")
      .def("distance", &PyAtlas::distance, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "As Map.distance")
      .def("collides", &PyAtlas::collides, py::arg("points"), py::arg("radii"), py::kw_only(), py::arg("metric") = "l1",
           "As Map.collides")
      .def("check", &PyAtlas::check, py::arg("points"), py::arg("radii"), py::kw_only(), py::arg("metric") = "l1",
           "As Map.check")
      .def("closest", &PyAtlas::closest, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "As Map.closest; signed_distance is the distance (0 inside)")
      .def("__repr__", &PyAtlas::repr);
}

}  // namespace eodm::python
