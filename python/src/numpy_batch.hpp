// How the Python module reads numpy arguments: points as an (n, d) or (d,) float64 array, read
// in place when it is C-contiguous float64 (pybind11 converts anything else once), radii as a
// scalar or an (n,) array; and how it hands results back (one value for one point).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace eodm::python {

namespace py = pybind11;

// What a batch call accepts as points: converted to C-contiguous float64 only when it is not
// already (forcecast), so a planner's float64 array is never copied.
using PointArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

inline std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

struct PointBatch {
  const double* data = nullptr;
  size_t n = 0;
  bool single = false;  // a (d,) array: the results are scalars
};

inline PointBatch pointsOf(const PointArray& a, int d) {
  if (a.ndim() == 1 && a.shape(0) == d) return {a.data(), 1, true};
  if (a.ndim() == 2 && a.shape(1) == d) return {a.data(), static_cast<size_t>(a.shape(0)), false};
  const std::string ds = std::to_string(d);
  throw py::value_error("points must have shape (n, " + ds + ") or (" + ds + ",) for this " + ds +
                        "D map; got shape " + shapeText(a));
}

// Radii: one for every point (a number), or an (n,) array, read in place like the points.
struct RadiusBatch {
  PointArray array;             // the caller's radii, kept alive
  std::vector<double> repeated; // a number, repeated n times
  const double* data = nullptr;
};

inline RadiusBatch radiiOf(const py::handle& radii, size_t n) {
  RadiusBatch b;
  b.array = PointArray::ensure(radii);
  if (!b.array) throw py::value_error("radii must be a number or an array of numbers");
  if (b.array.ndim() == 0 || (b.array.ndim() == 1 && b.array.shape(0) == 1 && n != 1)) {
    b.repeated.assign(n, *b.array.data());
    b.data = b.repeated.data();
  } else if (b.array.ndim() == 1 && static_cast<size_t>(b.array.shape(0)) == n) {
    b.data = b.array.data();
  } else {
    throw py::value_error("radii must be a number or have shape (" + std::to_string(n) + ",); got shape " +
                          shapeText(b.array));
  }
  // The runtime takes a NaN or negative radius as a collision (fail closed, eodm.hpp); here,
  // where a caller can be told, it is an error instead. None arrives as NaN.
  for (size_t i = 0; i < n; ++i)
    if (!(b.data[i] >= 0))
      throw py::value_error("radii must be numbers >= 0 (not NaN or None); radius " + std::to_string(i) + " is " +
                            std::to_string(b.data[i]));
  return b;
}

}  // namespace eodm::python
