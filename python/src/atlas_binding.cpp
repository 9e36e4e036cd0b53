// eodm.Atlas: the runtime's atlas (eodm/atlas.hpp, docs/atlas.md) with eodm.Map's query calls
// (query_calls.hpp, one template for both), and refresh().
#include <pybind11/numpy.h>

#include <mutex>
#include <shared_mutex>
#include <string>

#include "bindings.hpp"
#include "eodm/atlas.hpp"
#include "query_calls.hpp"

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

  const eodm::Atlas& target() const { return atlas_; }

  // Every query releases the GIL and holds the shared lock, even for one point: refresh() may
  // be waiting in another thread.
  template <class Query>
  void run(bool, Query query) const {
    py::gil_scoped_release free;
    std::shared_lock<std::shared_mutex> lock(queries_);
    query();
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
  py::class_<PyAtlas> atlas(m, "Atlas",
                            "An atlas directory (eodmc atlas build): tiles plus a manifest, answering as the single map "
                            "of the same source (every query call of eodm.Map). Tiles are mapped on first touch.");
  defineQueryCalls(atlas);
  atlas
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
      .def("__repr__", &PyAtlas::repr);
}

}  // namespace eodm::python
