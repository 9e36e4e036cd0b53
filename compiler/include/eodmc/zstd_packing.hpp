// Packing .eodm files with zstd for shipping and storage. A packed file is one plain
// zstd frame holding the whole .eodm file, with its size in the frame header, so `zstd -d`
// unpacks it too. The runtime never links zstd: a packed map is unpacked (here, or by eodmc
// unpack) before it is opened.
#pragma once

#include <cstddef>
#include <cstdint>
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

// The default --max-size of eodmc unpack: far above any map built so far (a 375 m x 427 m
// factory scan at 5 cm is 110 MB), far below what a hostile frame may declare.
inline constexpr uint64_t kDefaultMaxUnpackedSize = uint64_t{16} << 30;

// Unpacks the packed file at `path` into `outFd` through a fixed buffer, whatever the frame
// declares: refused when the declared size exceeds `maxSize`, when the first bytes out are not a
// .eodm header whose fileSize is the declared size (checked before anything more is unpacked), or
// when the frame holds more or fewer bytes than it declares. Returns the bytes written.
uint64_t unpackZstdToFile(const std::string& path, int outFd, uint64_t maxSize);

// Reads a whole map file, unpacking it if it is packed.
AlignedBytes readMapFile(const std::string& path);

}  // namespace eodmc
