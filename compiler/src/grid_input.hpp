// 2D occupancy grids as compiler input: MovingAI .map files and ROS map_server maps
// (a .yaml naming a .pgm or .png image). A grid becomes a quadtree of 2^n x 2^n voxels, padded
// with free space to the next power of two; each row's runs of blocked cells become boxes.
#pragma once

#include <cstdint>
#include <string>

#include "eodmc/node_list.hpp"
#include "eodmc/occupancy_grid.hpp"

namespace eodmc {

// The grid as a NodeList in world units (origin and resolution carried through).
NodeList gridToNodeList(const OccupancyGrid& grid);

// MovingAI benchmark maps ("type octile", height, width, "map", then the rows): '@', 'O', 'T'
// and 'W' are blocked, '.', 'G' and 'S' free. Row r of the file is voxel row r (the benchmark's
// own y), in voxel units. CRLF and a missing final newline are fine; anything else malformed is
// an InputError naming the file and line.
OccupancyGrid readMovingAiMap(const std::string& path);

// ROS map_server maps: the .yaml's image (PGM P2/P5 or PNG, relative to the .yaml), resolution,
// origin [x, y, yaw] (yaw must be 0), negate, occupied_thresh, free_thresh, with map_server's
// trinary rule: p = (255 - value) / 255 (value / 255 when negate), occupied when
// p > occupied_thresh, free when p < free_thresh, unknown in between. The image's top row is
// the world's highest y.
// The image is read only when it is a regular file whose pixels are present, at most 65536 per
// side, and within `maxMemory` bytes (0: no limit).
OccupancyGrid readRosMap(const std::string& yamlPath, bool unknownIsOccupied, uint64_t maxMemory = 0);

}  // namespace eodmc
