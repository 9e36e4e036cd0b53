// How the Python module reads numpy arguments: points as an (n, d) or (d,) float64 array and radii
// as a scalar or an (n,) array, each copied once into the call's own buffer; and how it hands
// results back (one value for one point).
//
// Why a copy: the runtime answers with the GIL released, and another Python thread may then free
// the caller's buffer. numpy's resize(refcheck=False) reallocates an array even while a buffer
// export of it is held, so holding one would not keep the memory alive. The copy is one pass over
// the input, 1 to 3 % of a batch's time (docs/python.md, "Threads").
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace eodm::python {

namespace py = pybind11;

// What a batch call accepts as points: anything numpy converts to float64 (forcecast).
using PointArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

struct PointBatch {
  std::vector<double> values;  // the call's own copy, n * d coordinates
  size_t n = 0;
  bool single = false;  // a (d,) array: the results are scalars
  const double* data() const { return values.data(); }
};

inline PointBatch pointsOf(const PointArray& a, int d) {
  const auto batch = [&](size_t n, bool single) {
    return PointBatch{std::vector<double>(a.data(), a.data() + n * static_cast<size_t>(d)), n, single};
  };
  if (a.ndim() == 1 && a.shape(0) == d) return batch(1, true);
  if (a.ndim() == 2 && a.shape(1) == d) return batch(static_cast<size_t>(a.shape(0)), false);
  const std::string ds = std::to_string(d);
  throw py::value_error("points must have shape (n, " + ds + ") or (" + ds + ",) for this " + ds +
                        "D map; got shape " + shapeText(a));
}

// Radii: one for every point (a number), or an (n,) array, copied like the points.
struct RadiusBatch {
  std::vector<double> values;  // one radius per point
  const double* data() const { return values.data(); }
};

inline RadiusBatch radiiOf(const py::handle& radii, size_t n) {
  RadiusBatch b;
  const PointArray array = PointArray::ensure(radii);
  if (!array) throw py::value_error("radii must be a number or an array of numbers");
  if (array.ndim() == 0 || (array.ndim() == 1 && array.shape(0) == 1 && n != 1)) {
    b.values.assign(n, *array.data());
  } else if (array.ndim() == 1 && static_cast<size_t>(array.shape(0)) == n) {
    b.values.assign(array.data(), array.data() + n);
  } else {
    throw py::value_error("radii must be a number or have shape (" + std::to_string(n) + ",); got shape " +
                          shapeText(array));
  }
  // The runtime takes a NaN or negative radius as a collision (fail closed, eodm.hpp); here,
  // where a caller can be told, it is an error instead. None arrives as NaN.
  for (size_t i = 0; i < n; ++i)
    if (!(b.values[i] >= 0))
      throw py::value_error("radii must be numbers >= 0 (not NaN or None); radius " + std::to_string(i) + " is " +
                            std::to_string(b.values[i]));
  return b;
}

}  // namespace eodm::python
