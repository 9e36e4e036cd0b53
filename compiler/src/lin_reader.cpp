#include "lin_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "input_checks.hpp"
#include "reader_messages.hpp"

namespace eodmc {

namespace {

class LineParser {
 public:
  LineParser(const std::string& name, long line) : name_(name), line_(line) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(name_ + ":" + std::to_string(line_) + ": " + why);
  }

  // Splits on blanks; rejects bytes that cannot be part of a text .lin file.
  std::vector<std::string> fields(const std::string& text) const {
    std::vector<std::string> out;
    std::string cur;
    for (unsigned char c : text) {
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        if (!cur.empty()) out.push_back(cur), cur.clear();
      } else if (c < 0x20 || c >= 0x7f) {
        fail("binary data (byte 0x" + hex(c) + ") in a text file");
      } else {
        cur.push_back(static_cast<char>(c));
      }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
  }

  // A decimal integer, optionally negative (so that "-1" can be reported as out of range);
  // leading zeros are fine.
  long integer(const std::string& s, const char* what) const {
    const size_t start = (!s.empty() && s[0] == '-') ? 1 : 0;
    if (start == s.size()) fail(std::string(what) + " '" + shortened(s) + "' is not a number");
    for (size_t j = start; j < s.size(); ++j)
      if (!std::isdigit(static_cast<unsigned char>(s[j]))) fail(std::string(what) + " '" + shortened(s) + "' is not a number");
    const size_t first = std::min(s.find_first_not_of('0', start), s.size() - 1);
    if (s.size() - first > 9) fail(std::string(what) + " '" + shortened(s) + "' is out of range");
    const long v = std::stol(s.substr(first));
    return start ? -v : v;
  }

 private:
  static std::string hex(unsigned char c) {
    const char* d = "0123456789abcdef";
    return {d[c >> 4], d[c & 15]};
  }
  const std::string& name_;
  long line_;
};

std::string stripComment(const std::string& line) {
  const size_t hash = line.find('#');
  return hash == std::string::npos ? line : line.substr(0, hash);
}

// The world line's content: "origin X Y [Z] voxel-size S", and the line it is on.
struct WorldLine {
  std::vector<double> origin;
  double voxelSize = 1;
  long line = 0;
};

bool isWorldLine(const std::string& raw) {
  const size_t start = raw.find_first_not_of(" \t");
  return start != std::string::npos && raw.compare(start, std::strlen(kLinWorldPrefix), kLinWorldPrefix) == 0;
}

WorldLine parseWorldLine(const std::string& raw, const LineParser& p, long line) {
  const std::string body = raw.substr(raw.find(kLinWorldPrefix) + std::strlen(kLinWorldPrefix));
  const std::vector<std::string> f = p.fields(body);
  const char* const expected = "expected 'eodm-world: origin X Y [Z] voxel-size S'";
  if (f.size() < 5 || f.size() > 6 || f[0] != "origin" || f[f.size() - 2] != "voxel-size") p.fail(expected);
  const auto number = [&](const std::string& text, const char* what) {
    const std::optional<double> v = parseDecimal(text);
    if (!v) p.fail(std::string("eodm-world: ") + what + " '" + shortened(text) + "' is not a decimal number");
    return *v;
  };
  WorldLine w;
  w.line = line;
  for (size_t i = 1; i + 2 < f.size(); ++i) w.origin.push_back(number(f[i], "origin"));
  w.voxelSize = number(f.back(), "voxel-size");
  return w;
}

// Once the size line has said the dimension: one origin coordinate per axis, and usable units.
void applyWorldLine(const WorldLine& w, const std::string& name, NodeList& list) {
  const LineParser p(name, w.line);
  if (static_cast<int>(w.origin.size()) != list.dimension)
    p.fail("eodm-world: origin has " + std::to_string(w.origin.size()) + " coordinates for a " +
           std::to_string(list.dimension) + "D map");
  for (int a = 0; a < list.dimension; ++a) list.origin[a] = w.origin[a];
  list.voxelSize = w.voxelSize;
  checkWorldUnits(name + ":" + std::to_string(w.line) + ": eodm-world", list.voxelSize, list.origin, list.dimension);
}

}  // namespace

NodeList LinReader::read(std::istream& in, const std::string& name) const {
  NodeList list;
  std::string raw;
  long lineNo = 0;
  int headerLines = 0;
  std::optional<WorldLine> world;
  bool nodesStarted = false;
  while (std::getline(in, raw)) {
    ++lineNo;
    LineParser p(name, lineNo);
    if (isWorldLine(raw)) {
      if (nodesStarted) p.fail("the eodm-world line must come before the first node");
      if (world) p.fail("a second eodm-world line (the first is line " + std::to_string(world->line) + ")");
      world = parseWorldLine(raw, p, lineNo);
      continue;
    }
    const std::vector<std::string> f = p.fields(stripComment(raw));
    if (f.empty()) continue;

    if (headerLines == 0) {
      size_t i = 0;
      if (f[0] == "levels") i = 1;
      if (f.size() != i + 1) p.fail("expected the number of levels alone on the first line");
      const long n = p.integer(f[i], "levels");
      if (n < 1 || n > 16) p.fail("levels must be between 1 and 16, got " + std::to_string(n));
      list.levels = static_cast<int>(n);
      ++headerLines;
      continue;
    }
    if (headerLines == 1) {
      if (f.size() != 3) p.fail("expected the world size 'sx sy sz' on the second line");
      // The thesis writes 2^levels; a smaller size is the map's extent along that axis, from 0.
      const long edge = 1L << list.levels;
      long s[3];
      for (int a = 0; a < 3; ++a) s[a] = p.integer(f[a], "size");
      for (int a = 0; a < 2; ++a)
        if (s[a] < 1 || s[a] > edge)
          p.fail("size " + std::to_string(s[a]) + " is outside 1..2^levels = " + std::to_string(edge));
      if (s[2] < 0 || s[2] > edge)
        p.fail("sz must be 1..2^levels = " + std::to_string(edge) + ", or 0 (2D), got " + std::to_string(s[2]));
      list.dimension = s[2] == 0 ? 2 : 3;
      Extent extent;
      for (int a = 0; a < list.dimension; ++a) extent.hi[a] = static_cast<uint32_t>(s[a]);
      list.extent = extent;
      ++headerLines;
      continue;
    }

    if (!nodesStarted && world) applyWorldLine(*world, name, list);
    nodesStarted = true;
    if (f.size() < 2) p.fail("expected 'LC depth', got one field");
    if (f.size() > 2) p.fail("expected 'LC depth', got " + std::to_string(f.size()) + " fields");
    const long level = p.integer(f[1], "depth");
    const long depth = convention_ == LevelConvention::Depth ? level : list.levels - level;
    if (depth < 0 || depth > list.levels)
      p.fail((convention_ == LevelConvention::Depth ? "depth " : "height ") + std::to_string(level) +
             " is outside 0.." + std::to_string(list.levels));
    const std::string& lc = f[0];
    for (char c : lc)
      if (!std::isdigit(static_cast<unsigned char>(c))) p.fail("locational code '" + shortened(lc) + "' is not a number");
    size_t first = lc.find_first_not_of('0');
    const std::string digits = first == std::string::npos ? std::string() : lc.substr(first);
    const int base = 1 << list.dimension;
    if (static_cast<long>(digits.size()) > depth)
      p.fail("locational code '" + shortened(lc) + "' has " + std::to_string(digits.size()) + " digits, more than depth " +
             std::to_string(depth));
    uint64_t code = 0;
    for (char c : digits) {
      const int digit = c - '0';
      if (digit >= base)
        p.fail("digit " + std::string(1, c) + " in locational code '" + shortened(lc) + "' is out of range for a " +
               std::to_string(list.dimension) + "D tree (0.." + std::to_string(base - 1) + ")");
      code = code * base + digit;
    }
    // The code has `depth` digits (left-padded); shift it to the finest level.
    list.nodes.push_back({code << (list.dimension * (list.levels - depth)), static_cast<int>(depth)});
  }
  if (in.bad()) throw InputError(name + ": read error");
  if (headerLines == 0)
    throw InputError(name + ":" + std::to_string(std::max(lineNo, 1L)) + ": empty file (no levels line)");
  if (headerLines == 1)
    throw InputError(name + ":" + std::to_string(lineNo) + ": missing the world size line 'sx sy sz'");
  if (!nodesStarted && world) applyWorldLine(*world, name, list);  // a map without obstacles
  return list;
}

NodeList LinReader::readFile(const std::string& path) const {
  RegularFileStream file(path);
  return read(file.stream(), path);
}

}  // namespace eodmc
