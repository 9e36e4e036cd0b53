// Which way a picture of a map runs: the one rule `eodmc render` and the viewer
// (web/src/eodm_wasm.cpp, web/page/viewer.js) both draw by, so that the two cannot disagree.
#pragma once

#include "eodm/format.hpp"

namespace eodm::format {

// True when a picture's top row is the lowest v (y), false when v points up the picture. A grid
// whose source lists its first row (y = 0) on top (kSourceRowsDown: MovingAI) is drawn that way,
// as its own viewers draw it; every other map, and every slice of a 3D one, has y up.
inline bool pictureRowsDown(const Header& h) { return h.dimension == 2 && (h.sourceFlags & kSourceRowsDown) != 0; }

}  // namespace eodm::format
