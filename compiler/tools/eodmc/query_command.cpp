// eodmc query: exact distance and sphere-collision queries against a .eodm map (or an atlas
// directory, answered by atlas_read_runs.cpp), as CSV.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "atlas_runs.hpp"
#include "eodm/atlas.hpp"
#include "command.hpp"
#include "eodm/eodm.hpp"
#include "eodmc/node_list.hpp"
#include "number_text.hpp"
#include "output_file.hpp"
#include "query_input.hpp"
#include "robot_query.hpp"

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

// The thesis' random robot test: uniform points in the map's extent with uniform radii. Doubles
// come straight from the 53 high bits of mt19937_64 (a fully specified engine) so a seed gives
// the same spheres with every standard library.
class RandomSpheres {
 public:
  RandomSpheres(const eodm::Map& map, uint64_t seed, std::pair<double, double> radius)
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

// ---------------------------------------------------------------------------------------------
// eodmc query: output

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

// Which columns follow the status: with `closest` the distance and the obstacle node (closest()),
// with `closestPoint` also the nearest surface point; with `signedDistance` the distance column
// is the signed distance.
struct Columns {
  bool closest = false;
  bool closestPoint = false;
  bool signedDistance = false;
};

void writeHeader(FILE* out, int d, Columns c) {
  std::fputs(d == 2 ? "x,y,r,status" : "x,y,z,r,status", out);
  if (c.closest) std::fputs(",distance,obstacle,node_depth", out);
  if (c.closestPoint) std::fputs(d == 2 ? ",closest_x,closest_y" : ",closest_x,closest_y,closest_z", out);
  std::fputs("\n", out);
}

void writeRow(FILE* out, const eodm::Map& map, const Sphere& s, eodm::Status status, const eodm::Hit& hit, Columns c) {
  std::string row;
  for (int a = 0; a < map.dimension(); ++a) row += shortest(s.p[a]) + ",";
  row += shortest(s.r) + ",";
  row += eodm::toString(status);
  if (c.closest) row += "," + hitDistanceText(hit, c.signedDistance) + "," + obstacleText(map, hit) + "," + std::to_string(hit.depth);
  for (int a = 0; a < map.dimension() && c.closestPoint; ++a) row += "," + (hit.found() ? shortest(hit.point[a]) : "-");
  row += "\n";
  std::fwrite(row.data(), 1, row.size(), out);
}

// ---------------------------------------------------------------------------------------------
// eodmc query: running

struct QueryArgs {
  std::string map;
  std::string in;
  std::string out = "-";
  uint64_t random = 0;
  uint64_t seed = 1;
  std::string radius;
  bool firstHit = false;
  std::string metric = "l1";
  bool closest = false;
  bool closestPoint = false;
  bool signedDistance = false;
  std::string segments;  // --segments: a file of swept spheres
  RobotQueryArgs robot;  // --robot and its options (robot_query.hpp)
};

struct QuerySummary {
  uint64_t queries = 0, collisions = 0, outside = 0;
  double nanoseconds = 0;  // inside check() (and closest(), when asked for) only
  bool closest = false;
  std::optional<Sphere> firstHit;
};

// Answers spheres in batches: the map calls of a batch are timed together, away from parsing
// and formatting, so the summary measures the runtime and not this tool.
class QueryRunner {
 public:
  QueryRunner(const eodm::Map& map, FILE* out, bool firstHit, eodm::Metric metric, Columns columns)
      : map_(map), out_(out), firstHit_(firstHit), metric_(metric), columns_(columns) {
    summary_.closest = columns.closest;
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
    if (stop) summary_.firstHit = spheres[done - 1];
    return !stop;
  }

  const QuerySummary& summary() const { return summary_; }

 private:
  void record(const Sphere& s, eodm::Status status, const eodm::Hit& hit) {
    ++summary_.queries;
    if (status == eodm::Status::Collision) ++summary_.collisions;
    if (status == eodm::Status::Outside) ++summary_.outside;
    writeRow(out_, map_, s, status, hit, columns_);
  }

  const eodm::Map& map_;
  FILE* out_;
  bool firstHit_;
  eodm::Metric metric_;
  Columns columns_;
  std::vector<eodm::Status> status_;
  std::vector<eodm::Hit> hits_;
  QuerySummary summary_;
};

void printQuerySummary(const QuerySummary& s, const std::string& inputName) {
  const double mean = s.queries ? s.nanoseconds / static_cast<double>(s.queries) : 0.0;
  std::fprintf(stderr, "%llu queries, %llu collisions, %llu outside; %s %.0f ns total, %.1f ns/query\n",
               static_cast<unsigned long long>(s.queries), static_cast<unsigned long long>(s.collisions),
               static_cast<unsigned long long>(s.outside), s.closest ? "check+closest" : "check", s.nanoseconds, mean);
  if (!s.firstHit) return;
  if (s.firstHit->line > 0)
    std::fprintf(stderr, "first hit: sphere %llu (%s:%ld)\n", static_cast<unsigned long long>(s.queries),
                 inputName.c_str(), s.firstHit->line);
  else
    std::fprintf(stderr, "first hit: sphere %llu\n", static_cast<unsigned long long>(s.queries));
}

void answerFile(QueryRunner& runner, const std::vector<Sphere>& spheres) {
  for (size_t i = 0; i < spheres.size(); i += QueryRunner::kBatch)
    if (!runner.run(spheres.data() + i, std::min(QueryRunner::kBatch, spheres.size() - i))) return;
}

void answerRandom(QueryRunner& runner, RandomSpheres& gen, uint64_t count) {
  std::vector<Sphere> batch;
  while (count > 0) {
    batch.clear();
    for (; batch.size() < QueryRunner::kBatch && count > 0; --count) batch.push_back(gen.next());
    if (!runner.run(batch.data(), batch.size())) return;
  }
}

// --segments: one row per swept sphere, its status and first contact (docs/math.md §11), from a
// map or an atlas (eodm::Atlas has the same motion call).
template <class Target>
int runSegmentQuery(const Target& map, const QueryArgs& o, eodm::Metric metric) {
  const int d = map.dimension();
  const std::vector<Segment> segments = readSegmentFile(o.segments, d);
  Output out(o.out);
  std::fputs(d == 2 ? "x0,y0,x1,y1,r,status,t\n" : "x0,y0,z0,x1,y1,z1,r,status,t\n", out.get());
  std::vector<eodm::Motion> motions(segments.size());
  const Clock::time_point start = Clock::now();
  for (size_t i = 0; i < segments.size(); ++i)
    motions[i] = map.firstContact(segments[i].from, segments[i].to, segments[i].r, metric);
  const double nanoseconds = std::chrono::duration<double, std::nano>(Clock::now() - start).count();
  uint64_t collisions = 0, outside = 0;
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    const eodm::Motion& m = motions[i];
    collisions += m.status == eodm::Status::Collision;
    outside += m.status == eodm::Status::Outside;
    std::string row;
    for (const double* end : {s.from, s.to})
      for (int a = 0; a < d; ++a) row += shortest(end[a]) + ",";
    row += shortest(s.r) + "," + eodm::toString(m.status) + ",";
    if (m.status != eodm::Status::Free) row += distanceText(m.t);
    row += "\n";
    std::fwrite(row.data(), 1, row.size(), out.get());
  }
  out.commit();
  std::fprintf(stderr, "%zu segments, %llu collisions, %llu outside; first_contact %.0f ns total, %.1f ns/segment\n",
               segments.size(), static_cast<unsigned long long>(collisions), static_cast<unsigned long long>(outside),
               nanoseconds, segments.empty() ? 0.0 : nanoseconds / static_cast<double>(segments.size()));
  return 0;
}

// An atlas directory: the spheres of --in answered by eodm::Atlas, the CSV of a map's.
int runAtlasDirectoryQuery(const QueryArgs& o) {
  if (!o.robot.urdf.empty()) {
#ifdef EODMC_WITH_ROBOT
    return runRobotQuery(eodm::Atlas::open(o.map), o.map, o.robot, o.out, o.firstHit);
#else
    throw std::runtime_error("--robot: this eodmc was built without eodm::robot (urdfdom or Eigen was not found)");
#endif
  }
  const char* unsupported = o.random ? "--random" : o.closestPoint ? "--closest-point" : o.firstHit ? "--first-hit" : nullptr;
  if (unsupported)
    throw std::runtime_error(o.map + ": an atlas directory answers --in [--closest|--signed] [--metric], --segments or "
                             "--robot; " + std::string(unsupported) + " needs a .eodm map");
  if (!o.segments.empty())
    return runSegmentQuery(eodm::Atlas::open(o.map), o, o.metric == "euclidean" ? eodm::Metric::Euclidean : eodm::Metric::L1);
  AtlasQueryArgs args;
  args.dir = o.map, args.in = o.in, args.out = o.out, args.metric = o.metric;
  args.closest = o.closest || o.signedDistance;
  args.signedDistance = o.signedDistance;
  return runAtlasQuery(args);
}

int runQuery(const QueryArgs& o) {
  if (isAtlasDirectory(o.map)) return runAtlasDirectoryQuery(o);
  const eodm::Map map = eodm::Map::open(o.map);
  if (!o.segments.empty())
    return runSegmentQuery(map, o, o.metric == "euclidean" ? eodm::Metric::Euclidean : eodm::Metric::L1);
  if (!o.robot.urdf.empty()) {
#ifdef EODMC_WITH_ROBOT
    return runRobotQuery(map, o.map, o.robot, o.out, o.firstHit);
#else
    throw std::runtime_error("--robot: this eodmc was built without eodm::robot (urdfdom or Eigen was not found)");
#endif
  }
  const bool random = o.random > 0;
  // Parse everything before touching the output: bad input gives no output at all.
  std::vector<Sphere> input;
  std::pair<double, double> radius{0, 0};
  if (random) radius = parseRadiusRange(o.radius);
  else input = readSphereFile(o.in, map.dimension());

  Output out(o.out);
  const Columns columns{o.closest || o.closestPoint || o.signedDistance, o.closestPoint, o.signedDistance};
  writeHeader(out.get(), map.dimension(), columns);
  const eodm::Metric metric = o.metric == "euclidean" ? eodm::Metric::Euclidean : eodm::Metric::L1;
  QueryRunner runner(map, out.get(), o.firstHit, metric, columns);
  if (random) {
    RandomSpheres gen(map, o.seed, radius);
    answerRandom(runner, gen, o.random);
  } else {
    answerFile(runner, input);
  }
  out.commit();
  printQuerySummary(runner.summary(), o.in == "-" ? "<stdin>" : o.in);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// eodmc query: command line

const CLI::Validator kNoMinusSign(
    [](std::string& text) { return text.rfind('-', 0) == 0 ? "must be 0 or more, not " + text : std::string(); },
    "0 or more");

class QueryCommand : public Command {
 public:
  void addOptions(CLI::App& cmd) override {
    QueryArgs& o = args_;
    addInputFile(cmd, "map", o.map, ".eodm file, or an atlas directory (with --in)", FileKind::MapOrAtlas)->required();
    CLI::Option_group* source = cmd.add_option_group("source", "where the spheres come from (exactly one)");
    addInputFile(*source, "--in", o.in,
                 "file of spheres, one 'x y r' (2D) or 'x y z r' (3D) per line, blanks or commas between; '-' for stdin",
                 FileKind::File);
    CLI::Option* random = source->add_option("--random", o.random, "N uniform random spheres in the map's extent")
                              ->check(CLI::PositiveNumber);
    CLI::Option* robot =
        addInputFile(*source, "--robot", o.robot.urdf,
                     "URDF with sphere collision geometry: its spheres at --joints, each free, near, collision or "
                     "outside (docs/robot.md)",
                     FileKind::File);
    CLI::Option* segments =
        addInputFile(*source, "--segments", o.segments,
                     "file of swept spheres, one 'x0 y0 x1 y1 r' (2D) or 'x0 y0 z0 x1 y1 z1 r' (3D) per line; each "
                     "row gets its status (free, collision or outside) and t, the first contact (docs/math.md §11)",
                     FileKind::File);
    source->require_option(1);
    CLI::Option* radius = cmd.add_option("--radius", o.radius, "with --random: radius range A:B (or a fixed A)");
    cmd.add_option("--seed", o.seed, "with --random: random seed, >= 0")
        ->check(kNoMinusSign)  // the unsigned parse would wrap -1 around to 2^64 - 1
        ->capture_default_str()
        ->needs(random);
    random->needs(radius);
    radius->needs(random);
    CLI::Option* joints = cmd.add_option("--joints", o.robot.joints,
                                         "with --robot, required: joint values q1,...,qn in the URDF's joint order "
                                         "(radians; metres for prismatic joints)");
    robot->needs(joints);
    joints->needs(robot);
    cmd.add_option("--base", o.robot.base,
                   "with --robot: the robot's base in the map, x,y,z[,roll,pitch,yaw] (map units, radians; default "
                   "the origin, unrotated)")
        ->needs(robot);
    cmd.add_flag("--conservative", o.robot.conservative,
                  "with --robot: classify spheres by the sqrt(3) rule on L1 distances (free, near, collision) "
                  "instead of the exact Euclidean check")
        ->needs(robot);
    cmd.add_option("--units-per-metre", o.robot.unitsPerMetre,
                   "with --robot: map units per URDF metre (1 for maps in metres, 50 for 2 cm voxels)")
        ->capture_default_str()
        ->needs(robot);
    addOutputFile(cmd, "--out", o.out, "CSV output file, '-' for stdout")->capture_default_str();
    cmd.add_option("--metric", o.metric,
                   "l1 (the thesis' diamond spheres) or euclidean (round spheres): the metric of the check and of the "
                   "distance column")
        ->check(CLI::IsMember({"l1", "euclidean"}))
        ->capture_default_str();
    CLI::Option* closest = cmd.add_flag("--closest", o.closest,
                 "add the distance, and an obstacle node at that distance (closest()), to each row; without it each "
                 "row is check() alone");
    CLI::Option* closestPoint = cmd.add_flag("--closest-point", o.closestPoint,
                 "add the --closest columns and the nearest obstacle point's coordinates (closest_x, closest_y[, "
                 "closest_z]) to each row");
    cmd.add_flag("--signed", o.signedDistance,
                 "the --closest columns with the signed distance: negative inside obstacles (minus the distance to "
                 "free space), and the nearest surface point")
        ->excludes(segments);
    CLI::Option* firstHit = cmd.add_flag("--first-hit", o.firstHit,
                 "the spheres are one robot: stop after the first one that is not free (collision or outside; with --robot, "
                 "near too)");
    // A segment's row is its status and first contact: the sphere columns do not apply.
    for (CLI::Option* sphereOnly : {closest, closestPoint, firstHit}) sphereOnly->excludes(segments);
  }

  int run() override { return runQuery(args_); }

 private:
  QueryArgs args_;
};

const Registration kQuery{"query", "Answer distance and sphere-collision queries, as CSV",
                          [] { return std::make_unique<QueryCommand>(); }};

}  // namespace

}  // namespace eodmc::cli
