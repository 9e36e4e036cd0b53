// How the readers word what they refuse: one wording for a file that cannot be opened, and input
// quoted so that no message floods the terminal.
#pragma once

#include <cerrno>
#include <charconv>
#include <cstring>
#include <string>

#include "eodmc/input_error.hpp"

namespace eodmc {

// The error every reader gives for a file it cannot open, with the system's reason (errno as
// the failed open left it); the runtime's Map::open words it the same way.
inline InputError cannotOpenForReading(const std::string& path) {
  return InputError(path + ": cannot open for reading: " + std::strerror(errno));
}

// A token from an input file as an error message quotes it: at most 40 characters (then
// "...", and how long it was), control bytes shown as '?', so that a hostile 30 MB token or a
// binary blob never floods the terminal.
inline std::string shortened(const std::string& token) {
  constexpr size_t kMax = 40;
  std::string s = token.substr(0, kMax);
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  if (token.size() > kMax) s += "... (" + std::to_string(token.size()) + " bytes)";
  return s;
}

// A number as a message quotes it: the shortest text that reads back as the same double.
inline std::string shortestText(double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Throws the InputError "where: why".
[[noreturn]] inline void failAt(const std::string& where, const std::string& why) { throw InputError(where + ": " + why); }

}  // namespace eodmc
