// eodmc query's sphere rows (sphere_query.hpp): the spheres read or drawn, answered in timed
// batches by a map or an atlas, and written as CSV.
#include "sphere_query.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "command.hpp"
#include "number_text.hpp"
#include "output_file.hpp"
#include "query_input.hpp"

namespace eodmc::cli {

namespace {

// "A:B" or a single "A" (a fixed radius), 0 <= A <= B.
std::pair<double, double> parseRadiusRange(const std::string& text) {
  const size_t colon = text.find(':');
  const std::string bounds[2] = {text.substr(0, colon), colon == std::string::npos ? text : text.substr(colon + 1)};
  double v[2] = {0, 0};
  for (int i = 0; i < 2; ++i)
    if (const char* why = numberError(bounds[i], v[i]))
      throw std::runtime_error("--radius " + text + ": '" + bounds[i] + "' " + why);
  if (v[0] < 0 || v[1] < v[0]) throw std::runtime_error("--radius " + text + ": need 0 <= A <= B");
  return {v[0], v[1]};
}

// The thesis' random robot test: uniform points in the extent with uniform radii. Doubles come
// straight from the 53 high bits of mt19937_64 (a fully specified engine) so a seed gives the
// same spheres with every standard library, and an atlas the spheres of its single map (the
// same extent).
class RandomSpheres {
 public:
  template <class Target>
  RandomSpheres(const Target& map, uint64_t seed, std::pair<double, double> radius)
      : rng_(seed), d_(map.dimension()), radius_(radius) {
    double hi[3];
    map.extent(lo_, hi);
    for (int a = 0; a < d_; ++a) size_[a] = hi[a] - lo_[a];
  }

  Sphere next() {
    Sphere s;
    for (int a = 0; a < d_; ++a) s.p[a] = lo_[a] + size_[a] * unit();
    s.r = radius_.first + (radius_.second - radius_.first) * unit();
    return s;
  }

 private:
  double unit() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

  std::mt19937_64 rng_;
  int d_;
  std::pair<double, double> radius_;
  double lo_[3] = {0, 0, 0};
  double size_[3] = {0, 0, 0};
};

// Which columns follow the status: with `closest` the distance and, for a map, the obstacle
// node (closest()); with `closestPoint` also the nearest surface point; with `signedDistance`
// the distance column is the signed distance.
struct Columns {
  bool closest = false;
  bool nodes = false;
  bool closestPoint = false;
  bool signedDistance = false;
};

void writeHeader(std::string& text, int d, Columns c) {
  text += d == 2 ? "x,y,r,status" : "x,y,z,r,status";
  if (c.closest) text += c.nodes ? ",distance,obstacle,node_depth" : ",distance";
  if (c.closestPoint) text += d == 2 ? ",closest_x,closest_y" : ",closest_x,closest_y,closest_z";
  text += "\n";
}

std::string hitDistanceText(const eodm::Hit& hit, bool signedDistance) {
  return hit.status == eodm::Status::Outside ? "nan" : distanceText(signedDistance ? hit.signedDistance : hit.distance);
}

// The node as the thesis writes it: its locational code, root digit first. The root's code has
// no digits; it is written "0" as in .lin files ("0 0"), so the field is never empty.
std::string obstacleText(const eodm::Map& map, const eodm::Hit& hit) {
  if (!hit.found()) return "-";
  const std::string lc = map.locationalCode(hit.morton, hit.depth);
  return lc.empty() ? "0" : lc;
}

struct QuerySummary {
  uint64_t queries = 0, collisions = 0, outside = 0;
  double nanoseconds = 0;  // inside check() (and closest(), when asked for) only
  bool closest = false;
  std::optional<Sphere> firstHit;
};

// Answers spheres in batches: the calls of a batch are timed together, away from parsing and
// formatting, so the summary measures the runtime and not this tool. Each batch's rows go to
// `sink` once it is answered.
template <class Target>
class QueryRunner {
 public:
  QueryRunner(const Target& map, FILE* sink, bool firstHit, eodm::Metric metric, Columns columns)
      : map_(map), sink_(sink), firstHit_(firstHit), metric_(metric), columns_(columns) {
    summary_.closest = columns.closest;
    writeHeader(text_, map.dimension(), columns);
  }

  static constexpr size_t kBatch = 4096;

  // Returns false once --first-hit has found its sphere: nothing after it is answered.
  bool run(const Sphere* spheres, size_t n) {
    status_.resize(n);
    hits_.resize(n);
    size_t done = 0;
    bool stop = false;
    const Clock::time_point start = Clock::now();
    for (; done < n && !stop; ++done) {
      status_[done] = map_.check(spheres[done].p, spheres[done].r, metric_);
      if (columns_.closest) hits_[done] = map_.closest(spheres[done].p, metric_);
      stop = firstHit_ && status_[done] != eodm::Status::Free;
    }
    summary_.nanoseconds += std::chrono::duration<double, std::nano>(Clock::now() - start).count();
    for (size_t i = 0; i < done; ++i) record(spheres[i], status_[i], hits_[i]);
    flush();
    if (stop) summary_.firstHit = spheres[done - 1];
    return !stop;
  }

  void flush() {
    if (std::fwrite(text_.data(), 1, text_.size(), sink_) != text_.size())
      throw std::runtime_error(std::string("cannot write the rows: ") + std::strerror(errno));
    text_.clear();
  }

  const QuerySummary& summary() const { return summary_; }

 private:
  void record(const Sphere& s, eodm::Status status, const eodm::Hit& hit) {
    ++summary_.queries;
    if (status == eodm::Status::Collision) ++summary_.collisions;
    if (status == eodm::Status::Outside) ++summary_.outside;
    const int d = map_.dimension();
    for (int a = 0; a < d; ++a) text_ += shortest(s.p[a]) + ",";
    text_ += shortest(s.r) + ",";
    text_ += eodm::toString(status);
    if (columns_.closest) {
      text_ += "," + hitDistanceText(hit, columns_.signedDistance);
      if constexpr (std::is_same_v<Target, eodm::Map>)
        if (columns_.nodes) text_ += "," + obstacleText(map_, hit) + "," + std::to_string(hit.depth);
    }
    for (int a = 0; a < d && columns_.closestPoint; ++a) text_ += "," + (hit.found() ? shortest(hit.point[a]) : "-");
    text_ += "\n";
  }

  const Target& map_;
  FILE* sink_;
  bool firstHit_;
  eodm::Metric metric_;
  Columns columns_;
  std::string text_;  // rows not yet written
  std::vector<eodm::Status> status_;
  std::vector<eodm::Hit> hits_;
  QuerySummary summary_;
};

void printQuerySummary(const QuerySummary& s, const std::string& inputName, const std::string& tiles) {
  const double mean = s.queries ? s.nanoseconds / static_cast<double>(s.queries) : 0.0;
  std::fprintf(stderr, "%llu queries, %llu collisions, %llu outside; %s %.0f ns total, %.1f ns/query%s\n",
               static_cast<unsigned long long>(s.queries), static_cast<unsigned long long>(s.collisions),
               static_cast<unsigned long long>(s.outside), s.closest ? "check+closest" : "check", s.nanoseconds, mean,
               tiles.c_str());
  if (!s.firstHit) return;
  if (s.firstHit->line > 0)
    std::fprintf(stderr, "first hit: sphere %llu (%s:%ld)\n", static_cast<unsigned long long>(s.queries),
                 inputName.c_str(), s.firstHit->line);
  else
    std::fprintf(stderr, "first hit: sphere %llu\n", static_cast<unsigned long long>(s.queries));
}

template <class Target>
int runSpheres(const Target& map, const SphereQueryArgs& o) {
  constexpr bool kAtlas = std::is_same_v<Target, eodm::Atlas>;
  // Parse everything before touching the output: bad input gives no output at all.
  const bool random = o.random > 0;
  std::vector<Sphere> input;
  std::pair<double, double> radius{0, 0};
  if (random) radius = parseRadiusRange(o.radius);
  else input = readSphereFile(o.in, map.dimension());

  Output out(o.out);
  const Columns columns{o.closest || o.closestPoint || o.signedDistance, !kAtlas, o.closestPoint, o.signedDistance};
  // A map answers every query once open; an atlas may still fail to map a tile part way, so
  // where what is written reaches its reader at once its rows wait in an unnamed temporary file
  // (on disk, not in memory: --random may ask for any number) until every answer is found.
  std::unique_ptr<FILE, int (*)(FILE*)> held(nullptr, &std::fclose);
  if (kAtlas && out.direct()) {
    held.reset(std::tmpfile());
    if (!held) throw std::runtime_error(std::string("cannot make a temporary file for the rows: ") + std::strerror(errno));
  }
  QueryRunner<Target> runner(map, held ? held.get() : out.get(), o.firstHit, o.metric, columns);
  using Runner = QueryRunner<Target>;
  if (random) {
    RandomSpheres gen(map, o.seed, radius);
    std::vector<Sphere> batch;
    for (uint64_t left = o.random; left > 0;) {
      batch.clear();
      for (; batch.size() < Runner::kBatch && left > 0; --left) batch.push_back(gen.next());
      if (!runner.run(batch.data(), batch.size())) break;
    }
  } else {
    for (size_t i = 0; i < input.size(); i += Runner::kBatch)
      if (!runner.run(input.data() + i, std::min(Runner::kBatch, input.size() - i))) break;
  }
  runner.flush();
  if (held) {
    std::rewind(held.get());
    char chunk[1 << 16];
    for (size_t n; (n = std::fread(chunk, 1, sizeof chunk, held.get())) > 0;)
      if (std::fwrite(chunk, 1, n, out.get()) != n) break;  // commit() reports it
    if (std::ferror(held.get())) throw std::runtime_error(std::string("cannot read the rows back: ") + std::strerror(errno));
  }
  out.commit();
  std::string tiles;
  if constexpr (kAtlas)
    tiles = "; " + std::to_string(map.mappedTiles()) + " of " + std::to_string(map.tileCount()) + " tiles mapped";
  printQuerySummary(runner.summary(), o.in == "-" ? "<stdin>" : o.in, tiles);
  return 0;
}

}  // namespace

int runSphereQuery(const eodm::Map& map, const SphereQueryArgs& args) { return runSpheres(map, args); }
int runSphereQuery(const eodm::Atlas& atlas, const SphereQueryArgs& args) { return runSpheres(atlas, args); }

}  // namespace eodmc::cli
