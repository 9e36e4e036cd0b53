#include "octomap_file.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "input_checks.hpp"
#include "eodmc/node_list.hpp"
#include "reader_messages.hpp"

namespace eodmc {

namespace {

const char kBinaryFirstLine[] = "# Octomap OcTree binary file";
const char kFullFirstLine[] = "# Octomap OcTree file";
constexpr int kMaxDepth = 16;  // OctoMap keys are 16 bits: depth 16 is one voxel

bool startsWith(const std::string& s, size_t at, const char* prefix) {
  return s.compare(at, std::strlen(prefix), prefix) == 0;
}

class HeaderParser {
 public:
  HeaderParser(OctomapFile& f) : f_(f), s_(f.bytes) {}

  [[noreturn]] void fail(const std::string& why) const { throw InputError(f_.name + ": " + why); }

  // The library reads the header with operator>>: tokens separated by any white space; a token
  // starting with '#' or an unknown keyword skips the rest of its line; "data" ends the header
  // and the node stream starts after the end of that line.
  void parse() {
    const size_t firstEnd = s_.find('\n');
    pos_ = firstEnd == std::string::npos ? s_.size() : firstEnd + 1;
    bool sawSize = false;
    for (;;) {
      const std::string token = next();
      if (token.empty()) fail("OctoMap header has no 'data' line (not an OctoMap file, or truncated)");
      if (token == "data") {
        skipLine();
        break;
      }
      if (token[0] == '#') {
        skipLine();
        continue;
      }
      const bool known = token == "id" || token == "res" || token == "size";
      if (!known) {
        skipLine();
        continue;
      }
      // Each key once: the library keeps the last, a reader of the file may well take the first.
      if (!seen_.insert(token).second) fail("OctoMap header: '" + token + "' appears twice");
      if (token == "id") {
        f_.id = next();
      } else if (token == "res") {
        f_.resolution = decimal(next(), "res");
      } else {
        f_.nodes = count(next());
        sawSize = true;
      }
    }
    if (f_.id.empty()) fail("OctoMap header has no tree type ('id' line)");
    if (f_.id == "1") f_.id = "OcTree";  // the library's fix for a deprecated id
    // A .bt holds occupancy bits only, whatever tree wrote it: the occupancy types liboctomap
    // ships. Anything else is not a tree this reader knows how the library would read.
    if (f_.encoding == OctomapEncoding::Binary && f_.id != "OcTree" && f_.id != "ColorOcTree" && f_.id != "OcTreeStamped")
      fail("OctoMap header: tree type '" + shortened(f_.id) + "' is not an occupancy tree liboctomap writes as .bt "
           "(OcTree, ColorOcTree, OcTreeStamped)");
    if (!(f_.resolution > 0) || !std::isfinite(f_.resolution))
      fail("OctoMap header: resolution ('res') must be a positive number");
    if (!sawSize) fail("OctoMap header has no node count ('size' line)");
    if (f_.nodes == 0) fail("empty OctoMap tree (the header says size 0): no voxels to build a map from");
    f_.dataOffset = pos_;
  }

 private:
  std::string next() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    const size_t start = pos_;
    while (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    return s_.substr(start, pos_ - start);
  }

  void skipLine() {
    const size_t end = s_.find('\n', pos_);
    pos_ = end == std::string::npos ? s_.size() : end + 1;
  }

  // Strictly decimal (input_checks.hpp): strtod would take hex, inf and nan, which the
  // library's operator>> reads differently or not at all.
  double decimal(const std::string& text, const char* key) const {
    const std::optional<double> v = parseDecimal(text);
    if (!v) fail(std::string("OctoMap header: ") + key + " '" + shortened(text) + "' is not a decimal number");
    return *v;
  }

  // The node count: decimal digits only, below 2^32 (what the library's unsigned int holds).
  uint64_t count(const std::string& text) const {
    const std::optional<uint64_t> v = parseCount(text, 4294967295ull);
    if (!v) fail("OctoMap header: size '" + shortened(text) + "' is not a node count (decimal digits, below 2^32)");
    return *v;
  }

  OctomapFile& f_;
  std::set<std::string> seen_;
  const std::string& s_;
  size_t pos_ = 0;
};

// Walks the node stream the way the library's reader will, without building anything.
class StreamWalker {
 public:
  explicit StreamWalker(const OctomapFile& f) : f_(f), pos_(f.dataOffset) {}

  // .bt: per node two bytes, two bits per child (01 occupied leaf, 10 free leaf, 11 inner node,
  // 00 no child); the inner children follow depth first, in child order.
  uint64_t walkBinary(int depth) {
    const unsigned char lo = byte(), hi = byte();
    const unsigned bits = lo | (hi << 8);
    uint64_t count = 1;
    for (int i = 0; i < 8; ++i) {
      const unsigned code = (bits >> (2 * i)) & 3;
      if (code == 0) continue;
      ++count;
      if (code == 3 && depth + 1 == kMaxDepth) fail("a voxel (depth 16) has children: corrupt node stream");
    }
    for (int i = 0; i < 8; ++i)
      if (((bits >> (2 * i)) & 3) == 3) count += walkBinary(depth + 1) - 1;  // the child is counted above
    return count;
  }

  // .ot: per node its payload, then one byte with a bit per existing child, children depth
  // first.
  uint64_t walkFull(int depth, size_t payload) {
    need(payload);
    pos_ += payload;
    const unsigned children = byte();
    if (children != 0 && depth == kMaxDepth) fail("a voxel (depth 16) has children: corrupt node stream");
    uint64_t count = 1;
    for (int i = 0; i < 8; ++i)
      if (children & (1u << i)) count += walkFull(depth + 1, payload);
    return count;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const { throw InputError(f_.name + ": " + why); }

  void need(size_t n) const {
    if (f_.bytes.size() - pos_ < n)
      fail("truncated: the node stream ends at byte " + std::to_string(f_.bytes.size()) +
           " in the middle of a node (the header declares " + std::to_string(f_.nodes) + " nodes)");
  }

  unsigned byte() {
    need(1);
    return static_cast<unsigned char>(f_.bytes[pos_++]);
  }

  const OctomapFile& f_;
  size_t pos_;
};

// Bytes per node before the child byte in a .ot file, for the tree types liboctomap ships;
// 0 when unknown.
size_t fullPayload(const std::string& id) {
  if (id == "OcTree" || id == "OcTreeStamped") return 4;  // float log-odds (no stamp on disk)
  if (id == "ColorOcTree") return 4 + 3;                  // log-odds, then r, g, b
  return 0;
}

}  // namespace

OctomapFile parseOctomapFile(std::string bytes, const std::string& name) {
  OctomapFile f;
  f.name = name;
  f.bytes = std::move(bytes);
  if (startsWith(f.bytes, 0, kBinaryFirstLine)) f.encoding = OctomapEncoding::Binary;
  else if (startsWith(f.bytes, 0, kFullFirstLine)) f.encoding = OctomapEncoding::Full;
  else
    throw InputError(name + ": not an OctoMap file (the first line is not '" + kBinaryFirstLine + "' or '" +
                     kFullFirstLine + "')");
  HeaderParser(f).parse();

  StreamWalker walker(f);
  uint64_t found = 0;
  if (f.encoding == OctomapEncoding::Binary) {
    found = walker.walkBinary(0);
  } else if (const size_t payload = fullPayload(f.id)) {
    found = walker.walkFull(0, payload);
  } else {
    return f;  // walked stays false
  }
  if (found != f.nodes)
    throw InputError(name + ": the header declares " + std::to_string(f.nodes) + " nodes but the stream holds " +
                     std::to_string(found));
  f.walked = true;
  return f;
}

OctomapFile readOctomapFile(const std::string& path) {
  RegularFileStream file(path);
  std::ostringstream s;
  s << file.stream().rdbuf();
  if (file.stream().bad() || s.bad()) throw InputError(path + ": read error");
  return parseOctomapFile(s.str(), path);
}

}  // namespace eodmc
