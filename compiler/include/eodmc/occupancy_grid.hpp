// A 2D occupancy grid, as the grid readers (grid_input.hpp) make it from a MovingAI or ROS map
// and as a program hands one to eodmc::compile.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace eodmc {

struct OccupancyGrid {
  int width = 0, height = 0;
  std::vector<uint8_t> blocked;  // row-major, row y at [y * width, (y+1) * width), y = voxel row
  double origin[2] = {0, 0};     // world coordinates of the corner of cell (0, 0)
  double resolution = 1.0;       // world units per cell
  uint64_t unknownCells = 0;     // cells the source marked unknown (ROS maps)
  double occupiedThreshold = 0;  // ROS maps: occupied_thresh
  std::string imagePath;         // ROS maps: the image file the .yaml names, as it was opened
};

}  // namespace eodmc
