// PLAN/plan.txt: one "key values" line each, doubles in hexadecimal (%a) so that they read back
// bit for bit, the bucket lines last but for the checksum line, whose 16 hex digits are the
// content hash of every byte before it: a plan file cut short, edited or damaged is refused.
#include "atlas_plan.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "compiled_map.hpp"
#include "eodm/content_hash.hpp"
#include "eodmc/eodmc.hpp"
#include "eodmc/input_error.hpp"
#include "input_checks.hpp"

namespace eodmc {

namespace {

constexpr const char* kMagic = "eodm-atlas-plan 1";

std::string hexDouble(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

std::string hex64(uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

class PlanLines {
 public:
  PlanLines(std::string file, std::string text) : file_(std::move(file)), in_(std::move(text)) {}
  // The next line's words after `key`; fails when the next line is not `key`.
  bool next(std::string& key) {
    if (!std::getline(in_, line_)) return false;
    ++number_;
    words_.clear();
    words_.str(line_);
    return static_cast<bool>(words_ >> key);
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(file_ + ":" + std::to_string(number_) + ": " + why + ": the plan is damaged; make it again");
  }
  uint64_t count() {
    std::string w;
    if (!(words_ >> w) || w.empty() || w.find_first_not_of("0123456789") != std::string::npos || w.size() > 19)
      fail("expected a count");
    return std::strtoull(w.c_str(), nullptr, 10);
  }
  int64_t integer() {
    std::string w;
    if (!(words_ >> w)) fail("expected an integer");
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (*end != '\0' || errno != 0) fail("expected an integer, not " + w);
    return v;
  }
  double real() {
    std::string w;
    if (!(words_ >> w)) fail("expected a number");
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v)) fail("expected a finite number, not " + w);
    return v;
  }
  std::string rest() {
    std::string r;
    std::getline(words_ >> std::ws, r);
    return r;
  }
  void end() {
    std::string w;
    if (words_ >> w) fail("more than the line should hold: " + w);
  }

 private:
  std::string file_;
  std::istringstream in_;
  std::string line_;
  std::istringstream words_;
  int number_ = 0;
};

}  // namespace

PlanSource planSourceOf(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot read: " + std::strerror(errno));
  PlanSource s;
  s.path = path;
  s.size = static_cast<uint64_t>(st.st_size);
  s.modifiedNs = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return s;
}

void writePlanFile(const AtlasPlan& p) {
  std::ostringstream s;
  s << kMagic << "\n";
  for (const PlanSource& src : p.sources) s << "source " << src.size << " " << src.modifiedNs << " " << src.path << "\n";
  s << "min-points " << p.minPoints << "\n";
  s << "resolution " << hexDouble(p.frame.voxelSize) << "\n";
  s << "origin " << hexDouble(p.frame.origin[0]) << " " << hexDouble(p.frame.origin[1]) << " " << hexDouble(p.frame.origin[2])
    << "\n";
  s << "levels " << p.frame.levels << "\n";
  s << "extent";
  for (int a = 0; a < 3; ++a) s << " " << p.frame.extent->lo[a];
  for (int a = 0; a < 3; ++a) s << " " << p.frame.extent->hi[a];
  s << "\n";
  s << "flags " << p.frame.sourceFlags << "\n";
  s << "tile-levels " << p.tileLevels << "\n";
  s << "halo " << p.halo << "\n";
  s << "tiles " << p.grid.count << "\n";
  s << "points " << p.points << "\n";
  for (const auto& [tile, bytes] : p.buckets) s << "bucket " << tile << " " << bytes << "\n";
  std::string text = s.str();
  const eodm::format::ContentHash h = eodm::format::contentHash(text.data(), text.size());
  text += "checksum " + hex64(h.lo) + "\n";
  writeRegularFileAtomically(p.planFile(), reinterpret_cast<const unsigned char*>(text.data()), text.size());
}

AtlasPlan readAtlasPlan(const std::string& dir) {
  AtlasPlan p;
  p.dir = dir;
  const std::string file = p.planFile();
  // A regular file only (input_checks.hpp), refused, never waited on, when it is a FIFO.
  std::string text;
  try {
    RegularFileStream in(file);
    std::ostringstream all;
    all << in.stream().rdbuf();
    text = all.str();
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (" + dir + " is not an atlas plan: make one with eodmc atlas plan)");
  }
  // The checksum line: the last one.
  const size_t mark = text.rfind("checksum ");
  const eodm::format::ContentHash h = eodm::format::contentHash(text.data(), mark == std::string::npos ? 0 : mark);
  if (mark == std::string::npos || (mark > 0 && text[mark - 1] != '\n') || text.compare(mark, std::string::npos, "checksum " + hex64(h.lo) + "\n") != 0)
    throw InputError(file + ": its checksum line is missing or does not match its content: the plan is damaged; make it again");
  if (text.compare(0, std::strlen(kMagic) + 1, std::string(kMagic) + "\n") != 0)
    throw InputError(file + ":1: not \"" + std::string(kMagic) + "\": not an atlas plan this eodmc reads");

  PlanLines lines(file, text.substr(0, mark));
  std::string key;
  lines.next(key);  // the magic
  bool extent = false;
  p.frame.dimension = 3;
  uint64_t tiles = 0, bucketed = 0;
  while (lines.next(key)) {
    if (key == "source") {
      PlanSource s;
      s.size = lines.count();
      s.modifiedNs = lines.integer();
      s.path = lines.rest();
      if (s.path.empty()) lines.fail("a source without its path");
      p.sources.push_back(s);
      continue;
    }
    if (key == "min-points") p.minPoints = static_cast<uint32_t>(lines.count());
    else if (key == "resolution") p.frame.voxelSize = lines.real();
    else if (key == "origin") for (double& o : p.frame.origin) o = lines.real();
    else if (key == "levels") p.frame.levels = static_cast<int>(lines.count());
    else if (key == "extent") {
      Extent e;
      for (uint32_t& v : e.lo) v = static_cast<uint32_t>(lines.count());
      for (uint32_t& v : e.hi) v = static_cast<uint32_t>(lines.count());
      p.frame.extent = e;
      extent = true;
    } else if (key == "flags") p.frame.sourceFlags = static_cast<uint32_t>(lines.count());
    else if (key == "tile-levels") p.tileLevels = static_cast<int>(lines.count());
    else if (key == "halo") p.halo = static_cast<uint32_t>(lines.count());
    else if (key == "tiles") tiles = lines.count();
    else if (key == "points") p.points = lines.count();
    else if (key == "bucket") {
      const uint64_t tile = lines.count(), bytes = lines.count();
      if (bytes == 0 || bytes % kBucketRecordBytes != 0 || !p.buckets.emplace(tile, bytes).second)
        lines.fail("a bucket line for tile " + std::to_string(tile) + " that no plan writes");
      bucketed += bytes / kBucketRecordBytes;
    } else lines.fail("unknown key " + key);
    lines.end();
  }
  if (p.sources.empty() || !extent || p.minPoints == 0 || p.frame.levels < 1 || p.frame.levels > 16 || bucketed != p.points)
    throw InputError(file + ": the plan lacks its sources, frame or counts: damaged; make it again");
  try {
    checkNodeList(p.frame);
    p.grid = tileGridOf(p.frame, p.tileLevels, p.halo);
  } catch (const InputError& e) {
    throw InputError(file + ": the plan's frame is not a world (" + e.what() + "): damaged; make it again");
  }
  if (p.grid.count != tiles || p.grid.k != p.tileLevels || (!p.buckets.empty() && p.buckets.rbegin()->first >= tiles))
    throw InputError(file + ": the plan's grid does not match its frame: damaged; make it again");
  return p;
}

}  // namespace eodmc
