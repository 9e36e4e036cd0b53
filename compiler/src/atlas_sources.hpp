// Several sources as one atlas's world (eodmc atlas build and update take SOURCE...): the union
// of their obstacles, in the frame they share.
#pragma once

#include <string>
#include <vector>

#include "eodmc/node_list.hpp"

namespace eodmc {

// One source is itself. Several must share the world's frame: dimension, levels, origin and voxel
// size; and how they were read (sourceFlags, occupancy threshold), unless a later one is a plain
// list of obstacles (a .lin file, none of either), which adds to the first's world. Their nodes
// are joined, the extent is the box around theirs (none if any has none), the reading rules are
// the first's. Throws InputError naming the first source a later one differs from, and how.
// `names[i]` is sources[i]'s file.
NodeList mergeSources(std::vector<NodeList> sources, const std::vector<std::string>& names);

}  // namespace eodmc
