#include "eodmc/zstd_packing.hpp"

#include <zstd.h>

#include <algorithm>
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

AlignedBytes unpackZstd(const unsigned char* data, size_t size, const std::string& name, size_t maxSize) {
  if (!isZstdFrame(data, size)) throw std::runtime_error(name + ": not a zstd-packed map (bad magic)");
  const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw std::runtime_error(name + ": damaged zstd frame header");
  if (declared == ZSTD_CONTENTSIZE_UNKNOWN)
    throw std::runtime_error(name + ": the zstd frame does not state its size (not packed by eodmc)");
  if (declared > maxSize)
    throw std::runtime_error(name + ": unpacks to " + std::to_string(declared) + " bytes, over the limit of " +
                             std::to_string(maxSize));
  const size_t frame = ZSTD_findFrameCompressedSize(data, size);
  if (ZSTD_isError(frame)) throw std::runtime_error(name + ": truncated or damaged zstd frame");
  if (frame != size) throw std::runtime_error(name + ": " + std::to_string(size - frame) + " bytes after the zstd frame");
  AlignedBytes out(static_cast<size_t>(declared));
  const size_t n = ZSTD_decompress(out.data(), out.size(), data, size);
  if (ZSTD_isError(n)) throw std::runtime_error(name + ": cannot unpack: " + ZSTD_getErrorName(n));
  if (n != declared) throw std::runtime_error(name + ": unpacked size differs from the declared size");
  return out;
}

AlignedBytes readWholeFile(const std::string& path, size_t limit) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(path + ": cannot open for reading: " + std::strerror(errno));
  const std::streamoff end = in.tellg();
  if (end < 0) throw std::runtime_error(path + ": cannot read (not a regular file?)");
  const size_t size = std::min(static_cast<size_t>(end), limit);
  AlignedBytes bytes(size);
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw std::runtime_error(path + ": read error");
  return bytes;
}

AlignedBytes readMapFile(const std::string& path) {
  AlignedBytes bytes = readWholeFile(path);
  if (isZstdFrame(bytes.data(), bytes.size())) return unpackZstd(bytes.data(), bytes.size(), path);
  return bytes;
}

}  // namespace eodmc
