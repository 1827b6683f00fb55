// BitImage: a binary image packed one bit per pixel, the form the detection chain keeps its
// threshold and dilation results in (a 160 x 160 mask is 3.2 KB and a row is five words).
//
// Layout: row y is words[y][0 .. words_per_row(width)); pixel x is bit (x % 32) of word x / 32
// (least significant bit = leftmost pixel). Invariant every producer keeps and every consumer
// may rely on: bits at x >= width in the used words are zero. Words past words_per_row(width)
// are never read.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/image/image.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/status.h"

namespace lxg {

inline constexpr std::size_t kBitWordsPerRow = (kMaxImageWidth + 31) / 32;

constexpr std::size_t bit_words_per_row(std::size_t width) { return (width + 31) / 32; }

struct BitImage {
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::uint32_t words[kMaxImageHeight][kBitWordsPerRow]{};

  std::uint32_t* row(std::size_t y) { return words[y]; }
  const std::uint32_t* row(std::size_t y) const { return words[y]; }
  bool get(std::size_t x, std::size_t y) const { return (words[y][x >> 5] >> (x & 31)) & 1u; }
};

// Checks a view's geometry: non-null, 1 x 1 .. kMaxImageWidth x kMaxImageHeight, stride >= width.
// Returns kInvalidArgument with `reason` (a static string naming the argument) when it is not.
Status check_view(ConstImageView v, const char* reason);

// Sets size and zeroes the used words. Fails (kOutOfRange) outside 1x1 .. the compile-time max.
Status bit_image_reset(BitImage* img, std::uint16_t width, std::uint16_t height);

// Pixels above t become 1 (threshold's bit form).
Status pack_bits_above(ConstImageView src, std::uint8_t t, BitImage* dst);
// Nonzero pixels become 1 (findContours' and dilate's view of a binary image).
inline Status pack_bits(ConstImageView src, BitImage* dst) { return pack_bits_above(src, 0, dst); }
// 1 becomes 255, 0 stays 0 (threshold's output values). dst must have the same size.
Status unpack_bits(const BitImage& src, ImageView dst);

// Mask of the valid bits of word `w` of a row of `width` pixels.
constexpr std::uint32_t bit_row_tail_mask(std::size_t width, std::size_t w) {
  const std::size_t first = w * 32;
  if (first + 32 <= width) return ~0u;
  if (first >= width) return 0u;
  return (1u << (width - first)) - 1u;
}

// First set bit at or after x in a row of `width` pixels, or `width` when there is none.
inline std::size_t bit_row_next_set(const std::uint32_t* row, std::size_t width, std::size_t x) {
  const std::size_t nwords = bit_words_per_row(width);
  if (x >= width) return width;
  std::size_t w = x >> 5;
  std::uint32_t bits = row[w] & (~0u << (x & 31));
  while (bits == 0) {
    if (++w >= nwords) return width;
    bits = row[w];
  }
  return w * 32 + static_cast<std::size_t>(__builtin_ctz(bits));
}

// First clear bit at or after x, or `width` when the row is set up to its end. Relies on the
// invariant (bits past width are clear).
inline std::size_t bit_row_next_clear(const std::uint32_t* row, std::size_t width, std::size_t x) {
  const std::size_t nwords = bit_words_per_row(width);
  if (x >= width) return width;
  std::size_t w = x >> 5;
  std::uint32_t bits = ~row[w] & (~0u << (x & 31));
  while (bits == 0) {
    if (++w >= nwords) return width;
    bits = ~row[w];
  }
  const std::size_t c = w * 32 + static_cast<std::size_t>(__builtin_ctz(bits));
  return c < width ? c : width;
}

// Calls f(x0, x1) for each run of set bits, x1 inclusive, left to right.
template <typename F>
inline void for_each_bit_run(const std::uint32_t* row, std::size_t width, F&& f) {
  std::size_t x = bit_row_next_set(row, width, 0);
  while (x < width) {
    const std::size_t end = bit_row_next_clear(row, width, x);
    f(x, end - 1);
    x = bit_row_next_set(row, width, end);
  }
}

// Sets bits [x0, x1] (inclusive, x1 < row capacity) of a row.
inline void bit_row_set_range(std::uint32_t* row, std::size_t x0, std::size_t x1) {
  const std::size_t w0 = x0 >> 5, w1 = x1 >> 5;
  const std::uint32_t lo = ~0u << (x0 & 31);
  const std::uint32_t hi = ~0u >> (31 - (x1 & 31));
  if (w0 == w1) {
    row[w0] |= lo & hi;
    return;
  }
  row[w0] |= lo;
  for (std::size_t w = w0 + 1; w < w1; ++w) row[w] = ~0u;
  row[w1] |= hi;
}

}  // namespace lxg
