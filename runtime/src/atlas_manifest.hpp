// The validation Atlas::open runs on the manifest it maps, header and every record, for bytes
// already in memory: the entry point of fuzz/atlas_manifest_fuzzer.cpp. Private to runtime/src
// (and the fuzz target, which includes it from there).
#pragma once

#include <cstddef>
#include <string>

namespace eodm::detail {

// Throws eodm::Error naming `name` and the byte unless data[0, size) is a well-formed manifest;
// reads nothing outside it. `data` must be 8-byte aligned (a mapping is), as the header and the
// records are read in place.
void checkAtlasManifest(const void* data, size_t size, const std::string& name);

}  // namespace eodm::detail
