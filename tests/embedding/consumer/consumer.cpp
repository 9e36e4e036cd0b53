// The smallest planner-side use of the runtime: open a map, ask for a distance and a sphere.
//   consumer MAP.eodm X Y Z  -> prints the distance; exit 0 when collides() agrees with it
#include <cstdio>
#include <cstdlib>

#include "eodm/eodm.hpp"

int main(int argc, char** argv) {
  if (argc != 5) return 2;
  try {
    const eodm::Map map = eodm::Map::open(argv[1]);
    const double p[3] = {std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])};
    const double d = map.distance(p);
    std::printf("distance %.17g\n", d);
    return map.collides(p, d) && (d == 0 || !map.collides(p, 0.999 * d)) ? 0 : 1;
  } catch (const eodm::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
