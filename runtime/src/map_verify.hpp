// Verify::Full's content checks (map_verify.cpp) with the geometry's step budget as a parameter:
// Map::open passes kStepsPerByte (obstacle_verifier.hpp); the tests pass less, to reach the refusal
// on a small file, or more, to count the steps of a file past it.
#pragma once

#include <cstdint>
#include <string>

#include "eodm/eodm.hpp"

namespace eodm::detail {

// `map` must have passed Map::open's checks (it is bound); throws eodm::Error as Verify::Full
// does. Returns the steps the geometry's walks took.
uint64_t verifyContents(const Map& map, const std::string& name, uint64_t stepsPerByte);

}  // namespace eodm::detail
