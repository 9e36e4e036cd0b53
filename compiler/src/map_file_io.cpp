#include "map_file_io.hpp"

#include <zstd.h>

#include "eodm/crc32c.hpp"
#include "eodm/format.hpp"
#include "input_checks.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace eodmc {

bool isZstdFrame(const unsigned char* data, size_t size) {
  static const unsigned char kMagic[4] = {0x28, 0xB5, 0x2F, 0xFD};
  return size >= 4 && std::memcmp(data, kMagic, 4) == 0;
}

AlignedBytes packZstd(const unsigned char* data, size_t size, int level) {
  AlignedBytes out(ZSTD_compressBound(size));
  ZSTD_CCtx* ctx = ZSTD_createCCtx();
  if (ctx == nullptr) throw std::runtime_error("zstd: cannot allocate a compression context");
  ZSTD_CCtx_setParameter(ctx, ZSTD_c_compressionLevel, level);
  ZSTD_CCtx_setParameter(ctx, ZSTD_c_checksumFlag, 1);      // the frame checks itself too
  ZSTD_CCtx_setParameter(ctx, ZSTD_c_contentSizeFlag, 1);   // unpack knows the size up front
  const size_t n = ZSTD_compress2(ctx, out.data(), out.size(), data, size);
  ZSTD_freeCCtx(ctx);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  AlignedBytes packed(n);
  std::memcpy(packed.data(), out.data(), n);
  return packed;
}

AlignedBytes readWholeFile(const std::string& path, size_t limit) {
  RegularFileStream file(path);
  std::istream& in = file.stream();
  const size_t size = static_cast<size_t>(std::min<uint64_t>(file.size(), limit));
  AlignedBytes bytes(size);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw std::runtime_error(path + ": read error");
  return bytes;
}

AlignedBytes readMapFile(const std::string& path, uint64_t maxSize, const std::string& maxSizeName) {
  const AlignedBytes head = readWholeFile(path, 4);
  if (!isZstdFrame(head.data(), head.size())) return readWholeFile(path);
  // Allocated once the frame's size has passed streamZstd's checks, filled as it unpacks.
  AlignedBytes bytes;
  size_t at = 0;
  streamZstd(path, maxSize, [&](const unsigned char* data, size_t n, uint64_t declared) {
    if (at == 0) bytes = AlignedBytes(static_cast<size_t>(declared));
    std::memcpy(bytes.data() + at, data, n);
    at += n;
    return true;
  }, maxSizeName);
  return bytes;
}

uint64_t streamZstd(const std::string& path, uint64_t maxSize, const ZstdSink& sink, const std::string& maxSizeName) {
  RegularFileStream file(path);
  std::istream& in = file.stream();
  std::vector<unsigned char> inBuf(ZSTD_DStreamInSize());
  // The output buffer: 1 MiB, or the declared size when smaller; never zeroed, since zstd
  // writes before anything reads it.
  std::unique_ptr<unsigned char[]> outBuf;
  size_t outSize = 0;
  std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> ctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (!ctx) throw std::runtime_error("zstd: cannot allocate a decompression context");
  // The window a frame may ask for is bounded too (zstd's default limit, 128 MiB).
  ZSTD_DCtx_setParameter(ctx.get(), ZSTD_d_windowLogMax, 27);

  uint64_t declared = 0, written = 0;
  bool started = false, ended = false;
  bool delivering = true;  // until the sink has enough; the frame is still read to its end
  unsigned char header[eodm::format::kHeaderSize];
  size_t headerBytes = 0;
  while (true) {
    in.read(reinterpret_cast<char*>(inBuf.data()), static_cast<std::streamsize>(inBuf.size()));
    const size_t got = static_cast<size_t>(in.gcount());
    if (got == 0) break;
    if (ended) throw std::runtime_error(path + ": bytes after the zstd frame");
    if (!started) {
      if (!isZstdFrame(inBuf.data(), got)) throw std::runtime_error(path + ": not a zstd-packed map (bad magic)");
      const unsigned long long size = ZSTD_getFrameContentSize(inBuf.data(), got);
      if (size == ZSTD_CONTENTSIZE_ERROR) throw std::runtime_error(path + ": damaged zstd frame header");
      if (size == ZSTD_CONTENTSIZE_UNKNOWN)
        throw std::runtime_error(path + ": the zstd frame does not state its size (not packed by eodmc)");
      if (size > maxSize)
        throw std::runtime_error(path + ": unpacks to " + std::to_string(size) + " bytes, over " +
                                 (maxSizeName.empty() ? "--max-size " + std::to_string(maxSize) : maxSizeName));
      if (size < eodm::format::kHeaderSize)
        throw std::runtime_error(path + ": unpacks to " + std::to_string(size) + " bytes, less than a .eodm header");
      declared = size;
      started = true;
      outSize = static_cast<size_t>(std::min<uint64_t>(declared, uint64_t{1} << 20));
      outBuf.reset(new unsigned char[outSize]);
    }
    ZSTD_inBuffer input{inBuf.data(), got, 0};
    while (input.pos < input.size) {
      ZSTD_outBuffer output{outBuf.get(), outSize, 0};
      const size_t r = ZSTD_decompressStream(ctx.get(), &output, &input);
      if (ZSTD_isError(r)) throw std::runtime_error(path + ": cannot unpack: " + ZSTD_getErrorName(r));
      if (written + output.pos > declared)
        throw std::runtime_error(path + ": unpacks to more than the " + std::to_string(declared) + " bytes it declares");
      // The map's own header, as soon as it is out: garbage stops here, not after gigabytes.
      if (headerBytes < sizeof header) {
        const size_t take = std::min(sizeof header - headerBytes, output.pos);
        std::memcpy(header + headerBytes, outBuf.get(), take);
        headerBytes += take;
        if (headerBytes == sizeof header) {
          if (std::memcmp(header, eodm::format::kMagic, sizeof eodm::format::kMagic) != 0)
            throw std::runtime_error(path + ": the packed data is not a .eodm map (bad magic)");
          uint64_t fileSize = 0;
          std::memcpy(&fileSize, header + offsetof(eodm::format::Header, fileSize), sizeof fileSize);
          if (fileSize != declared)
            throw std::runtime_error(path + ": the frame declares " + std::to_string(declared) +
                                     " bytes, the map's header " + std::to_string(fileSize));
        }
      }
      if (delivering && output.pos > 0) delivering = sink(outBuf.get(), output.pos, declared);
      written += output.pos;
      if (r == 0) {
        ended = true;
        if (input.pos < input.size) throw std::runtime_error(path + ": bytes after the zstd frame");
        break;
      }
    }
  }
  if (!started) throw std::runtime_error(path + ": empty file: not a zstd-packed map");
  if (!ended || written != declared) throw std::runtime_error(path + ": truncated zstd frame");
  return declared;
}

uint64_t unpackZstdToFile(const std::string& path, int outFd, uint64_t maxSize) {
  return streamZstd(path, maxSize, [&](const unsigned char* data, size_t n, uint64_t) {
    for (size_t done = 0; done < n;) {
      const ssize_t w = ::write(outFd, data + done, n - done);
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) throw std::runtime_error(path + ": cannot write the unpacked map: " + std::strerror(errno));
      done += static_cast<size_t>(w);
    }
    return true;
  });
}

eodm::format::Header unpackZstdHeader(const std::string& path, uint64_t maxSize) {
  eodm::format::Header h{};
  auto* out = reinterpret_cast<unsigned char*>(&h);
  size_t have = 0;
  streamZstd(path, maxSize, [&](const unsigned char* data, size_t n, uint64_t) {
    const size_t take = std::min(sizeof h - have, n);
    std::memcpy(out + have, data, take);
    have += take;
    return have < sizeof h;  // enough once the header is out (streamZstd checked its magic and size)
  });
  const uint32_t stored = h.headerCrc;
  h.headerCrc = 0;
  const uint32_t crc = eodm::crc32c::compute(&h, sizeof h);
  h.headerCrc = stored;
  if (crc != stored)
    throw std::runtime_error(path + ": the packed map's header checksum does not match (stored " +
                             std::to_string(stored) + ", computed " + std::to_string(crc) + ")");
  if (h.versionMajor != eodm::format::kVersionMajor || (h.dimension != 2 && h.dimension != 3) || h.levels < 1 ||
      h.levels > eodm::format::kMaxLevels || h.sectionCount > eodm::format::kMaxSections || !(h.voxelSize > 0))
    throw std::runtime_error(path + ": the packed map's header is not one this eodmc reads (format " +
                             std::to_string(h.versionMajor) + "." + std::to_string(h.versionMinor) + ")");
  return h;
}

size_t writeMapFile(const std::string& path, const CompiledMap& image, bool packed) {
  const AlignedBytes bytes = serialize(image);
  if (packed) {
    const AlignedBytes zst = packZstd(bytes.data(), bytes.size());
    writeFileAtomically(path, zst.data(), zst.size());
  } else {
    writeFileAtomically(path, bytes.data(), bytes.size());
  }
  return bytes.size();
}

}  // namespace eodmc
