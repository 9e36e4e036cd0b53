// Locational codes as Morton (Z-order) codes (thesis §1.1.6, docs/math.md "Locational codes").
//
// A node's locational code is one digit per level from the root, digit = 4z + 2y + x of the
// child's half along each axis. Written as one integer with the root digit most significant,
// it is exactly the Morton code of the node's base voxel: bit d*j + a holds bit j of the
// coordinate along axis a. Leaves sorted by code tile space in contiguous code ranges.
#pragma once

#include <cstdint>

namespace eodm::morton {

// Spreads the low 16 bits of v so that bit j lands at bit D*j.
template <int D>
constexpr uint64_t spread(uint64_t v) {
  static_assert(D == 2 || D == 3);
  v &= 0xFFFF;
  if constexpr (D == 2) {
    v = (v | (v << 8)) & 0x00FF00FFull;
    v = (v | (v << 4)) & 0x0F0F0F0Full;
    v = (v | (v << 2)) & 0x33333333ull;
    v = (v | (v << 1)) & 0x55555555ull;
  } else {
    v = (v | (v << 16)) & 0x0000FF0000FFull;
    v = (v | (v << 8)) & 0x00F00F00F00Full;
    v = (v | (v << 4)) & 0x0C30C30C30C3ull;
    v = (v | (v << 2)) & 0x249249249249ull;
  }
  return v;
}

// Inverse of spread: gathers bits D*j into bit j.
template <int D>
constexpr uint32_t compact(uint64_t v) {
  static_assert(D == 2 || D == 3);
  if constexpr (D == 2) {
    v &= 0x55555555ull;
    v = (v | (v >> 1)) & 0x33333333ull;
    v = (v | (v >> 2)) & 0x0F0F0F0Full;
    v = (v | (v >> 4)) & 0x00FF00FFull;
    v = (v | (v >> 8)) & 0x0000FFFFull;
  } else {
    v &= 0x249249249249ull;
    v = (v | (v >> 2)) & 0x0C30C30C30C3ull;
    v = (v | (v >> 4)) & 0x00F00F00F00Full;
    v = (v | (v >> 8)) & 0x0000FF0000FFull;
    v = (v | (v >> 16)) & 0x00000000FFFFull;
  }
  return static_cast<uint32_t>(v);
}

template <int D>
constexpr uint64_t encode(const uint32_t* xyz) {
  uint64_t code = 0;
  for (int a = 0; a < D; ++a) code |= spread<D>(xyz[a]) << a;
  return code;
}

template <int D>
constexpr void decode(uint64_t code, uint32_t* xyz) {
  for (int a = 0; a < D; ++a) xyz[a] = compact<D>(code >> a);
}

inline constexpr uint32_t kThesisExample[2] = {5, 12};
static_assert(encode<2>(kThesisExample) == 0b10'11'00'01,
              "thesis example: LC 2301 (base 4) is the quadtree node at (5, 12)");

}  // namespace eodm::morton
