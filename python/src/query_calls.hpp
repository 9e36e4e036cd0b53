// The query calls eodm.Map and eodm.Atlas share (docs/python.md), written once: points as
// numpy batches (numpy_batch.hpp), one value for one point, the GIL released while the runtime
// answers. Owner is a binding class with
//   target()      the eodm::Map or eodm::Atlas, which have the same query calls;
//   run(single, f)  runs f with the GIL released as the owner needs (a map keeps it for one
//                 point, where releasing costs more than the query; an atlas always releases
//                 it and holds its shared lock, so that refresh() waits for the query).
#pragma once

#include <pybind11/numpy.h>

#include <cmath>
#include <string>

#include "bindings.hpp"
#include "numpy_batch.hpp"

namespace eodm::python {

template <class Owner>
struct QueryCalls {
  static py::object distance(const Owner& q, const PointArray& points, const std::string& metric) {
    const PointBatch b = pointsOf(points, q.target().dimension());
    const eodm::Metric m = metricOf(metric);
    if (b.single) {
      double o = 0;
      q.run(true, [&] { o = q.target().distance(b.data(), m); });
      return py::float_(o);
    }
    py::array_t<double> out(b.n);
    double* o = out.mutable_data();
    q.run(false, [&] { q.target().distance(b.data(), b.n, o, m); });
    return out;
  }

  static py::object signedDistance(const Owner& q, const PointArray& points, const std::string& metric) {
    const PointBatch b = pointsOf(points, q.target().dimension());
    const eodm::Metric m = metricOf(metric);
    if (b.single) {
      double o = 0;
      q.run(true, [&] { o = q.target().signedDistance(b.data(), m); });
      return py::float_(o);
    }
    py::array_t<double> out(b.n);
    double* o = out.mutable_data();
    q.run(false, [&] { q.target().signedDistance(b.data(), b.n, o, m); });
    return out;
  }

  static py::object collides(const Owner& q, const PointArray& points, const py::object& radii, const std::string& metric) {
    const PointBatch b = pointsOf(points, q.target().dimension());
    const RadiusBatch r = radiiOf(radii, b.n);
    const eodm::Metric m = metricOf(metric);
    if (b.single) {
      bool o = false;
      q.run(true, [&] { o = q.target().collides(b.data(), r.data()[0], m); });
      return py::bool_(o);
    }
    py::array_t<bool> out(b.n);
    bool* o = out.mutable_data();
    q.run(false, [&] { q.target().collides(b.data(), r.data(), b.n, o, m); });
    return out;
  }

  static py::object check(const Owner& q, const PointArray& points, const py::object& radii, const std::string& metric) {
    const PointBatch b = pointsOf(points, q.target().dimension());
    const RadiusBatch r = radiiOf(radii, b.n);
    const eodm::Metric m = metricOf(metric);
    if (b.single) {
      eodm::Status o = eodm::Status::Outside;
      q.run(true, [&] { o = q.target().check(b.data(), r.data()[0], m); });
      return py::int_(statusCode(o));
    }
    // The runtime writes its Status bytes straight into the array: they are the module's codes.
    static_assert(sizeof(eodm::Status) == sizeof(uint8_t));
    static_assert(static_cast<uint8_t>(eodm::Status::Free) == kFree &&
                  static_cast<uint8_t>(eodm::Status::Collision) == kCollision &&
                  static_cast<uint8_t>(eodm::Status::Outside) == kOutside);
    py::array_t<uint8_t> out(b.n);
    auto* o = reinterpret_cast<eodm::Status*>(out.mutable_data());
    q.run(false, [&] { q.target().check(b.data(), r.data(), b.n, o, m); });
    return out;
  }

  // A Closest(distance, point, depth, code, signed_distance) of arrays, or of scalars and one point.
  static py::object closest(const Owner& q, const PointArray& points, const std::string& metric) {
    const int d = q.target().dimension();
    const PointBatch b = pointsOf(points, d);
    const eodm::Metric m = metricOf(metric);
    py::array_t<double> distance(b.n), signedDistance(b.n);
    py::array_t<double> point({static_cast<py::ssize_t>(b.n), static_cast<py::ssize_t>(d)});
    py::array_t<int32_t> depth(b.n);
    py::array_t<uint64_t> code(b.n);
    double *dist = distance.mutable_data(), *pt = point.mutable_data(), *sd = signedDistance.mutable_data();
    int32_t* dep = depth.mutable_data();
    uint64_t* cod = code.mutable_data();
    q.run(false, [&] {
      for (size_t i = 0; i < b.n; ++i) {
        const eodm::Hit h = q.target().closest(b.data() + d * i, m);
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

  static py::object gradient(const Owner& q, const PointArray& points, const std::string& metric) {
    const int d = q.target().dimension();
    const PointBatch b = pointsOf(points, d);
    const eodm::Metric m = metricOf(metric);
    py::array_t<double> out({static_cast<py::ssize_t>(b.n), static_cast<py::ssize_t>(d)});
    double* o = out.mutable_data();
    q.run(false, [&] {
      for (size_t i = 0; i < b.n; ++i) q.target().gradient(b.data() + d * i, m, o + d * i);
    });
    if (b.single) return out[py::int_(0)];
    return out;
  }

  // Motion(status, t) for each segment start -> end swept by a sphere of its radius.
  static py::object firstContact(const Owner& q, const PointArray& start, const PointArray& end, const py::object& radii,
                                 const std::string& metric) {
    const int d = q.target().dimension();
    const PointBatch a = pointsOf(start, d), b = pointsOf(end, d);
    if (a.n != b.n || a.single != b.single)
      throw py::value_error("start and end must have the same shape; got " + shapeText(start) + " and " + shapeText(end));
    const RadiusBatch r = radiiOf(radii, a.n);
    const eodm::Metric m = metricOf(metric);
    py::array_t<uint8_t> status(a.n);
    py::array_t<double> t(a.n);
    uint8_t* st = status.mutable_data();
    double* tt = t.mutable_data();
    q.run(false, [&] {
      for (size_t i = 0; i < a.n; ++i) {
        const eodm::Motion motion = q.target().firstContact(a.data() + d * i, b.data() + d * i, r.data()[i], m);
        st[i] = statusCode(motion.status);
        tt[i] = motion.t;
      }
    });
    const py::object Motion = py::module_::import("eodm").attr("Motion");
    if (a.single) return Motion(py::int_(st[0]), py::float_(tt[0]));
    return Motion(status, t);
  }
};

// The query calls and their documentation, one table for both classes.
template <class Owner, class... Options>
void defineQueryCalls(py::class_<Owner, Options...>& c) {
  using Q = QueryCalls<Owner>;
  c.def("distance", &Q::distance, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
        "Exact distance to the nearest obstacle: 0 inside one, inf without obstacles, NaN outside the map.")
      .def("signed_distance", &Q::signedDistance, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "Exact signed distance: the distance outside obstacles, minus the distance to the nearest free point "
           "inside one, 0 on a surface; NaN outside the map (docs/math.md §10).")
      .def("collides", &Q::collides, py::arg("points"), py::arg("radii"), py::kw_only(), py::arg("metric") = "l1",
           "radius >= distance (contact collides); True outside the map.")
      .def("check", &Q::check, py::arg("points"), py::arg("radii"), py::kw_only(), py::arg("metric") = "l1",
           "eodm.FREE, eodm.COLLISION or eodm.OUTSIDE for every point (uint8).")
      .def("closest", &Q::closest, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "Closest(distance, point, depth, code, signed_distance): the nearest surface point (an obstacle point "
           "outside, a free point inside), the black node at the distance and the signed distance (depth -1 and a "
           "NaN point where there is none).")
      .def("gradient", &Q::gradient, py::arg("points"), py::kw_only(), py::arg("metric") = "l1",
           "The signed distance's gradient, a unit vector pointing away from obstacles (outside from a nearest "
           "obstacle point, inside toward a nearest free point); zeros outside the map or without obstacles.")
      .def("first_contact", &Q::firstContact, py::arg("start"), py::arg("end"), py::arg("radii"), py::kw_only(),
           py::arg("metric") = "l1",
           "Motion(status, t) of a sphere swept from start to end: COLLISION with t its first contact, OUTSIDE "
           "with t where it leaves the map, FREE with t NaN (docs/math.md §11).");
}

}  // namespace eodm::python
