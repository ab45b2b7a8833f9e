#pragma once
// bfloat16 conversions (round to nearest even) for the bf16 precision mode.
#include <bit>
#include <cstddef>
#include <cstdint>

namespace artvs {

inline uint16_t floatToBf16(float x) {
  const uint32_t bits = std::bit_cast<uint32_t>(x);
  if ((bits & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((bits >> 16) | 0x40u);  // quiet NaN
  return static_cast<uint16_t>((bits + 0x7fffu + ((bits >> 16) & 1u)) >> 16);
}
inline float bf16ToFloat(uint16_t x) { return std::bit_cast<float>(static_cast<uint32_t>(x) << 16); }

// n floats -> bf16 (vectorised where the CPU has AVX512-BF16).
void floatsToBf16(const float* in, uint16_t* out, size_t n);

}  // namespace artvs
