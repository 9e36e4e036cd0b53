// Packing .eodm files with zstd for shipping and storage. A packed file is one plain
// zstd frame holding the whole .eodm file, with its size in the frame header, so `zstd -d`
// unpacks it too. The runtime never links zstd: a packed map is unpacked (here, or by eodmc
// unpack) before it is opened.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "eodm/format.hpp"
#include "compiled_map.hpp"

namespace eodmc {

// True when the bytes start with a zstd frame's magic number.
bool isZstdFrame(const unsigned char* data, size_t size);

// Compresses a .eodm file. Level: zstd's 1 (fast) .. 19 (small); 19 is the default: maps are
// packed once and unpacked many times, and unpacking speed barely depends on the level.
AlignedBytes packZstd(const unsigned char* data, size_t size, int level = 19);

// Serializes the map and writes it to `path` atomically (writeFileAtomically), packed when
// `packed`: what eodmc build and eodm.build end with. Returns the bytes of the unpacked map.
size_t writeMapFile(const std::string& path, const CompiledMap& image, bool packed);

// The bytes of a file (at most `limit` of them).
AlignedBytes readWholeFile(const std::string& path, size_t limit = ~size_t{0});

// The default --max-size of eodmc unpack: far above any map built so far (a 375 m x 427 m
// factory scan at 5 cm is 110 MB), far below what a hostile frame may declare.
inline constexpr uint64_t kDefaultMaxUnpackedSize = uint64_t{16} << 30;

// The packed file at `path` unpacked through a fixed buffer, whatever the frame declares, handed
// to `sink` piece by piece (with the declared size; return false once it has enough: the rest is
// still unpacked, into the buffer only, so that every reader of a packed file, `eodmc info` as
// much as `unpack`, refuses the same files). Refused, with
// std::runtime_error naming the file: a frame without a declared size or declaring more than
// `maxSize`; first bytes out that are not a .eodm header whose fileSize is the declared size
// (checked before anything more is unpacked); a frame holding more or fewer bytes than it
// declares, or bytes after it. Returns the declared size.
// `maxSizeName` is what the refusal calls the limit ("" for "--max-size N", eodmc unpack's).
using ZstdSink = std::function<bool(const unsigned char* data, size_t size, uint64_t declared)>;
uint64_t streamZstd(const std::string& path, uint64_t maxSize, const ZstdSink& sink, const std::string& maxSizeName = "");

// The same into `outFd`; returns the bytes written.
uint64_t unpackZstdToFile(const std::string& path, int outFd, uint64_t maxSize);

// Only the map's header (512 bytes): what `eodmc info` and eodm.info need from a packed map,
// checked as the runtime checks a header on open (its checksum, the major version, the
// dimension, levels, section count and voxel size) so that both refuse the same files; the
// frame is read to its end all the same (streamZstd), and the sections are not checked.
// Refused with std::runtime_error naming the file.
eodm::format::Header unpackZstdHeader(const std::string& path, uint64_t maxSize = kDefaultMaxUnpackedSize);

// Reads a whole map file, unpacking it (streamZstd) if it is packed.
AlignedBytes readMapFile(const std::string& path, uint64_t maxSize = kDefaultMaxUnpackedSize,
                         const std::string& maxSizeName = "");

}  // namespace eodmc
