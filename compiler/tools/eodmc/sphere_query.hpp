// eodmc query's sphere rows (--in or --random): each sphere's check() and, when asked, its
// closest() or signed distance and nearest surface point, as CSV, from a map or an atlas
// directory (eodm::Atlas answers as the single map; docs/atlas.md).
#pragma once

#include <cstdint>
#include <string>

#include "eodm/atlas.hpp"
#include "eodm/eodm.hpp"

namespace eodmc::cli {

struct SphereQueryArgs {
  std::string in;           // --in: a file of spheres ("-" stdin); unused with random > 0
  std::string out = "-";    // --out
  uint64_t random = 0;      // --random N: N uniform spheres in the extent instead of --in
  uint64_t seed = 1;        // --seed
  std::string radius;       // --radius A:B, with --random
  bool firstHit = false;    // stop after the first sphere that is not free
  eodm::Metric metric = eodm::Metric::L1;
  bool closest = false;         // the distance column (and a map's obstacle node)
  bool closestPoint = false;    // the nearest surface point's columns
  bool signedDistance = false;  // the distance column holds the signed distance
};

// Reads every sphere (or draws them) before writing anything, answers them and writes the CSV
// to args.out and the summary to stderr. Returns the exit status; throws on any error, leaving
// no output. An atlas's rows have no obstacle-node columns (its nodes are its tiles', not the
// single map's) and, written to stdout or a pipe, are held in a temporary file until every
// answer is found, so a tile that fails to map leaves no partial output there either.
int runSphereQuery(const eodm::Map& map, const SphereQueryArgs& args);
int runSphereQuery(const eodm::Atlas& atlas, const SphereQueryArgs& args);

}  // namespace eodmc::cli
