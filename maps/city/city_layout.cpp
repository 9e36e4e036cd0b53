#include "city_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace city {

namespace {

// Dimensions, in metres (docs/atlas.md, "A synthetic city", lists them).
constexpr double kKerb = 0.15;         // sidewalks and blocks stand this high above the road
constexpr double kStorey = 3.0;        // floor to floor
constexpr double kSlab = 0.2;          // floor slab thickness
constexpr double kOuterWall = 0.3;
constexpr double kInnerWall = 0.12;
constexpr int kMaxFloors = 13;         // 13 storeys + roof slab + kerb: 39.35 m, under 40 m
constexpr double kMinBlock = 20;       // the smallest block the grid makes
constexpr double kMinBuilding = 8;     // a lot narrower than this is a yard
constexpr double kRoadWidths[] = {7, 8, 9, 10, 12};

using Rng = std::mt19937_64;

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Uniform in [a, b) from 53 bits: not std::uniform_real_distribution, whose algorithm the
// standard leaves open (the bytes must not depend on the standard library).
double uni(Rng& rng, double a, double b) { return a + (b - a) * static_cast<double>(rng() >> 11) * 0x1p-53; }
int pick(Rng& rng, int n) { return static_cast<int>(rng() % static_cast<uint64_t>(n)); }
bool chance(Rng& rng, double p) { return uni(rng, 0, 1) < p; }

// Roads and blocks along one axis: a road at each edge and between every two blocks.
void planAxis(double size, Rng& rng, std::vector<Span>& roads, std::vector<Span>& blocks) {
  const int n = std::max(1, static_cast<int>(std::lround((size - 9) / 64)));
  std::vector<double> road(n + 1), block(n);
  double roadSum = 0, blockSum = 0;
  for (double& r : road) roadSum += r = kRoadWidths[pick(rng, 5)];
  for (double& b : block) blockSum += b = uni(rng, 0.7, 1.3);
  const double scale = (size - roadSum) / blockSum;
  double at = 0;
  for (int i = 0; i <= n; ++i) {
    roads.push_back({at, at + road[i]});
    at += road[i];
    if (i == n) break;
    const double b = block[i] * scale;
    if (b < kMinBlock) throw std::invalid_argument("the city is too small for its street grid");
    blocks.push_back({at, at + b});
    at += b;
  }
  roads.back().hi = size;  // no rounding left over
}

void appendLine(std::string& out, const char* format, ...) __attribute__((format(printf, 2, 3)));
void appendLine(std::string& out, const char* format, ...) {
  char line[256];
  va_list args;
  va_start(args, format);
  std::vsnprintf(line, sizeof line, format, args);
  va_end(args);
  out += line;
  out += '\n';
}

// One block's generator state: the sampler, the layout text, the block's random numbers.
class BlockBuilder {
 public:
  BlockBuilder(SurfaceSampler& s, std::string& layout, uint64_t seed) : s_(s), layout_(layout), rng_(seed) {}

  void road(const Span& x, const Span& y) { s_.rect(2, 0.0, Rect{x, y}); }

  // Cars in the two lanes of a road strip running along `axis`, across it `across`.
  void cars(int axis, const Span& along, const Span& across) {
    const double centre = 0.5 * (across.lo + across.hi), quarter = 0.25 * across.size();
    for (int side = -1; side <= 1; side += 2) {
      const double density = uni(rng_, 0.05, 0.35);  // cars per metre of lane, at most
      double at = along.lo + uni(rng_, 1, 12);
      for (;;) {
        const double length = uni(rng_, 3.9, 4.8);
        if (at + length > along.hi - 1) break;
        if (chance(rng_, density * 4)) car(axis, at, at + length, centre + side * quarter);
        at += length + uni(rng_, 1.5, 10);
      }
    }
  }

  // A car along `axis` from a0 to a1, its middle at `mid` across, standing at `base`: a body, a
  // cabin, four wheels.
  void car(int axis, double a0, double a1, double mid, double base = 0) {
    const double width = uni(rng_, 1.7, 1.9), length = a1 - a0;
    const bool tall = chance(rng_, 0.2);  // a van
    const double bodyTop = tall ? 1.3 : 1.05, cabinTop = tall ? 1.95 : uni(rng_, 1.4, 1.55);
    const double cabin0 = a0 + length * (tall ? 0.05 : uni(rng_, 0.25, 0.35));
    const double cabin1 = tall ? a1 - length * 0.25 : cabin0 + length * uni(rng_, 0.4, 0.5);
    const int across = 1 - axis;
    auto put = [&](double l0, double l1, double c0, double c1, double z0, double z1, unsigned faces) {
      double lo[3], hi[3];
      lo[axis] = l0, hi[axis] = l1, lo[across] = c0, hi[across] = c1, lo[2] = base + z0, hi[2] = base + z1;
      s_.box(lo, hi, faces);
    };
    put(a0, a1, mid - width / 2, mid + width / 2, 0.3, bodyTop, 63);
    put(cabin0, cabin1, mid - width / 2 + 0.1, mid + width / 2 - 0.1, bodyTop, cabinTop, 63 & ~16u);
    for (int w = 0; w < 4; ++w) {
      const double c = (w & 1) ? a1 - 0.95 : a0 + 0.35, side = (w & 2) ? mid + width / 2 - 0.22 : mid - width / 2;
      put(c, c + 0.6, side, side + 0.22, 0.0, 0.6, 63 & ~32u);
    }
    double lo[3], hi[3];
    lo[axis] = a0, hi[axis] = a1, lo[across] = mid - width / 2, hi[across] = mid + width / 2;
    appendLine(layout_, "car %.3f %.3f %.3f %.3f %.3f %.3f", lo[0], lo[1], base, hi[0], hi[1], base + cabinTop);
  }

  void tree(double x, double y, double crownLimit) {
    const double trunk = uni(rng_, 0.12, 0.22);
    const double crown = std::min(crownLimit, uni(rng_, 1.2, 2.2));
    const double cz = kKerb + uni(rng_, 2.2, 3.0) + crown;
    s_.cylinder(x, y, trunk, kKerb, cz);  // up to the crown's middle: the rest is hidden in it
    s_.sphere(x, y, cz, crown);
    appendLine(layout_, "tree %.3f %.3f %.3f %.3f %.3f", x, y, cz, crown, trunk);
  }

  // A street light: a pole with an arm reaching out over the road (towards dx, dy).
  void pole(double x, double y, double dx, double dy) {
    const double r = 0.1, height = uni(rng_, 6, 8);
    s_.cylinder(x, y, r, kKerb, kKerb + height);
    s_.disc(x, y, kKerb + height, r);
    const double z0 = kKerb + height - 0.3, reach = 1.4;
    double lo[3] = {x - 0.05, y - 0.05, z0}, hi[3] = {x + 0.05, y + 0.05, z0 + 0.1};
    if (dx > 0) hi[0] = x + reach;
    if (dx < 0) lo[0] = x - reach;
    if (dy > 0) hi[1] = y + reach;
    if (dy < 0) lo[1] = y - reach;
    s_.box(lo, hi);
    appendLine(layout_, "pole %.3f %.3f %.3f %.3f %.3f", x, y, kKerb, kKerb + height, r);
  }

  // Street lights and trees along the four edges of a block, inside its kerb.
  void sidewalk(const Span& bx, const Span& by, double width) {
    for (int edge = 0; edge < 4; ++edge) {
      const bool alongX = edge < 2;  // the south and north edges run along x
      const Span run = alongX ? bx : by;
      // The kerb's line and the way to the road from it.
      const double kerb = edge == 0 ? by.lo : edge == 1 ? by.hi : edge == 2 ? bx.lo : bx.hi;
      const double out = (edge == 0 || edge == 2) ? -1 : 1;
      auto at = [&](double along, double in, double& x, double& y) {
        const double across = kerb - out * in;
        x = alongX ? along : across;
        y = alongX ? across : along;
      };
      std::vector<double> poles;
      const double poleStep = uni(rng_, 20, 30);
      for (double t = run.lo + uni(rng_, 4, 8); t < run.hi - 4; t += poleStep) {
        double x, y;
        at(t, 0.4, x, y);
        pole(x, y, alongX ? 0 : out, alongX ? out : 0);
        poles.push_back(t);
      }
      if (width < 3 || !chance(rng_, 0.7)) continue;
      const double treeStep = uni(rng_, 7, 12);
      for (double t = run.lo + uni(rng_, 5, 9); t < run.hi - 5; t += treeStep) {
        bool nearPole = false;
        for (double p : poles) nearPole = nearPole || std::fabs(p - t) < 2.5;
        if (nearPole) continue;
        double x, y;
        at(t, 1.5, x, y);
        tree(x, y, width);
      }
    }
  }

  // The block's ground: its top at kerb height minus what stands on it, and the kerb's faces.
  void platform(const Span& bx, const Span& by, const std::vector<Rect>& footprints) {
    s_.rect(2, kKerb, Rect{bx, by}, &footprints);
    const Span kerb{0, kKerb};
    s_.rect(0, bx.lo, Rect{by, kerb});
    s_.rect(0, bx.hi, Rect{by, kerb});
    s_.rect(1, by.lo, Rect{bx, kerb});
    s_.rect(1, by.hi, Rect{bx, kerb});
  }

  void park(const Span& x, const Span& y) {
    const int n = static_cast<int>(x.size() * y.size() / 90);
    for (int k = 0; k < n; ++k) tree(uni(rng_, x.lo + 2, x.hi - 2), uni(rng_, y.lo + 2, y.hi - 2), 2.2);
  }

  // Rows of cars parked across the rows, rows along x.
  void carPark(const Span& x, const Span& y) {
    for (double row = y.lo + 1; row + 5 <= y.hi - 1; row += 7.5)
      for (double at = x.lo + 1; at + 1.9 <= x.hi - 1; at += 2.6)
        if (chance(rng_, 0.6)) car(1, row, row + uni(rng_, 3.9, 4.8), at + 0.95, kKerb);
  }

  // Lots by guillotine cuts of the block's inside; each lot a building, or a yard if too small.
  void lots(const Rect& r, std::vector<Rect>& out) {
    const bool cutX = r.a.size() >= r.b.size();
    const double side = cutX ? r.a.size() : r.b.size();
    if (side > uni(rng_, 16, 36) && side >= 2 * kMinBuilding + 4) {
      const Span s = cutX ? r.a : r.b;
      const double cut = s.lo + s.size() * uni(rng_, 0.35, 0.65);
      Rect lo = r, hi = r;
      (cutX ? lo.a : lo.b).hi = cut;
      (cutX ? hi.a : hi.b).lo = cut;
      lots(lo, out);
      lots(hi, out);
      return;
    }
    out.push_back(r);
  }

  struct Building {
    Span x, y;
    int floors;
    bool street[4];  // S, N, W, E faces on a street
  };

  void building(const Building& b) {
    const double z0 = kKerb, top = z0 + b.floors * kStorey + kSlab, t = kOuterWall;
    const Span inX{b.x.lo + t, b.x.hi - t}, inY{b.y.lo + t, b.y.hi - t};
    appendLine(layout_, "building %.3f %.3f %.3f %.3f %.3f %.3f %d", b.x.lo, b.y.lo, z0, b.x.hi, b.y.hi, top, b.floors);
    // Outer walls: south and north the full length (with end faces), west and east between.
    Wall walls[4];
    for (int k = 0; k < 4; ++k) {
      Wall& w = walls[k];
      w.along = k < 2 ? 0 : 1;
      w.z = {z0, top};
      if (k < 2) {
        w.u = b.x;
        w.w = k == 0 ? Span{b.y.lo, b.y.lo + t} : Span{b.y.hi - t, b.y.hi};
        w.face[0] = k == 0 ? b.x : inX;
        w.face[1] = k == 0 ? inX : b.x;
        w.ends = true;
      } else {
        w.u = inY;
        w.w = k == 2 ? Span{b.x.lo, b.x.lo + t} : Span{b.x.hi - t, b.x.hi};
        w.face[0] = w.face[1] = inY;
      }
    }
    // Windows in bays; a door on the ground floor of each street face (or the south one).
    const double bay = uni(rng_, 2.6, 4.0), width = uni(rng_, 1.0, std::min(1.8, bay - 0.8));
    const double height = uni(rng_, 1.3, 1.6), present = uni(rng_, 0.7, 1.0);
    const bool anyStreet = b.street[0] || b.street[1] || b.street[2] || b.street[3];
    for (int k = 0; k < 4; ++k) {
      Wall& w = walls[k];
      const Span usable{w.u.lo + 1.0, w.u.hi - 1.0};
      const int bays = static_cast<int>(usable.size() / bay);
      if (bays < 1) continue;
      const double step = usable.size() / bays;
      const bool door = b.street[k] || (!anyStreet && k == 0);
      const int doorBay = door ? pick(rng_, bays) : -1;
      for (int f = 0; f < b.floors; ++f)
        for (int m = 0; m < bays; ++m) {
          const double mid = usable.lo + (m + 0.5) * step;
          if (f == 0 && m == doorBay) {
            w.openings.push_back({{mid - 0.6, mid + 0.6}, {z0, z0 + 2.4}});
            continue;
          }
          if (!chance(rng_, present)) continue;
          const double sill = z0 + f * kStorey + kSlab + 0.9;
          w.openings.push_back({{mid - width / 2, mid + width / 2}, {sill, sill + height}});
        }
    }
    for (const Wall& w : walls) s_.wall(w);
    // Slabs: each floor's top and (above the ground) its underside, inside the outer walls; the
    // roof's top over everything.
    for (int f = 0; f <= b.floors; ++f) {
      const double zf = z0 + f * kStorey;
      if (f > 0) s_.rect(2, zf, Rect{inX, inY});
      if (f < b.floors) s_.rect(2, zf + kSlab, Rect{inX, inY});
    }
    s_.rect(2, top, Rect{b.x, b.y});
    // Rooms: each storey its own plan of inner walls with a door in each.
    for (int f = 0; f < b.floors; ++f) rooms(Rect{inX, inY}, z0 + f * kStorey + kSlab, z0 + (f + 1) * kStorey);
    // A stair house on the roof of the taller ones (not the tallest: the city stays under 40 m).
    if (b.floors >= 4 && b.floors < kMaxFloors && inX.size() > 6 && inY.size() > 6) {
      const double sx = uni(rng_, 2.5, 4), sy = uni(rng_, 2.5, 4);
      const double x = uni(rng_, inX.lo + 0.5, inX.hi - 0.5 - sx), y = uni(rng_, inY.lo + 0.5, inY.hi - 0.5 - sy);
      const double lo[3] = {x, y, top}, hi[3] = {x + sx, y + sy, top + 2.5};
      s_.box(lo, hi, 63 & ~16u);
    }
  }

  // Inner walls by guillotine cuts of a storey's floor, each with a door: every room reachable.
  void rooms(const Rect& r, double z0, double z1) {
    const bool cutX = r.a.size() >= r.b.size();
    const Span s = cutX ? r.a : r.b, other = cutX ? r.b : r.a;
    if (s.size() < uni(rng_, 5, 9) || s.size() < 2 * 2.5 + kInnerWall) return;
    const double cut = s.lo + s.size() * uni(rng_, 0.3, 0.7);
    Wall w;
    w.along = cutX ? 1 : 0;  // a cut across x is a wall along y
    w.u = other;
    w.w = {cut, cut + kInnerWall};
    w.z = {z0, z1};
    w.face[0] = w.face[1] = other;
    if (other.size() > 1.6) {
      const double d = uni(rng_, other.lo + 0.3, other.hi - 1.2);
      w.openings.push_back({{d, d + 0.9}, {z0, z0 + 2.1}});
    }
    s_.wall(w);
    Rect lo = r, hi = r;
    (cutX ? lo.a : lo.b).hi = cut;
    (cutX ? hi.a : hi.b).lo = cut + kInnerWall;
    rooms(lo, z0, z1);
    rooms(hi, z0, z1);
  }

  Rng& rng() { return rng_; }

 private:
  SurfaceSampler& s_;
  std::string& layout_;
  Rng rng_;
};

}  // namespace

City::City(const CityOptions& options) : o_(options) {
  if (!(o_.sizeX >= 50) || !(o_.sizeY >= 50) || !(o_.sizeX <= 1e5) || !(o_.sizeY <= 1e5))
    throw std::invalid_argument("--size: each side from 50 to 100000 metres");
  if (!(o_.spacing >= 0.001) || !(o_.spacing <= 10)) throw std::invalid_argument("--spacing: from 0.001 to 10 metres");
  Rng rng(splitmix(o_.seed));
  planAxis(o_.sizeX, rng, roadX_, blockX_);
  planAxis(o_.sizeY, rng, roadY_, blockY_);
}

std::string City::layoutHeader() const {
  std::string out;
  appendLine(out, "# eodm_city layout (metres; boxes as XMIN YMIN ZMIN XMAX YMAX ZMAX)");
  appendLine(out, "size %.3f %.3f", o_.sizeX, o_.sizeY);
  for (const Span& r : roadX_) appendLine(out, "road %.3f %.3f %.3f %.3f", r.lo, 0.0, r.hi, o_.sizeY);
  for (const Span& r : roadY_) appendLine(out, "road %.3f %.3f %.3f %.3f", 0.0, r.lo, o_.sizeX, r.hi);
  return out;
}

uint64_t City::jitterSeed(size_t k) const { return splitmix(splitmix(o_.seed ^ 0x6a09e667f3bcc909ull) + k); }

void City::generateBlock(size_t k, SurfaceSampler& sampler, std::string& layout) const {
  const size_t i = k % blockX_.size(), j = k / blockX_.size();
  const bool lastX = i + 1 == blockX_.size(), lastY = j + 1 == blockY_.size();
  BlockBuilder b(sampler, layout, splitmix(splitmix(o_.seed) + 1 + k));
  Rng& rng = b.rng();
  const Span bx = blockX_[i], by = blockY_[j];

  // The roads this block owns: west and south of it, east and north at the city's edge, and
  // the crossings at their corners.
  b.road(roadX_[i], by), b.cars(1, by, roadX_[i]);
  b.road(bx, roadY_[j]), b.cars(0, bx, roadY_[j]);
  b.road(roadX_[i], roadY_[j]);
  if (lastX) b.road(roadX_[i + 1], by), b.cars(1, by, roadX_[i + 1]), b.road(roadX_[i + 1], roadY_[j]);
  if (lastY) b.road(bx, roadY_[j + 1]), b.cars(0, bx, roadY_[j + 1]), b.road(roadX_[i], roadY_[j + 1]);
  if (lastX && lastY) b.road(roadX_[i + 1], roadY_[j + 1]);

  const double walk = uni(rng, 2.5, 4.0);
  const Rect inner{{bx.lo + walk, bx.hi - walk}, {by.lo + walk, by.hi - walk}};
  const double kind = blocks() < 4 ? 0 : uni(rng, 0, 1);  // a small city is all buildings
  std::vector<Rect> footprints;
  if (kind < 0.76) {
    std::vector<Rect> lots;
    b.lots(inner, lots);
    for (const Rect& lot : lots) {
      // Set back little from the street, more from the neighbours.
      const bool street[4] = {lot.b.lo == inner.b.lo, lot.b.hi == inner.b.hi, lot.a.lo == inner.a.lo,
                              lot.a.hi == inner.a.hi};
      auto back = [&](bool onStreet) { return onStreet ? (chance(rng, 0.5) ? 0.0 : uni(rng, 0, 1.5)) : uni(rng, 1, 3); };
      const Span x{lot.a.lo + back(street[2]), lot.a.hi - back(street[3])};
      const Span y{lot.b.lo + back(street[0]), lot.b.hi - back(street[1])};
      if (x.size() < kMinBuilding || y.size() < kMinBuilding) {
        if (x.size() > 4 && y.size() > 4) b.tree(0.5 * (x.lo + x.hi), 0.5 * (y.lo + y.hi), 1.8);
        continue;
      }
      const double u = uni(rng, 0, 1);
      const int floors = std::min(kMaxFloors, 1 + static_cast<int>(kMaxFloors * u * u));  // most low, a few tall
      b.building({x, y, floors, {street[0], street[1], street[2], street[3]}});
      footprints.push_back(Rect{x, y});
    }
  } else if (kind < 0.88) {
    b.park(inner.a, inner.b);
  } else {
    b.carPark(inner.a, inner.b);
  }
  b.sidewalk(bx, by, walk);
  b.platform(bx, by, footprints);
}

}  // namespace city
