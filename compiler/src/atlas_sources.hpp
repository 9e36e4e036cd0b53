// Several sources as one atlas's world (eodmc atlas build and update take SOURCE...): the union
// of their obstacles, in the frame they share.
#pragma once

#include <string>
#include <vector>

#include "eodmc/node_list.hpp"

namespace eodmc {

// One source is itself. Several must share the world's frame: dimension, levels, origin, voxel
// size, and how they were read (sourceFlags, occupancy threshold); their nodes are joined and
// the extent is the box around theirs (none if any has none). Throws InputError naming the
// first source a later one differs from, and how. `names[i]` is sources[i]'s file.
NodeList mergeSources(std::vector<NodeList> sources, const std::vector<std::string>& names);

}  // namespace eodmc
