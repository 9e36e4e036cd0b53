// eodmc query --robot (robot_query.hpp).
#include "robot_query.hpp"

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "command.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"
#include "number_text.hpp"
#include "output_file.hpp"

namespace eodmc::cli {

namespace {

namespace robot = eodm::robot;

// "a,b,c" as finite numbers; errors name the option and its text.
std::vector<double> parseNumberList(const char* option, const std::string& text) {
  std::vector<double> values;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    const std::string field = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::string where = std::string(option) + " " + text + ": ";
    if (field.empty()) throw std::runtime_error(where + "empty field (misplaced comma)");
    double v = 0;
    if (const char* why = numberError(field, v)) throw std::runtime_error(where + "'" + field + "' " + why);
    values.push_back(v);
    if (comma == std::string::npos) return values;
    start = comma + 1;
  }
}

// x,y,z[,roll,pitch,yaw]: the URDF's convention, R = Rz(yaw) Ry(pitch) Rx(roll).
robot::RobotPlacement parsePlacement(const RobotQueryArgs& args) {
  robot::RobotPlacement placement;
  double s = 0;
  if (const char* why = numberError(args.unitsPerMetre, s))
    throw std::runtime_error("--units-per-metre '" + args.unitsPerMetre + "' " + why);
  if (!(s > 0)) throw std::runtime_error("--units-per-metre " + args.unitsPerMetre + ": must be positive");
  placement.unitsPerMetre = s;
  if (args.base.empty()) return placement;
  const std::vector<double> v = parseNumberList("--base", args.base);
  if (v.size() != 3 && v.size() != 6)
    throw std::runtime_error("--base " + args.base + ": expected x,y,z or x,y,z,roll,pitch,yaw, got " +
                             std::to_string(v.size()) + " numbers");
  double xyzRpy[6] = {v[0], v[1], v[2], 0, 0, 0};
  for (size_t i = 3; i < v.size(); ++i) xyzRpy[i] = v[i];
  placement.base = robot::baseFromXyzRpy(xyzRpy);
  return placement;
}

std::vector<double> parseJoints(const robot::RobotModel& model, const RobotQueryArgs& args) {
  const std::vector<double> q = parseNumberList("--joints", args.joints);
  if (q.size() != model.dof()) {
    std::string names;
    for (const std::string& n : model.jointNames()) names += (names.empty() ? "" : ", ") + n;
    throw std::runtime_error(args.urdf + ": robot '" + model.name() + "' has " + std::to_string(model.dof()) +
                             " joints (" + names + "), --joints gives " + std::to_string(q.size()) + " values");
  }
  return q;
}

struct RobotSummary {
  size_t spheres = 0;
  size_t count[4] = {0, 0, 0, 0};  // by SphereStatus
  double nanoseconds = 0;           // inside the sphere checks only
  bool stopped = false;             // --first-hit found its sphere
};

void writeRow(FILE* out, const robot::Sphere& s, const Eigen::Vector3d& c, double r, const robot::SphereCheck& check) {
  const std::string row = s.link + "," + std::to_string(s.indexInLink) + "," + shortest(c.x()) + "," + shortest(c.y()) +
                          "," + shortest(c.z()) + "," + shortest(r) + "," + distanceText(check.distance) + "," +
                          robot::toString(check.status) + "\n";
  std::fwrite(row.data(), 1, row.size(), out);
}

void printSummary(const RobotSummary& s, const robot::RobotModel& model) {
  const size_t notFree = s.spheres - s.count[static_cast<int>(robot::SphereStatus::Free)];
  std::fprintf(stderr, "%zu spheres, %zu free, %zu near, %zu collision, %zu outside; robot %s; distance %.0f ns total, %.1f ns/sphere\n",
               s.spheres, s.count[0], s.count[1], s.count[2], s.count[3],
               notFree ? "collides (not every sphere is free)" : "free",
               s.nanoseconds, s.spheres ? s.nanoseconds / static_cast<double>(s.spheres) : 0.0);
  if (s.stopped) {
    const robot::Sphere& hit = model.spheres()[s.spheres - 1];
    std::fprintf(stderr, "first hit: sphere %zu (%s #%d)\n", s.spheres, hit.link.c_str(), hit.indexInLink);
  }
}

}  // namespace

namespace {

// One run over a Map or an Atlas: both answer checkSphere exactly.
template <class World>
int robotQuery(const World& map, const std::string& mapName, const RobotQueryArgs& args, const std::string& outPath,
               bool firstHit) {
  if (map.dimension() != 3)
    throw std::runtime_error(mapName + ": --robot needs a 3D map; this one is " + std::to_string(map.dimension()) + "D");
  const robot::RobotModel model = robot::RobotModel::load(args.urdf);
  const std::vector<double> q = parseJoints(model, args);
  const robot::RobotPlacement placement = parsePlacement(args);
  robot::RobotPose pose;
  model.pose(q.data(), placement, pose);

  // Answer first, timing the checks alone, then write.
  std::vector<robot::SphereCheck> checks(pose.size());
  RobotSummary summary;
  const Clock::time_point start = Clock::now();
  for (; summary.spheres < pose.size() && !summary.stopped; ++summary.spheres) {
    const size_t i = summary.spheres;
    checks[i] = robot::checkSphere(map, pose.centres[i].data(), pose.radii[i],
                                   args.conservative ? robot::SphereRule::Conservative : robot::SphereRule::Exact);
    summary.stopped = firstHit && checks[i].status != robot::SphereStatus::Free;
  }
  summary.nanoseconds = std::chrono::duration<double, std::nano>(Clock::now() - start).count();

  Output out(outPath);
  std::fputs("link,index,x,y,z,r,distance,status\n", out.get());
  for (size_t i = 0; i < summary.spheres; ++i) {
    ++summary.count[static_cast<int>(checks[i].status)];
    writeRow(out.get(), model.spheres()[i], pose.centres[i], pose.radii[i], checks[i]);
  }
  out.commit();
  printSummary(summary, model);
  return 0;
}

}  // namespace

int runRobotQuery(const eodm::Map& map, const std::string& mapName, const RobotQueryArgs& args,
                  const std::string& outPath, bool firstHit) {
  return robotQuery(map, mapName, args, outPath, firstHit);
}

int runRobotQuery(const eodm::Atlas& atlas, const std::string& atlasName, const RobotQueryArgs& args,
                  const std::string& outPath, bool firstHit) {
  return robotQuery(atlas, atlasName, args, outPath, firstHit);
}

}  // namespace eodmc::cli
