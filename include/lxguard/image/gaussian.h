// 11 x 11 Gaussian smoothing, bit-exact to cv::GaussianBlur(src, dst, Size(11, 11), 0) on CV_8U
// (OpenCV 4.x, whose 8-bit path is exact integer arithmetic; REFERENCE.md section 3):
//   K = [2, 7, 17, 31, 45, 52, 45, 31, 17, 7, 2] (sigma 2.0 in 8 fractional bits, sum 256),
//   H[y][x] = sum_j K[j] src[y][refl(x + j - 5)]        exact, <= 65280 (u16)
//   V[y][x] = sum_i K[i] H[refl(y + i - 5)][x]          exact, <= 16711680 (u32)
//   dst = (V + 32768) >> 16                              round half up, never above 255
// with BORDER_REFLECT_101 (refl(-p) = p, refl(n - 1 + p) = n - 1 - p, repeated for tiny images,
// everything to 0 when n == 1: a dimension of size 1 gets the weight 256 on its only pixel).
//
// Sparse by construction, and still exact: reflection never moves a tap further than 5 pixels
// from the output (the fold is 1-Lipschitz), so V[y][x] != 0 only where a nonzero source pixel
// lies within 5 rows and 5 columns. The horizontal pass computes only the 8-column blocks that
// can be nonzero, by scattering only the nonzero pixels, and skips all-zero rows; the vertical
// pass adds only the nonzero 8-column blocks of each tap row (fixed lanes, which compilers
// vectorise), and output blocks with no nonzero tap are written without arithmetic. A frame of
// a few hundred lidar points costs a fraction of a dense pass.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/image.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/status.h"

// Fixed 8-lane loops: left to the vectoriser where the target has SIMD, unrolled where it has
// none (the SAMA5D3 has no NEON). Unrolling first would hide the loop from the vectoriser.
#if defined(__SSE2__) || defined(__ARM_NEON)
#define LXG_LANE_LOOP
#else
#define LXG_LANE_LOOP _Pragma("GCC unroll 8")
#endif

namespace lxg {

inline constexpr int kGaussianRadius = 5;
inline constexpr int kGaussianTaps = 2 * kGaussianRadius + 1;
inline constexpr std::uint16_t kGaussianKernel[kGaussianTaps] = {2,  7,  17, 31, 45, 52,
                                                                  45, 31, 17, 7,  2};
inline constexpr int kGaussianBlock = 8;  // columns per block of the sparse passes' masks
inline constexpr std::size_t kGaussianBlocks = (kMaxImageWidth + kGaussianBlock - 1) / kGaussianBlock;
static_assert(kGaussianBlocks <= 32, "one 32-bit block mask per row");
static_assert(255u * 256u <= 0xFFFFu, "horizontal sums fit u16");
static_assert(255u * 256u * 256u + 32768u <= 0xFFFFFFFFu, "vertical sums fit u32");

// BORDER_REFLECT_101 index into [0, n) (OpenCV's borderInterpolate).
constexpr int reflect101(int p, int n) {
  if (n == 1) return 0;
  while (p < 0 || p >= n) p = p < 0 ? -p : 2 * (n - 1) - p;
  return p;
}

// Caller-owned working memory (about 10 KB): a ring of horizontal-pass rows. One per concurrent
// caller; nothing is kept between calls.
struct GaussianScratch {
  static constexpr std::size_t kRing = 16;  // > 11 rows live at once; power of two
  static constexpr std::size_t kRowLen = kGaussianBlocks * kGaussianBlock;
  static constexpr std::size_t kSpill = 16;  // the scatter writes up to 10 columns past either end
  // H rows (row r in slot r % kRing) at index kSpill + x. Only the blocks in a row's mask hold
  // its values; everything else is stale and never read.
  std::uint16_t h[kRing][kSpill + kRowLen + kSpill];
  std::uint32_t hmask[kRing];  // nonzero blocks of each slot's row; 0 = row all zero
  std::uint32_t acc[kRowLen];  // V of the output row being produced
};

// The vertical taps of one output row: distinct source rows of the horizontal pass with their
// summed weights (rows repeat near the borders of small images), and their block masks.
struct GaussianTaps {
  const std::uint16_t* row[kGaussianTaps];  // H values, index 0 = column 0
  std::uint32_t mask[kGaussianTaps];
  std::uint16_t weight[kGaussianTaps];  // <= 256
  int count = 0;
  std::uint32_t any = 0;  // OR of the masks: the blocks of this output row that may be nonzero
};

// Drives the two passes row by row. Usage: begin(), then for y = 0 .. height-1 in order:
// taps(y), vertical(taps, scratch->acc); then acc holds V of the blocks set in taps.any
// (columns past the width hold garbage), and every other column has V == 0 exactly. Output row
// y may overwrite source row y: source rows are read at most 5 ahead of the row being produced,
// and each only once.
class GaussianRows {
 public:
  Status begin(ConstImageView src, GaussianScratch* scratch);
  const GaussianTaps& taps(int y);

  // acc[x] = V[y][x] for every column of the blocks in t.any (other entries untouched).
  // Tap-major: each tap row adds only its own nonzero blocks (a zero block would add nothing),
  // 8 fixed lanes at a time: a 16 x 16 -> 32 bit product that compilers vectorise, or unroll
  // into load, multiply-accumulate, store where there is no SIMD.
  static inline void vertical(const GaussianTaps& t, std::uint32_t* acc) {
    for (std::uint32_t bm = t.any; bm != 0; bm &= bm - 1) {
      std::uint32_t* a = acc + __builtin_ctz(bm) * kGaussianBlock;
LXG_LANE_LOOP
      for (int l = 0; l < kGaussianBlock; ++l) a[l] = 0;
    }
    for (int i = 0; i < t.count; ++i) {
      const std::uint16_t w = t.weight[i];
      for (std::uint32_t bm = t.mask[i]; bm != 0; bm &= bm - 1) {
        const int x = __builtin_ctz(bm) * kGaussianBlock;
        const std::uint16_t* h = t.row[i] + x;
        std::uint32_t* a = acc + x;
LXG_LANE_LOOP
        for (int l = 0; l < kGaussianBlock; ++l) a[l] += static_cast<std::uint32_t>(w) * h[l];
      }
    }
  }
  // Calls f(x) with the first column of each block set in `blocks`, left to right.
  template <typename F>
  static inline void for_each_block(std::uint32_t blocks, F&& f) {
    for (; blocks != 0; blocks &= blocks - 1)
      f(static_cast<unsigned>(__builtin_ctz(blocks)) * kGaussianBlock);
  }

 private:
  void compute_row(int r);

  ConstImageView src_;
  GaussianScratch* s_ = nullptr;
  int next_row_ = 0;  // next source row whose horizontal pass is still to do
  GaussianTaps taps_;
};

// dst = GaussianBlur(src, 11x11, sigma 0). Same size, 1x1 .. the compile-time max; dst may be
// src itself (the very same view), but no other overlap.
Status gaussian11(ConstImageView src, ImageView dst, GaussianScratch* scratch);

// Packs 8 lane bytes of 0/1 into bits 0..7 (lane l -> bit l): the multiplier moves byte k's low
// bit to bit 56 + k, and no two partial products land on the same bit.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "byte k of the lanes is bits 8k..8k+7");
inline std::uint32_t pack_lane_bytes(const std::uint8_t set[kGaussianBlock]) {
  std::uint64_t lanes;
  __builtin_memcpy(&lanes, set, sizeof lanes);
  return static_cast<std::uint32_t>((lanes * 0x0102040810204080ull) >> 56);
}

// The fused pass "smooth raw, then test each pixel" into bits, sparse (imageops.h, band.h): row y
// of dst starts as row y of `empty` (the answer wherever the smoothed frame is zero), then each
// block that may be nonzero takes test(acc, y, x, n): the bits of its n <= 8 lanes, from the
// vertical sums acc[0..8) of columns x.. of row y. Sizes are the caller's to check (raw's).
template <typename Test>
Status gaussian_test_bits(ConstImageView raw, const BitImage& empty, BitImage* dst,
                          GaussianScratch* scratch, Test&& test) {
  GaussianRows rows;
  LXG_TRY(rows.begin(raw, scratch));
  dst->width = raw.width;
  dst->height = raw.height;
  const unsigned width = raw.width;
  const std::size_t nwords = bit_words_per_row(width);
  for (int y = 0; y < raw.height; ++y) {
    const GaussianTaps& tp = rows.taps(y);
    std::uint32_t* d = dst->row(static_cast<std::size_t>(y));
    __builtin_memcpy(d, empty.row(static_cast<std::size_t>(y)), nwords * 4);
    GaussianRows::vertical(tp, scratch->acc);
    GaussianRows::for_each_block(tp.any, [&](unsigned x) {
      const unsigned n = width - x < kGaussianBlock ? width - x : kGaussianBlock;
      const std::uint32_t bits = test(scratch->acc + x, y, x, n);
      const unsigned shift = x & 31u;  // a block is one byte of a row word
      d[x >> 5] = (d[x >> 5] & ~(0xFFu << shift)) | (bits << shift);
    });
  }
  return Status::ok();
}

}  // namespace lxg
