// Numbers as eodmc reads and writes them: finite values written in full on input, the shortest
// round-tripping text and %.17g on output.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace eodmc::cli {

// Why `s` is not a finite number written in full, or nullptr when it is one (stored in v).
// strtod alone would read "1x" as 1, "" as 0, and accept "nan" and "inf".
inline const char* numberError(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) return "is not a number";
  if (!std::isfinite(v)) return "is not finite";
  return nullptr;
}

// The shortest text that reads back as the same double: input coordinates echo as written, and
// an origin of -3.76 prints as -3.76, not -3.7599999999999998.
inline std::string shortest(double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A distance column: %.17g, "inf" when there is no obstacle, "nan" outside the map.
inline std::string distanceText(double d) {
  if (std::isnan(d)) return "nan";
  if (std::isinf(d)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", d);
  return buf;
}

}  // namespace eodmc::cli
