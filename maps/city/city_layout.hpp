// The city as a function of a seed: a street grid (road bands along x and y, blocks between
// them), and for each block, from a seed of its own, what stands on it: buildings of storeys
// with windows, doors and rooms, or a park, or a car park; trees and street lights on its
// sidewalks, and cars on the roads it owns (the road west and south of it, and east and north
// of it at the city's edge). A block is generated, sampled and forgotten before the next, so
// memory follows one block, not the city.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "surface_sampler.hpp"

namespace city {

struct CityOptions {
  double sizeX = 100, sizeY = 100;  // metres
  double spacing = 0.1;             // metres between surface points
  uint64_t seed = 1;
};

class City {
 public:
  explicit City(const CityOptions& options);  // throws std::invalid_argument for a bad size

  size_t blocks() const { return blockX_.size() * blockY_.size(); }
  // The layout's first lines: the city's size and its road bands (text, see maps/README.md).
  std::string layoutHeader() const;
  // Samples block k (row-major, x fastest) into `sampler`; appends its layout lines to `layout`.
  void generateBlock(size_t k, SurfaceSampler& sampler, std::string& layout) const;
  // The seed of block k's point jitter (independent of its layout's generator).
  uint64_t jitterSeed(size_t k) const;

 private:
  CityOptions o_;
  std::vector<Span> roadX_, blockX_, roadY_, blockY_;  // roads[i] west/south of blocks[i]; one more road
};

}  // namespace city
