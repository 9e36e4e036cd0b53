// The runtime in the browser: eodm::Map::view over the bytes the page copied into the module's
// memory, the queries the viewer asks, and eodm::robot's arm (its kinematics and sphere checks,
// without the URDF reader), as plain C functions the page calls through emscripten's exports
// (web/page/viewer.js). The runtime's and the robot's own sources are compiled unchanged
// (web/build.sh); this file only adapts their interface to numbers.
#include <emscripten/emscripten.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "eodm/picture.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"

namespace {

struct Loaded {
  void* bytes = nullptr;  // 64-byte aligned, owned
  std::unique_ptr<eodm::Map> map;
  ~Loaded() { std::free(bytes); }
};

std::unique_ptr<Loaded> loaded;   // the open map
std::unique_ptr<Loaded> pending;  // bytes being loaded: they replace `loaded` only once they open
std::string lastError;
std::string probeCode;  // the last probe's node, by its locational code
std::unique_ptr<eodm::robot::RobotModel> robot;  // from the bytes eodmc view serves (RobotModel::toBytes)
eodm::robot::RobotPose pose;

eodm::Metric metricOf(int m) { return m == 1 ? eodm::Metric::Euclidean : eodm::Metric::L1; }

}  // namespace

extern "C" {

// Room for a map of n bytes (0 when there is no memory for it); the page writes the file into
// it, then calls eodm_open. The open map stays until those bytes open.
EMSCRIPTEN_KEEPALIVE void* eodm_buffer(size_t n) {
  pending = std::make_unique<Loaded>();
  pending->bytes = std::aligned_alloc(64, (n + 63) / 64 * 64 + 64);
  return pending->bytes;
}

// 0 when the bytes are a map (validated as Map::open validates, `full` != 0: Verify::Full),
// which then replaces the open one; else -1 with the runtime's message in eodm_error(), and the
// open map is kept.
EMSCRIPTEN_KEEPALIVE int eodm_open(size_t n, int full) {
  try {
    if (!pending || !pending->bytes) throw eodm::Error("map: no memory for its bytes");
    eodm::OpenOptions options{full ? eodm::Verify::Full : eodm::Verify::Header, "map"};
    pending->map = std::make_unique<eodm::Map>(eodm::Map::view(pending->bytes, n, options));
    loaded = std::move(pending);
    return 0;
  } catch (const eodm::Error& e) {
    lastError = e.what();
    pending.reset();
    return -1;
  }
}

EMSCRIPTEN_KEEPALIVE const char* eodm_error() { return lastError.c_str(); }

EMSCRIPTEN_KEEPALIVE int eodm_dimension() { return loaded->map->dimension(); }
EMSCRIPTEN_KEEPALIVE int eodm_levels() { return loaded->map->levels(); }
EMSCRIPTEN_KEEPALIVE double eodm_voxel_size() { return loaded->map->voxelSize(); }
EMSCRIPTEN_KEEPALIVE double eodm_origin(int axis) { return loaded->map->origin()[axis]; }
EMSCRIPTEN_KEEPALIVE double eodm_extent(int axis, int high) {
  double lo[3], hi[3];
  loaded->map->extent(lo, hi);
  return high ? hi[axis] : lo[axis];
}
// 1 when the picture's top row is the map's lowest y (format::pictureRowsDown, as eodmc render).
EMSCRIPTEN_KEEPALIVE int eodm_rows_down() { return eodm::format::pictureRowsDown(loaded->map->header()) ? 1 : 0; }
EMSCRIPTEN_KEEPALIVE double eodm_leaf_count() { return static_cast<double>(loaded->map->leafCount()); }
EMSCRIPTEN_KEEPALIVE double eodm_node_count() { return static_cast<double>(loaded->map->nodeCount()); }
EMSCRIPTEN_KEEPALIVE double eodm_byte_size() { return static_cast<double>(loaded->map->byteSize()); }

// Batches over n points of dimension() coordinates: the page's drawing and its timing.
EMSCRIPTEN_KEEPALIVE void eodm_distance_batch(const double* points, int n, double* out, int metric) {
  loaded->map->distance(points, static_cast<size_t>(n), out, metricOf(metric));
}
// The signed distance (docs/math.md §10): negative inside obstacles.
EMSCRIPTEN_KEEPALIVE void eodm_signed_distance_batch(const double* points, int n, double* out, int metric) {
  loaded->map->signedDistance(points, static_cast<size_t>(n), out, metricOf(metric));
}
// A sphere of `radius` swept from a to b (docs/math.md §11): status (0 free, 1 collision, 2
// outside), and in *t the first contact, or where the segment leaves the map (NaN when free).
EMSCRIPTEN_KEEPALIVE int eodm_first_contact(const double* a, const double* b, double radius, int metric, double* t) {
  const eodm::Motion m = loaded->map->firstContact(a, b, radius, metricOf(metric));
  *t = m.t;
  return static_cast<int>(m.status);
}
EMSCRIPTEN_KEEPALIVE void eodm_check_batch(const double* points, const double* radii, int n, uint8_t* out, int metric) {
  static_assert(sizeof(eodm::Status) == 1);
  loaded->map->check(points, radii, static_cast<size_t>(n), reinterpret_cast<eodm::Status*>(out), metricOf(metric));
}
// The stored node holding each point (as a double: indices stay below 2^53), -1 outside.
EMSCRIPTEN_KEEPALIVE void eodm_node_batch(const double* points, int n, double* out) {
  const int d = loaded->map->dimension();
  for (int i = 0; i < n; ++i) {
    const uint64_t node = loaded->map->nodeAt(points + d * i);
    out[i] = node == eodm::Map::kNoNode ? -1.0 : static_cast<double>(node);
  }
}

// The obstacle boxes, for the 3D view: their count, and each box's world corners (lo[d], hi[d])
// into out, read from the Boxes section the open map validated (format.hpp).
EMSCRIPTEN_KEEPALIVE int eodm_box_count() { return static_cast<int>(loaded->map->header().boxCount); }
EMSCRIPTEN_KEEPALIVE void eodm_boxes(double* out) {
  const eodm::Map& m = *loaded->map;
  const eodm::format::Header& h = m.header();
  const int d = m.dimension();
  const eodm::format::SectionEntry& s = h.sections[static_cast<uint32_t>(eodm::format::SectionId::Boxes) - 1];
  const int32_t* boxes = reinterpret_cast<const int32_t*>(static_cast<const char*>(m.data()) + s.offset);
  for (uint64_t i = 0; i < h.boxCount; ++i)
    for (int k = 0; k < 2 * d; ++k) out[2 * d * i + k] = m.origin()[k % d] + boxes[2 * d * i + k] * m.voxelSize();
}

// The sphere of the panel: status (0 free, 1 collision, 2 outside), then closest() into out:
// distance, depth, the nearest point (3 values), the node's world box (lo[3], hi[3]); the
// node's locational code then in eodm_probe_code().
EMSCRIPTEN_KEEPALIVE int eodm_probe(const double* centre, double radius, int metric, double* out) {
  const eodm::Map& m = *loaded->map;
  const eodm::Status s = m.check(centre, radius, metricOf(metric));
  const eodm::Hit h = m.closest(centre, metricOf(metric));
  out[0] = h.distance;
  out[1] = h.depth;
  for (int a = 0; a < 3; ++a) out[2 + a] = h.point[a];
  probeCode = h.found() ? m.locationalCode(h.morton, h.depth) : "";
  if (h.found()) {
    // The node's voxel box from its Morton code and depth.
    const int d = m.dimension();
    uint32_t base[3] = {0, 0, 0};
    if (d == 2) eodm::morton::decode<2>(h.morton, base);
    else eodm::morton::decode<3>(h.morton, base);
    const double size = static_cast<double>(uint64_t{1} << (m.levels() - h.depth));
    for (int a = 0; a < 3; ++a) {
      const double lo = a < d ? m.origin()[a] + base[a] * m.voxelSize() : 0;
      out[5 + a] = lo;
      out[8 + a] = a < d ? lo + size * m.voxelSize() : 0;
    }
  }
  return static_cast<int>(s);
}

// The thesis' name of the last probe's node ("" when it found none).
EMSCRIPTEN_KEEPALIVE const char* eodm_probe_code() { return probeCode.c_str(); }

// The robot arm: a model from RobotModel::toBytes (0, or -1 with the message in eodm_error()).
EMSCRIPTEN_KEEPALIVE int eodm_robot_load(const char* bytes, size_t n) {
  try {
    robot = std::make_unique<eodm::robot::RobotModel>(eodm::robot::RobotModel::fromBytes(std::string(bytes, n)));
    return 0;
  } catch (const std::exception& e) {
    lastError = e.what();
    robot.reset();
    return -1;
  }
}
EMSCRIPTEN_KEEPALIVE int eodm_robot_dof() { return static_cast<int>(robot->dof()); }
EMSCRIPTEN_KEEPALIVE int eodm_robot_sphere_count() { return static_cast<int>(robot->sphereCount()); }
EMSCRIPTEN_KEEPALIVE double eodm_robot_limit(int joint, int high) {
  return high ? robot->joints()[joint].upper : robot->joints()[joint].lower;
}
EMSCRIPTEN_KEEPALIVE const char* eodm_robot_joint_name(int joint) { return robot->joints()[joint].name.c_str(); }
EMSCRIPTEN_KEEPALIVE const char* eodm_robot_sphere_link(int sphere) { return robot->spheres()[sphere].link.c_str(); }

// Poses the arm at q, its base at `base` (x, y, z in map units, then roll, pitch, yaw in radians,
// as eodmc view --base gives it) and scaled by unitsPerMetre, and
// checks every sphere exactly (eodm::robot::checkSpheres, Euclidean): x, y, z, r and the
// distance per sphere into out (5 values each), the status (0 free, 1 collision, 2 outside) into
// codes. Returns the first sphere that is not free, -1 when all are, or -2 on an error (the
// message in eodm_error()).
EMSCRIPTEN_KEEPALIVE int eodm_robot_check(const double* q, const double* base, double unitsPerMetre, double* out,
                                          uint8_t* codes) try {
  eodm::robot::RobotPlacement placement;
  placement.base = eodm::robot::baseFromXyzRpy(base);
  placement.unitsPerMetre = unitsPerMetre;
  robot->pose(q, placement, pose);
  std::vector<eodm::robot::SphereCheck> checks(pose.size());
  eodm::robot::checkSpheres(*loaded->map, pose, checks.data(), eodm::robot::SphereRule::Exact);
  int first = -1;
  for (size_t i = 0; i < pose.size(); ++i) {
    for (int a = 0; a < 3; ++a) out[5 * i + a] = pose.centres[i][a];
    out[5 * i + 3] = pose.radii[i];
    out[5 * i + 4] = checks[i].distance;
    const eodm::robot::SphereStatus st = checks[i].status;
    codes[i] = st == eodm::robot::SphereStatus::Free ? 0 : st == eodm::robot::SphereStatus::Outside ? 2 : 1;
    if (first < 0 && st != eodm::robot::SphereStatus::Free) first = static_cast<int>(i);
  }
  return first;
} catch (const std::exception& e) {  // a 2D map, say: the arm needs a 3D one
  lastError = e.what();
  return -2;
}

}  // extern "C"
