// Fixed-point helpers: rounding shifts, saturation, Q formats, explicit little-endian reads.
//
// Conventions: a value's unit or Q format is in its name (`_mm`, `_q15`, `_q30`). Rounding is
// written out: round_shift(v, s) = floor((v + 2^(s-1)) / 2^s), i.e. round half up, the same
// rule OpenCV uses for its fixed-point paths ((v + 32768) >> 16).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace lxg {

// Q formats used across the core.
inline constexpr int kQ15 = 15;
inline constexpr int kQ30 = 30;
inline constexpr std::int32_t kOneQ15 = 1 << kQ15;
inline constexpr std::int32_t kOneQ30 = 1 << kQ30;

// Arithmetic shift right by `shift` with round half up (towards +inf on ties).
// Valid for negative values too (arithmetic shift is defined in C++20).
constexpr std::int32_t round_shift(std::int32_t v, int shift) {
  return shift <= 0 ? v : static_cast<std::int32_t>((static_cast<std::int64_t>(v) + (std::int64_t{1} << (shift - 1))) >> shift);
}
constexpr std::int64_t round_shift(std::int64_t v, int shift) {
  return shift <= 0 ? v : (v + (std::int64_t{1} << (shift - 1))) >> shift;
}
constexpr std::uint32_t round_shift_u(std::uint32_t v, int shift) {
  return shift <= 0 ? v : static_cast<std::uint32_t>((static_cast<std::uint64_t>(v) + (std::uint64_t{1} << (shift - 1))) >> shift);
}

// Round half away from zero, for symmetric results on signed geometry (x and -x round alike).
constexpr std::int64_t round_shift_symmetric(std::int64_t v, int shift) {
  if (shift <= 0) return v;
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  return v >= 0 ? (v + half) >> shift : -((-v + half) >> shift);
}

template <typename To, typename From>
constexpr To saturate_cast(From v) {
  using L = std::numeric_limits<To>;
  if constexpr (std::numeric_limits<From>::is_signed && !L::is_signed) {
    if (v < 0) return 0;
  }
  if constexpr (std::numeric_limits<From>::is_signed && L::is_signed) {
    if (static_cast<std::int64_t>(v) < static_cast<std::int64_t>(L::min())) return L::min();
  }
  if (static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(L::max()) && v > 0) return L::max();
  return static_cast<To>(v);
}

// a + b clamped to 255.
constexpr std::uint8_t sat_add_u8(std::uint8_t a, std::uint8_t b) {
  const unsigned s = static_cast<unsigned>(a) + b;
  return static_cast<std::uint8_t>(s > 255u ? 255u : s);
}

// Q15 x Q15 -> Q15 with rounding; saturates the single overflow case (-1 x -1).
constexpr std::int16_t mul_q15(std::int16_t a, std::int16_t b) {
  const std::int32_t p = round_shift(static_cast<std::int32_t>(a) * b, kQ15);
  return saturate_cast<std::int16_t>(p);
}

// Quotient rounded half away from zero (x and -x round alike: centroids, velocities); den > 0.
constexpr std::int64_t div_round(std::int64_t num, std::int64_t den) {
  return num >= 0 ? (2 * num + den) / (2 * den) : -((-2 * num + den) / (2 * den));
}

// Explicit little-endian loads and stores: packets are read byte by byte, never by casting
// packed structs (alignment and endianness are then the compiler's problem, not ours).
constexpr std::uint16_t load_le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint32_t load_le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
constexpr std::uint16_t load_be16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
constexpr std::uint32_t load_be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | static_cast<std::uint32_t>(p[3]);
}
constexpr void store_le16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void store_le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
constexpr void store_be16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
constexpr void store_be32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}

// floor(sqrt(v)) for v >= 0, bit by bit (no floating point in the device core).
constexpr std::uint64_t isqrt(std::uint64_t v) {
  if (v == 0) return 0;
  std::uint64_t root = 0;
  // Start at the highest even bit position not above v's top bit.
  std::uint64_t bit = std::uint64_t{1} << ((63 - std::countl_zero(v)) & ~1);
  while (bit != 0) {
    if (v >= root + bit) {
      v -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return root;
}
static_assert(isqrt(0) == 0 && isqrt(15) == 3 && isqrt(16) == 4 && isqrt(3'000'000'000'000) == 1'732'050);

// sqrt rounded to the nearest integer: s = floor(sqrt(v)) rounds up when v > s^2 + s.
constexpr std::uint64_t isqrt_round(std::uint64_t v) {
  const std::uint64_t s = isqrt(v);
  return v > s * s + s ? s + 1 : s;
}

}  // namespace lxg
