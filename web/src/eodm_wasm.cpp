// The runtime in the browser: eodm::Map::view over the bytes the page copied into the module's
// memory, or eodm::Atlas over the manifest and the tiles the page writes into the module's file
// system (emscripten's in-memory one) when a query first needs them, the queries the viewer asks,
// and eodm::robot's arm (its kinematics and sphere checks, without the URDF reader), as plain C
// functions the page calls through emscripten's exports (web/page/viewer.js). The runtime's and
// the robot's own sources are compiled unchanged (web/build.sh); this file only adapts their
// interface to numbers.
//
// Every call that may touch an atlas's tiles answers kMissingTile when a tile it needs has no file
// yet (eodm::TileMissing): the page fetches that tile's file (eodm_missing_tile, eodm_tile_file),
// writes it and calls again (docs/viewer.md, "An atlas").
#include <emscripten/emscripten.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "eodm/atlas.hpp"
#include "eodm/atlas_format.hpp"
#include "eodm/eodm.hpp"
#include "eodm/format.hpp"
#include "eodm/morton.hpp"
#include "eodm/picture.hpp"
#include "eodm/robot/robot_model.hpp"
#include "eodm/robot/sphere_check.hpp"

namespace {

// What the page has open: a map over bytes it copied in, or an atlas.
struct Loaded {
  void* bytes = nullptr;  // a map's bytes: 64-byte aligned, owned
  std::unique_ptr<eodm::Map> map;
  std::unique_ptr<eodm::Atlas> atlas;
  ~Loaded() { std::free(bytes); }
};

std::unique_ptr<Loaded> loaded;   // the open map or atlas
std::unique_ptr<Loaded> pending;  // one being loaded: it replaces `loaded` only once it opens
std::string lastError;
std::string probeCode;  // the last probe's node, by its locational code
std::string tileFile;   // the last eodm_tile_file's answer
size_t missingTile = 0;  // the tile the last kMissingTile answer needs
std::unique_ptr<eodm::robot::RobotModel> robot;  // from the bytes eodmc view serves (RobotModel::toBytes)
eodm::robot::RobotPose pose;

eodm::Metric metricOf(int m) { return m == 1 ? eodm::Metric::Euclidean : eodm::Metric::L1; }

// What a call answers besides its own values (which are never negative but for a robot check's -1).
constexpr int kError = -2;        // the message in eodm_error()
constexpr int kMissingTile = -3;  // the tile in eodm_missing_tile(): fetch its file and call again

// f's answer, or kMissingTile or kError when it throws.
template <class F>
int answered(F&& f) try {
  return f();
} catch (const eodm::TileMissing& e) {
  missingTile = e.tile();
  lastError = e.what();
  return kMissingTile;
} catch (const std::exception& e) {
  lastError = e.what();
  return kError;
}

// A call of the same name on the open map or atlas, which answer alike (eodm/atlas.hpp).
template <class F>
auto on(F&& f) {
  return loaded->atlas ? f(*loaded->atlas) : f(*loaded->map);
}

// Where an atlas's lookups meet a map's: the tiles share the atlas's dimension and levels, so any
// one of them names a node by its locational code and says which way a grid's rows run. In an
// atlas, the tile of `near` (a point a query has just touched, so mapped), else tile 0.
const eodm::Map& someMap(const double* near = nullptr);

// The tile whose cube holds p (as eodmc render outlines an atlas), -1 past the tile grid.
int64_t tileOf(const eodm::Atlas& atlas, const double* p) {
  const eodm::format::AtlasHeader& h = atlas.header();
  int64_t tile = 0;
  for (int a = atlas.dimension() - 1; a >= 0; --a) {
    const double v = (p[a] - atlas.origin()[a]) / atlas.voxelSize();
    if (!(v >= 0 && v < static_cast<double>(int64_t{1} << h.levels))) return -1;
    const int64_t cell = (static_cast<int64_t>(v) >> h.tileLevels) - int64_t{h.tileLo[a]};
    if (cell < 0 || cell >= int64_t{h.tileDims[a]}) return -1;
    tile = tile * h.tileDims[a] + cell;
  }
  return tile;
}

// A map's obstacle boxes in world coordinates, lo[d] then hi[d] each, clipped to the voxel box
// [clipLo, clipHi) (boxes left empty by it dropped), read from the Boxes section the open map
// validated (format.hpp).
void appendBoxes(const eodm::Map& m, const int64_t* clipLo, const int64_t* clipHi, std::vector<double>& out) {
  const eodm::format::Header& h = m.header();
  const int d = m.dimension();
  const eodm::format::SectionEntry& s = h.sections[static_cast<uint32_t>(eodm::format::SectionId::Boxes) - 1];
  const int32_t* boxes = reinterpret_cast<const int32_t*>(static_cast<const char*>(m.data()) + s.offset);
  for (uint64_t i = 0; i < h.boxCount; ++i) {
    int64_t lo[3], hi[3];
    bool empty = false;
    for (int a = 0; a < d; ++a) {
      lo[a] = std::max<int64_t>(boxes[2 * d * i + a], clipLo[a]);
      hi[a] = std::min<int64_t>(boxes[2 * d * i + d + a], clipHi[a]);
      empty |= lo[a] >= hi[a];
    }
    if (empty) continue;
    for (int a = 0; a < d; ++a) out.push_back(m.origin()[a] + static_cast<double>(lo[a]) * m.voxelSize());
    for (int a = 0; a < d; ++a) out.push_back(m.origin()[a] + static_cast<double>(hi[a]) * m.voxelSize());
  }
}

// The boxes the 3D view draws: a map's, or each mapped atlas tile's own (its cube, the first and
// last along an axis reaching on to the world's edge, docs/atlas.md "Tiles"): a tile's map also
// holds its halo's obstacles, which its neighbours own. The tiles not mapped are not drawn.
std::vector<double> obstacleBoxes() {
  std::vector<double> out;
  const int64_t none[3] = {INT64_MIN, INT64_MIN, INT64_MIN}, all[3] = {INT64_MAX, INT64_MAX, INT64_MAX};
  if (!loaded->atlas) {
    appendBoxes(*loaded->map, none, all, out);
    return out;
  }
  const eodm::Atlas& atlas = *loaded->atlas;
  const eodm::format::AtlasHeader& h = atlas.header();
  const int64_t edge = int64_t{1} << h.tileLevels;
  for (size_t i = 0; i < atlas.tileCount(); ++i) {
    const eodm::format::TileRecord& r = atlas.tile(i);
    const eodm::Map* map = atlas.mappedTile(i);
    if (!map || !(r.flags & eodm::format::kTileHasObstacles)) continue;
    int64_t lo[3], hi[3];
    for (int a = 0; a < atlas.dimension(); ++a) {
      lo[a] = r.index[a] == h.tileLo[a] ? INT64_MIN : r.index[a] * edge;
      hi[a] = r.index[a] + 1 == h.tileLo[a] + h.tileDims[a] ? INT64_MAX : (r.index[a] + 1) * edge;
    }
    appendBoxes(*map, lo, hi, out);
  }
  return out;
}

std::vector<double> boxes;  // obstacleBoxes() of the open map or atlas, for eodm_boxes

// Which tiles the open atlas holds, as last looked at, and how many times that changed: the page
// redraws what depends on them (the leaves, the boxes) only then.
std::vector<const eodm::Map*> held;
double heldChanges = 0;

// A map's leaves, nodes and bytes; an atlas's summed over the tiles it has mapped now.
template <class Count>
double summed(Count count) {
  if (!loaded->atlas) return static_cast<double>(count(*loaded->map));
  double total = 0;
  for (size_t i = 0; i < loaded->atlas->tileCount(); ++i)
    if (const eodm::Map* m = loaded->atlas->mappedTile(i)) total += static_cast<double>(count(*m));
  return total;
}

const eodm::Map& someMap(const double* near) {
  if (!loaded->atlas) return *loaded->map;
  const int64_t tile = near ? tileOf(*loaded->atlas, near) : -1;
  return loaded->atlas->tileMap(tile < 0 ? 0 : static_cast<size_t>(tile));
}

// eodm_robot_check's answer (below).
int robotCheck(const double* q, const double* base, double unitsPerMetre, double* out, uint8_t* codes) {
  eodm::robot::RobotPlacement placement;
  placement.base = eodm::robot::baseFromXyzRpy(base);
  placement.unitsPerMetre = unitsPerMetre;
  robot->pose(q, placement, pose);
  std::vector<eodm::robot::SphereCheck> checks(pose.size());
  on([&](const auto& m) { return eodm::robot::checkSpheres(m, pose, checks.data(), eodm::robot::SphereRule::Exact); });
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
}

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
    boxes.clear();
    held.clear();
    return 0;
  } catch (const eodm::Error& e) {
    lastError = e.what();
    pending.reset();
    return -1;
  }
}

EMSCRIPTEN_KEEPALIVE const char* eodm_error() { return lastError.c_str(); }

// An atlas: the page writes DIR/manifest.eodm-atlas into the module's file system and opens it
// here (Atlas::open: the manifest checked, no tile), with at most `maxBytes` of tiles mapped at
// once (AtlasOptions::maxMappedBytes: the least recently used go first). Each tile is mapped and
// checked as the atlas checks it (its size, content hash and frame against its record) when a
// query first needs it, from the file the page then writes into DIR (eodm_tile_file), which it may
// remove once mapped: Map::open reads it into the module's memory (runtime/src/map_open.cpp). 0,
// or kError with the runtime's message in eodm_error(); the open map or atlas is kept on an error.
EMSCRIPTEN_KEEPALIVE int eodm_atlas_open(const char* dir, double maxBytes) {
  return answered([&] {
    eodm::AtlasOptions options;
    options.maxMappedBytes = static_cast<uint64_t>(maxBytes);
    auto opening = std::make_unique<Loaded>();
    opening->atlas = std::make_unique<eodm::Atlas>(eodm::Atlas::open(dir, options));
    loaded = std::move(opening);
    pending.reset();
    boxes.clear();
    held.clear();
    return 0;
  });
}
// The tile the last kMissingTile answer needs, and tile i's file in the directory,
// "tiles/<hash>.eodm" (Atlas::tilePath); whether it is mapped now.
EMSCRIPTEN_KEEPALIVE int eodm_missing_tile() { return static_cast<int>(missingTile); }
EMSCRIPTEN_KEEPALIVE const char* eodm_tile_file(int i) {
  const std::string path = loaded->atlas->tilePath(static_cast<size_t>(i));
  tileFile = path.substr(path.rfind('/', path.rfind('/') - 1) + 1);
  return tileFile.c_str();
}
EMSCRIPTEN_KEEPALIVE int eodm_tile_mapped(int i) { return loaded->atlas->mappedTile(static_cast<size_t>(i)) ? 1 : 0; }
// The bytes of tiles mapped now (0 for a map), and tile i's file's bytes.
EMSCRIPTEN_KEEPALIVE double eodm_mapped_bytes() { return loaded->atlas ? static_cast<double>(loaded->atlas->mappedBytes()) : 0; }
EMSCRIPTEN_KEEPALIVE double eodm_tile_bytes(int i) { return static_cast<double>(loaded->atlas->tile(static_cast<size_t>(i)).byteSize); }

// The tiles whose cubes meet the box [lo, hi] (world units, dimension() each) into out, at most
// `room` of them, for the page to fetch before it asks there: their count, which may exceed room.
EMSCRIPTEN_KEEPALIVE int eodm_tiles_meeting(const double* lo, const double* hi, int* out, int room) {
  if (!loaded->atlas) return 0;
  const eodm::Atlas& atlas = *loaded->atlas;
  int count = 0;
  for (size_t i = 0; i < atlas.tileCount(); ++i) {
    bool meets = true;
    for (int a = 0; a < atlas.dimension(); ++a) {
      double tlo, thi;
      eodm::format::ownPartAlong(atlas.header(), atlas.tile(i), a, tlo, thi);
      meets &= tlo <= hi[a] && lo[a] <= thi;
    }
    if (!meets) continue;
    if (count < room) out[count] = static_cast<int>(i);
    ++count;
  }
  return count;
}

EMSCRIPTEN_KEEPALIVE int eodm_dimension() { return on([](const auto& m) { return m.dimension(); }); }
EMSCRIPTEN_KEEPALIVE int eodm_levels() { return on([](const auto& m) { return m.levels(); }); }
EMSCRIPTEN_KEEPALIVE double eodm_voxel_size() { return on([](const auto& m) { return m.voxelSize(); }); }
EMSCRIPTEN_KEEPALIVE double eodm_origin(int axis) { return on([&](const auto& m) { return m.origin()[axis]; }); }
EMSCRIPTEN_KEEPALIVE double eodm_extent(int axis, int high) {
  double lo[3], hi[3];
  on([&](const auto& m) { m.extent(lo, hi); return 0; });
  return high ? hi[axis] : lo[axis];
}
// 1 when the picture's top row is the map's lowest y (format::pictureRowsDown, as eodmc render).
EMSCRIPTEN_KEEPALIVE int eodm_rows_down() {
  return answered([] { return eodm::format::pictureRowsDown(someMap().header()) ? 1 : 0; });
}
EMSCRIPTEN_KEEPALIVE double eodm_leaf_count() { return summed([](const eodm::Map& m) { return m.leafCount(); }); }
EMSCRIPTEN_KEEPALIVE double eodm_node_count() { return summed([](const eodm::Map& m) { return m.nodeCount(); }); }
EMSCRIPTEN_KEEPALIVE double eodm_byte_size() { return summed([](const eodm::Map& m) { return m.byteSize(); }); }
// The atlas's tiles (0 for a map), their edge and halo in world units.
EMSCRIPTEN_KEEPALIVE int eodm_tile_count() { return loaded->atlas ? static_cast<int>(loaded->atlas->tileCount()) : 0; }
EMSCRIPTEN_KEEPALIVE double eodm_tile_edge() {
  return loaded->atlas ? static_cast<double>(uint64_t{1} << loaded->atlas->header().tileLevels) * loaded->atlas->voxelSize() : 0;
}
EMSCRIPTEN_KEEPALIVE double eodm_tile_halo() {
  return loaded->atlas ? loaded->atlas->header().halo * loaded->atlas->voxelSize() : 0;
}

// Batches over n points of dimension() coordinates: the page's drawing and its timing. Each
// answers 0, or kMissingTile or kError (its output then partly written).
EMSCRIPTEN_KEEPALIVE int eodm_distance_batch(const double* points, int n, double* out, int metric) {
  return answered([&] { return on([&](const auto& m) { m.distance(points, static_cast<size_t>(n), out, metricOf(metric)); return 0; }); });
}
// The signed distance (docs/math.md §10): negative inside obstacles.
EMSCRIPTEN_KEEPALIVE int eodm_signed_distance_batch(const double* points, int n, double* out, int metric) {
  return answered([&] {
    return on([&](const auto& m) { m.signedDistance(points, static_cast<size_t>(n), out, metricOf(metric)); return 0; });
  });
}
// A sphere of `radius` swept from a to b (docs/math.md §11): status (0 free, 1 collision, 2
// outside), and in *t the first contact, or where the segment leaves the map (NaN when free).
EMSCRIPTEN_KEEPALIVE int eodm_first_contact(const double* a, const double* b, double radius, int metric, double* t) {
  return answered([&] {
    const eodm::Motion m = on([&](const auto& s) { return s.firstContact(a, b, radius, metricOf(metric)); });
    *t = m.t;
    return static_cast<int>(m.status);
  });
}
EMSCRIPTEN_KEEPALIVE int eodm_check_batch(const double* points, const double* radii, int n, uint8_t* out, int metric) {
  static_assert(sizeof(eodm::Status) == 1);
  return answered([&] {
    return on([&](const auto& m) {
      m.check(points, radii, static_cast<size_t>(n), reinterpret_cast<eodm::Status*>(out), metricOf(metric));
      return 0;
    });
  });
}
// The stored node holding each point (as a double: indices stay below 2^53), -1 outside; in an
// atlas a node of the tile holding the point, numbered within that tile (the page outlines the
// tiles' borders anyway).
EMSCRIPTEN_KEEPALIVE int eodm_node_batch(const double* points, int n, double* out) {
  return answered([&] {
    const int d = eodm_dimension();
    for (int i = 0; i < n; ++i) {
      const double* p = points + d * i;
      const int64_t tile = loaded->atlas ? tileOf(*loaded->atlas, p) : 0;
      const uint64_t node = tile < 0 ? eodm::Map::kNoNode
                            : loaded->atlas ? loaded->atlas->tileMap(static_cast<size_t>(tile)).nodeAt(p)
                                            : loaded->map->nodeAt(p);
      out[i] = node == eodm::Map::kNoNode ? -1.0 : static_cast<double>(node);
    }
    return 0;
  });
}
// The atlas tile whose cube holds each point (-1 past the grid; 0 everywhere in a map): the
// tiles' borders, which the page outlines.
EMSCRIPTEN_KEEPALIVE void eodm_tile_batch(const double* points, int n, double* out) {
  const int d = eodm_dimension();
  for (int i = 0; i < n; ++i) out[i] = loaded->atlas ? static_cast<double>(tileOf(*loaded->atlas, points + d * i)) : 0.0;
}

// How many times what the module holds has changed: a map once, when it opened; an atlas also
// whenever a tile was mapped or unmapped since the last call.
EMSCRIPTEN_KEEPALIVE double eodm_held_changes() {
  std::vector<const eodm::Map*> now;
  if (loaded->atlas)
    for (size_t i = 0; i < loaded->atlas->tileCount(); ++i) now.push_back(loaded->atlas->mappedTile(i));
  else
    now.push_back(loaded->map.get());
  if (now != held) held = std::move(now), ++heldChanges, boxes.clear();
  return heldChanges;
}

// The obstacle boxes, for the 3D view: their count (of the tiles mapped now, in an atlas), and
// each box's world corners (lo[d], hi[d]) into out.
EMSCRIPTEN_KEEPALIVE int eodm_box_count() {
  if (boxes.empty()) boxes = obstacleBoxes();
  return static_cast<int>(boxes.size() / (2 * eodm_dimension()));
}
EMSCRIPTEN_KEEPALIVE void eodm_boxes(double* out) { std::copy(boxes.begin(), boxes.end(), out); }

// The sphere of the panel: status (0 free, 1 collision, 2 outside), then closest() into out:
// distance, depth, the nearest point (3 values), the node's world box (lo[3], hi[3]); the
// node's locational code then in eodm_probe_code(). An atlas's node is its tile's, or the
// neighbouring tile's black voxel at the nearest point (Atlas::closest).
EMSCRIPTEN_KEEPALIVE int eodm_probe(const double* centre, double radius, int metric, double* out) {
  return answered([&] { return on([&](const auto& m) {
    const eodm::Status s = m.check(centre, radius, metricOf(metric));
    const eodm::Hit h = m.closest(centre, metricOf(metric));
    out[0] = h.distance;
    out[1] = h.depth;
    for (int a = 0; a < 3; ++a) out[2 + a] = h.point[a];
    probeCode = h.found() ? someMap(centre).locationalCode(h.morton, h.depth) : "";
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
  }); });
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
// codes. Returns the first sphere that is not free, -1 when all are, or kError (a 2D map, say: the
// arm needs a 3D one) or kMissingTile.
EMSCRIPTEN_KEEPALIVE int eodm_robot_check(const double* q, const double* base, double unitsPerMetre, double* out,
                                          uint8_t* codes) {
  return answered([&] { return robotCheck(q, base, unitsPerMetre, out, codes); });
}

}  // extern "C"
