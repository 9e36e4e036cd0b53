// Writing the thesis' .lin format (appendix C) from any input, so maps can be exchanged with the
// thesis' tools: the levels line, the size line, then every black leaf of the canonical octree
// as "LC depth" (locational code digits root first, leading zeros dropped, as LinReader reads it).
// World placement is not part of the format; it is kept in a comment line.
#pragma once

#include <ostream>

#include "eodmc/node_list.hpp"
#include "octree.hpp"

namespace eodmc {

void writeLin(const LeafSet& leaves, const NodeList& placement, std::ostream& out);

}  // namespace eodmc
