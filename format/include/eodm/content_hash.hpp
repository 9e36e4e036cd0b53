// A 128-bit content hash of a byte string: the name an atlas gives each tile file
// (docs/atlas.md), so that equal tiles share one file and a file that is not the tile the
// manifest means is caught when it is mapped. Not cryptographic: it guards against damage and
// mix-ups, not against an adversary (the manifest's CRC does not either).
//
// Two 64-bit lanes over the little-endian 8-byte words of the data (the tail zero-padded), each
// a multiply-rotate mix with its own constants, then the length and a final avalanche
// (splitmix64's): word-at-a-time, so hashing a mapped tile runs near memory speed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace eodm::format {

struct ContentHash {
  uint64_t lo = 0, hi = 0;
  bool operator==(const ContentHash& o) const { return lo == o.lo && hi == o.hi; }
  bool operator!=(const ContentHash& o) const { return !(*this == o); }
};

namespace detail {
constexpr uint64_t rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
constexpr uint64_t avalanche(uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
inline uint64_t loadLittle(const unsigned char* p) {
  uint64_t w = 0;
  for (int i = 7; i >= 0; --i) w = (w << 8) | p[i];  // the same value on any host
  return w;
}
}  // namespace detail

inline ContentHash contentHash(const void* data, size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  uint64_t a = 0x9e3779b97f4a7c15ull, b = 0xc2b2ae3d27d4eb4full;
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    const uint64_t w = detail::loadLittle(p + i);
    a = detail::rotl(a ^ (w * 0x87c37b91114253d5ull), 31) * 0x9e3779b97f4a7c15ull;
    b = detail::rotl(b + (w * 0x4cf5ad432745937full), 29) * 0xc2b2ae3d27d4eb4full;
  }
  unsigned char tail[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::memcpy(tail, p + i, size - i);
  const uint64_t w = detail::loadLittle(tail);
  a = detail::rotl(a ^ (w * 0x87c37b91114253d5ull), 31) * 0x9e3779b97f4a7c15ull;
  b = detail::rotl(b + (w * 0x4cf5ad432745937full), 29) * 0xc2b2ae3d27d4eb4full;
  const uint64_t n = static_cast<uint64_t>(size);
  ContentHash h;
  h.lo = detail::avalanche(a ^ detail::rotl(b, 17) ^ n);
  h.hi = detail::avalanche(b ^ detail::rotl(a, 43) ^ (n * 0xd6e8feb86659fd93ull));
  return h;
}

// 32 lowercase hex digits, hi then lo: the tile's file name without ".eodm".
inline std::string toHex(const ContentHash& h) {
  static const char* digits = "0123456789abcdef";
  std::string s(32, '0');
  for (int i = 0; i < 16; ++i) {
    s[15 - i] = digits[(h.hi >> (4 * i)) & 15];
    s[31 - i] = digits[(h.lo >> (4 * i)) & 15];
  }
  return s;
}

}  // namespace eodm::format
