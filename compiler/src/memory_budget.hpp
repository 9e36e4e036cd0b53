// How much memory a build may use, and the check that refuses a build that would exceed it
// before it starts, instead of letting the kernel kill it half way.
//
// The estimate is deliberately simple: a fixed cost per node of the input (an OctoMap tree's
// nodes when it is loaded, then the black nodes handed to the builder), which covers the
// library's tree, the canonical octree, the face functions and the image being serialised.
#pragma once

#include <cstdint>
#include <string>

namespace eodmc {

inline constexpr uint64_t kBytesPerInputNode = 1024;

// The machine's physical memory in bytes (0 if unknown).
uint64_t physicalMemoryBytes();

// The default budget: half the physical memory (unlimited if that is unknown).
uint64_t defaultMemoryBudget();

// "123", "512K", "64M", "8G", "1T" (powers of 1024; a trailing "B"/"iB" is fine, case does not
// matter). Throws std::invalid_argument with the reason.
uint64_t parseByteSize(const std::string& text);

// "1.5 GiB", "640 MiB", "12 KiB", "100 bytes".
std::string formatBytes(uint64_t bytes);

// Throws InputError naming `name` when `nodes` items at `bytesEach` would need more than
// `budget` bytes (0 = no limit). `what` says which items, e.g. "OctoMap tree nodes".
// `task` is what the message says would need it ("the build", "eodmc verify's rebuild"), and
// `cap` what it calls the budget ("" for "--max-memory 1.0 GiB", the user's own).
void checkMemoryBudget(const std::string& name, uint64_t nodes, const char* what, uint64_t budget,
                       uint64_t bytesEach = kBytesPerInputNode, const char* task = "the build",
                       const std::string& cap = "");

}  // namespace eodmc
