// Time to open a compiled map (mmap + header and section checks) against the time OctoMap
// takes to read the same map from its .bt file.
//
//   build/bench/eodm_open_bench MAP.eodm SCAN.bt [opens]
// Prints the median of `opens` (default 1000) Map::open calls, of Map::open with Verify::Full,
// and of 20 OcTree::readBinary calls, measured in the same process.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "eodm/eodm.hpp"

namespace {

template <class F>
double medianSeconds(int runs, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s MAP.eodm SCAN.bt [opens]\n", argv[0]);
    return 2;
  }
  const std::string map = argv[1], scan = argv[2];
  const int opens = argc > 3 ? std::atoi(argv[3]) : 1000;
  size_t bytes = 0;
  const double open = medianSeconds(opens, [&] { bytes = eodm::Map::open(map).byteSize(); });
  const double full = medianSeconds(std::max(1, opens / 100), [&] {
    eodm::Map::open(map, eodm::OpenOptions{eodm::Verify::Full});
  });
  const double octomap = medianSeconds(20, [&] {
    octomap::OcTree tree(0.1);
    if (!tree.readBinary(scan)) std::exit(1);
  });
  std::printf("%s (%zu bytes): Map::open median %.1f us, with Verify::Full %.1f ms\n", map.c_str(), bytes,
              open * 1e6, full * 1e3);
  std::printf("%s: OcTree::readBinary median %.1f ms (%.0fx Map::open)\n", scan.c_str(), octomap * 1e3,
              octomap / open);
  return 0;
}
