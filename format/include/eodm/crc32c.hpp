// CRC-32C (Castagnoli), the checksum of every .eodm section and of the header.
//
// Reflected polynomial 0x82F63B78, initial value and final xor 0xFFFFFFFF, as in iSCSI, ext4
// and SSE4.2's crc32 instruction; "123456789" gives 0xE3069283. Table-driven, eight bytes per
// step ("slicing-by-8"), header-only and dependency-free so the runtime can verify files
// without linking anything.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace eodm::crc32c {

namespace detail {

using Tables = std::array<std::array<uint32_t, 256>, 8>;

constexpr Tables makeTables() {
  Tables t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    t[0][i] = c;
  }
  for (int s = 1; s < 8; ++s)
    for (uint32_t i = 0; i < 256; ++i) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  return t;
}

inline constexpr Tables kTables = makeTables();

}  // namespace detail

// Continues a running CRC: crc = extend(extend(0, a), b) is the CRC of a followed by b.
inline uint32_t extend(uint32_t crc, const void* data, size_t size) {
  const auto& t = detail::kTables;
  const unsigned char* p = static_cast<const unsigned char*>(data);
  uint32_t c = ~crc;
  while (size >= 8) {
    uint32_t lo, hi;  // little-endian words
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;
    c = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
        t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    p += 8;
    size -= 8;
  }
  while (size-- > 0) c = (c >> 8) ^ t[0][(c ^ *p++) & 0xFF];
  return ~c;
}

inline uint32_t compute(const void* data, size_t size) { return extend(0, data, size); }

}  // namespace eodm::crc32c
