// The EODM construction (thesis ch. 2-3, docs/math.md §1-7) over a normalised octree:
// per white leaf, the exact distance at its centre, a lower bound over it, and for each face
// the distance function of the obstacles beyond that face.
//
// Sparse by construction: a face only ever sees the obstacle boxes within the radius of §5
// around it, found in a bounding-volume hierarchy; no pass over empty space, so time and memory
// follow the number of leaves and the obstacle surface, not the world's volume.
#pragma once

#include "eodmc/build_summary.hpp"
#include "eodmc/compile_options.hpp"
#include "compiled_map.hpp"
#include "eodmc/node_list.hpp"
#include "octree.hpp"

namespace eodmc {

// The options as the file records them (format::BuildRecord), and back: a rebuild with the
// recorded options reproduces the file (`eodmc verify`, map_rebuild.hpp).
eodm::format::BuildRecord buildRecordOf(const BuildOptions& options);
BuildOptions buildOptionsOf(const eodm::format::BuildRecord& record);

CompiledMap buildEodm(const NodeList& input, BuildStats* stats = nullptr, const BuildOptions& options = {});
CompiledMap buildEodm(const LeafSet& leaves, const NodeList& input, BuildStats* stats = nullptr,
                   const BuildOptions& options = {});

}  // namespace eodmc
