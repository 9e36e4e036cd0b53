// Packing .eodm files with zstd for shipping and storage. A packed file is one plain
// zstd frame holding the whole .eodm file, with its size in the frame header, so `zstd -d`
// unpacks it too. The runtime never links zstd: a packed map is unpacked (here, or by eodmc
// unpack) before it is opened.
#pragma once

#include <cstddef>
#include <string>

#include "eodmc/map_image.hpp"

namespace eodmc {

// True when the bytes start with a zstd frame's magic number.
bool isZstdFrame(const unsigned char* data, size_t size);

// Compresses a .eodm file. Level: zstd's 1 (fast) .. 19 (small); 19 is the default: maps are
// packed once and unpacked many times, and unpacking speed barely depends on the level.
AlignedBytes packZstd(const unsigned char* data, size_t size, int level = 19);

// Decompresses a packed file; `name` is used in messages. Throws std::runtime_error naming the
// file when it is not a complete zstd frame, or when its declared size exceeds `maxSize`.
AlignedBytes unpackZstd(const unsigned char* data, size_t size, const std::string& name,
                        size_t maxSize = size_t{1} << 40);

// The bytes of a file (at most `limit` of them).
AlignedBytes readWholeFile(const std::string& path, size_t limit = ~size_t{0});

// Reads a whole map file, unpacking it if it is packed.
AlignedBytes readMapFile(const std::string& path);

}  // namespace eodmc
