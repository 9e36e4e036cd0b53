#include "memory_budget.hpp"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <stdexcept>

#include "eodmc/node_list.hpp"
#include "eodmc/input_error.hpp"

namespace eodmc {

uint64_t physicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long pageSize = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || pageSize <= 0) return 0;
  return static_cast<uint64_t>(pages) * static_cast<uint64_t>(pageSize);
}

uint64_t defaultMemoryBudget() { return physicalMemoryBytes() / 2; }

uint64_t parseByteSize(const std::string& text) {
  size_t digits = 0;
  while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) ++digits;
  if (digits == 0 || digits > 15) throw std::invalid_argument("'" + text + "' is not a size (say 512M or 8G)");
  uint64_t value = std::stoull(text.substr(0, digits));
  std::string unit;
  for (size_t i = digits; i < text.size(); ++i) unit.push_back(static_cast<char>(std::toupper(text[i])));
  if (unit.size() >= 2 && unit.substr(unit.size() - 2) == "IB") unit.resize(unit.size() - 2);
  else if (!unit.empty() && unit.back() == 'B') unit.pop_back();
  static const std::string kUnits = "KMGT";
  if (unit.size() > 1 || (unit.size() == 1 && kUnits.find(unit[0]) == std::string::npos))
    throw std::invalid_argument("'" + text + "': unknown unit (use K, M, G or T)");
  const int shift = unit.empty() ? 0 : 10 * (1 + static_cast<int>(kUnits.find(unit[0])));
  if (shift > 0 && value > (~uint64_t{0} >> shift)) throw std::invalid_argument("'" + text + "' is too large");
  return value << shift;
}

std::string formatBytes(uint64_t bytes) {
  static const char* const kUnits[] = {"KiB", "MiB", "GiB", "TiB"};
  if (bytes < 1024) return std::to_string(bytes) + " bytes";
  double v = static_cast<double>(bytes);
  int unit = -1;
  while (v >= 1024 && unit < 3) v /= 1024, ++unit;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %s", v, kUnits[unit]);
  return buf;
}

void checkMemoryBudget(const std::string& name, uint64_t nodes, const char* what, uint64_t budget,
                       uint64_t bytesEach, const char* task, const std::string& cap) {
  if (budget == 0 || nodes <= budget / bytesEach) return;
  throw InputError(name + ": " + task + " would need about " + formatBytes(nodes * bytesEach) + " (" +
                   std::to_string(nodes) + " " + what + " at ~" +
                   (bytesEach % 1024 == 0 ? std::to_string(bytesEach / 1024) + " KiB" : std::to_string(bytesEach) + " bytes") +
                   " each), more than " + (cap.empty() ? "--max-memory " + formatBytes(budget) : cap) +
                   (std::string(what).find("OctoMap") == 0 ? "; crop it with --bbox or raise --max-memory"
                                                           : "; raise --max-memory"));
}

}  // namespace eodmc
