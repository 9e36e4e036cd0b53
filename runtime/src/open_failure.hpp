// How Map::open reports a file it refuses: an eodm::Error naming the file, the byte offset of
// the offending bytes and what is wrong with them. Shared by map_open.cpp and map_verify.cpp.
#pragma once

#include <cstdint>
#include <string>

#include "eodm/eodm.hpp"

namespace eodm::detail {

[[noreturn]] inline void fail(const std::string& name, uint64_t offset, const std::string& what) {
  throw Error(name + ": byte " + std::to_string(offset) + ": " + what);
}

inline std::string hex(uint32_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s = "0x";
  for (int i = 28; i >= 0; i -= 4) s.push_back(digits[(v >> i) & 15]);
  return s;
}

const char* sectionName(uint32_t id);

}  // namespace eodm::detail
