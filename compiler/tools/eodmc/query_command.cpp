// eodmc query: exact distance and sphere-collision queries against a .eodm map or an atlas
// directory, as CSV: spheres (sphere_query.cpp), swept spheres (here) and a robot's spheres
// (robot_query.cpp).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"
#include "number_text.hpp"
#include "output_file.hpp"
#include "query_input.hpp"
#include "robot_query.hpp"
#include "sphere_query.hpp"

namespace eodmc::cli {

namespace {

// The options of eodmc query: the spheres' (sphere_query.hpp), a segment file's and a robot's.
struct QueryArgs {
  std::string map;
  std::string metric = "l1";
  SphereQueryArgs spheres;  // --in or --random, --out, --first-hit and the column flags
  std::string segments;     // --segments: a file of swept spheres
  RobotQueryArgs robot;     // --robot and its options (robot_query.hpp)

  eodm::Metric metricValue() const { return metric == "euclidean" ? eodm::Metric::Euclidean : eodm::Metric::L1; }
};

// --segments: one row per swept sphere, its status and first contact (docs/math.md §11), from a
// map or an atlas (eodm::Atlas has the same motion call).
template <class Target>
int runSegmentQuery(const Target& map, const QueryArgs& o, eodm::Metric metric) {
  const int d = map.dimension();
  const std::vector<Segment> segments = readSegmentFile(o.segments, d);
  Output out(o.spheres.out);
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

// A map or an atlas directory (whose answers are the single map's): the segments, the robot's
// spheres or the spheres the options ask for.
template <class Target>
int answer(const Target& target, const QueryArgs& o) {
  if (!o.segments.empty()) return runSegmentQuery(target, o, o.metricValue());
  if (!o.robot.urdf.empty()) {
#ifdef EODMC_WITH_ROBOT
    return runRobotQuery(target, o.map, o.robot, o.spheres.out, o.spheres.firstHit);
#else
    throw std::runtime_error("--robot: this eodmc was built without eodm::robot (urdfdom or Eigen was not found)");
#endif
  }
  SphereQueryArgs spheres = o.spheres;
  spheres.metric = o.metricValue();
  return runSphereQuery(target, spheres);
}

int runQuery(const QueryArgs& o) {
  if (isAtlasDirectory(o.map)) return answer(eodm::Atlas::open(o.map), o);
  return answer(eodm::Map::open(o.map), o);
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
    addInputFile(cmd, "map", o.map, ".eodm file, or an atlas directory", FileKind::MapOrAtlas)->required();
    CLI::Option_group* source = cmd.add_option_group("source", "where the spheres come from (exactly one)");
    addInputFile(*source, "--in", o.spheres.in,
                 "file of spheres, one 'x y r' (2D) or 'x y z r' (3D) per line, blanks or commas between; '-' for stdin",
                 FileKind::File);
    CLI::Option* random = source->add_option("--random", o.spheres.random, "N uniform random spheres in the map's extent")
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
    CLI::Option* radius = cmd.add_option("--radius", o.spheres.radius, "with --random: radius range A:B (or a fixed A)");
    cmd.add_option("--seed", o.spheres.seed, "with --random: random seed, >= 0")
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
    addOutputFile(cmd, "--out", o.spheres.out, "CSV output file, '-' for stdout")->capture_default_str();
    cmd.add_option("--metric", o.metric,
                   "l1 (the thesis' diamond spheres) or euclidean (round spheres): the metric of the check and of the "
                   "distance column")
        ->check(CLI::IsMember({"l1", "euclidean"}))
        ->capture_default_str();
    CLI::Option* closest = cmd.add_flag("--closest", o.spheres.closest,
                 "add the distance, and an obstacle node at that distance (closest()), to each row; without it each "
                 "row is check() alone");
    CLI::Option* closestPoint = cmd.add_flag("--closest-point", o.spheres.closestPoint,
                 "add the --closest columns and the nearest obstacle point's coordinates (closest_x, closest_y[, "
                 "closest_z]) to each row");
    cmd.add_flag("--signed", o.spheres.signedDistance,
                 "the --closest columns with the signed distance: negative inside obstacles (minus the distance to "
                 "free space), and the nearest surface point")
        ->excludes(segments);
    CLI::Option* firstHit = cmd.add_flag("--first-hit", o.spheres.firstHit,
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
