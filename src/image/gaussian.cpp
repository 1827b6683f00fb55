#include "lxguard/image/gaussian.h"

#include <cstring>

#include "lxguard/image/bitimage.h"

namespace lxg {
namespace {

// Blocks b0 .. b1 (inclusive) as a mask.
constexpr std::uint32_t block_range(int b0, int b1) { return (~0u >> (31 - b1)) & (~0u << b0); }

// Adds pixel value v at (padded) column q to the horizontal sums of columns q-5 .. q+5.
// (H <= 65280, so u16 never wraps for columns inside the row.)
inline void scatter(std::uint16_t* h, int q, std::uint32_t v) {
  std::uint16_t* d = h + q - kGaussianRadius;
#pragma GCC unroll 11
  for (int k = 0; k < kGaussianTaps; ++k) d[k] = static_cast<std::uint16_t>(d[k] + kGaussianKernel[k] * v);
}

}  // namespace

Status GaussianRows::begin(ConstImageView src, GaussianScratch* scratch) {
  LXG_TRY(check_view(src, "gaussian: bad source image"));
  if (scratch == nullptr) return Status(StatusCode::kInvalidArgument, "gaussian: no scratch");
  src_ = src;
  s_ = scratch;
  next_row_ = 0;
  return Status::ok();
}

// Calls f(offset) for each nonzero byte of the 8 bytes at p, in order (byte k of a little-endian
// word is bits 8k..8k+7; two 32-bit halves, as the Cortex-A5 has no 64-bit count-zeros).
template <typename F>
inline void for_each_nonzero_byte(const std::uint8_t* p, F&& f) {
  for (int half = 0; half < 2; ++half) {
    std::uint32_t w;
    std::memcpy(&w, p + 4 * half, sizeof w);
    while (w != 0) {
      const int k = __builtin_ctz(w) >> 3;
      f(4 * half + k);
      w &= ~(0xFFu << (8 * k));
    }
  }
}

// Horizontal pass of source row r into its ring slot; an all-zero row costs only the scan.
// H[x] != 0 exactly where a nonzero pixel lies within 5 columns (reflected taps never reach
// further), so the row's mask is the blocks meeting [first - 5, last + 5] of each source block;
// only those are cleared and only nonzero pixels are scattered (a few hundred per frame). Whole
// blocks are scanned a word at a time: no test per zero pixel.
void GaussianRows::compute_row(int r) {
  const std::size_t slot = static_cast<std::size_t>(r) & (GaussianScratch::kRing - 1);
  const std::uint8_t* s = src_.row(static_cast<std::size_t>(r));
  const int width = src_.width;

  std::uint32_t m = 0;
  const auto mark = [&](int first, int last) {
    const int lo = first - kGaussianRadius < 0 ? 0 : first - kGaussianRadius;
    const int hi = last + kGaussianRadius >= width ? width - 1 : last + kGaussianRadius;
    m |= block_range(lo / kGaussianBlock, hi / kGaussianBlock);
  };
  int x0 = 0;
  for (; x0 + kGaussianBlock <= width; x0 += kGaussianBlock) {
    std::uint32_t lo, hi;
    std::memcpy(&lo, s + x0, sizeof lo);
    std::memcpy(&hi, s + x0 + 4, sizeof hi);
    if ((lo | hi) == 0) continue;
    const int first = lo ? __builtin_ctz(lo) >> 3 : 4 + (__builtin_ctz(hi) >> 3);
    const int last = hi ? 7 - (__builtin_clz(hi) >> 3) : 3 - (__builtin_clz(lo) >> 3);
    mark(x0 + first, x0 + last);
  }
  if (x0 < width) {  // a last block narrower than 8
    int first = -1, last = -1;
    for (int x = x0; x < width; ++x)
      if (s[x] != 0) {
        if (first < 0) first = x;
        last = x;
      }
    if (first >= 0) mark(first, last);
  }
  s_->hmask[slot] = m;
  if (m == 0) return;  // H row all zero: never read

  std::uint16_t* h = s_->h[slot] + GaussianScratch::kSpill;  // h[x] = H[x], spill both sides
  // The spill is never read, but is cleared so that no accumulation starts from stale memory.
  std::memset(s_->h[slot], 0, GaussianScratch::kSpill * sizeof(std::uint16_t));
  std::memset(h + width, 0, GaussianScratch::kSpill * sizeof(std::uint16_t));
  for (std::uint32_t bm = m; bm != 0; bm &= bm - 1)
    std::memset(h + __builtin_ctz(bm) * kGaussianBlock, 0, kGaussianBlock * sizeof(std::uint16_t));
  for (std::uint32_t bm = m; bm != 0; bm &= bm - 1) {
    const int b0 = __builtin_ctz(bm) * kGaussianBlock;
    if (b0 + kGaussianBlock <= width) {
      for_each_nonzero_byte(s + b0, [&](int k) { scatter(h, b0 + k, s[b0 + k]); });
    } else {
      for (int c = b0; c < width; ++c)
        if (s[c] != 0) scatter(h, c, s[c]);
    }
  }
  // The reflected copies a gather would read beyond either edge, scattered from where they sit.
  for (int q = -kGaussianRadius; q < 0; ++q)
    if (const std::uint8_t v = s[reflect101(q, width)]; v != 0) scatter(h, q, v);
  for (int q = width; q < width + kGaussianRadius; ++q)
    if (const std::uint8_t v = s[reflect101(q, width)]; v != 0) scatter(h, q, v);
}

const GaussianTaps& GaussianRows::taps(int y) {
  const int height = src_.height;
  const int last = y + kGaussianRadius < height ? y + kGaussianRadius : height - 1;
  while (next_row_ <= last) compute_row(next_row_++);

  GaussianTaps& t = taps_;
  t.count = 0;
  t.any = 0;
  const bool interior = y >= kGaussianRadius && y + kGaussianRadius < height;
  for (int i = 0; i < kGaussianTaps; ++i) {
    const int r = interior ? y + i - kGaussianRadius : reflect101(y + i - kGaussianRadius, height);
    const std::size_t slot = static_cast<std::size_t>(r) & (GaussianScratch::kRing - 1);
    const std::uint32_t mask = s_->hmask[slot];
    if (mask == 0) continue;
    const std::uint16_t* row = s_->h[slot] + GaussianScratch::kSpill;
    int k = interior ? t.count : 0;  // rows repeat only under reflection
    while (k < t.count && t.row[k] != row) ++k;
    if (k < t.count) {
      t.weight[k] += kGaussianKernel[i];
      continue;
    }
    t.row[t.count] = row;
    t.mask[t.count] = mask;
    t.weight[t.count] = kGaussianKernel[i];
    ++t.count;
    t.any |= mask;
  }
  return t;
}

Status gaussian11(ConstImageView src, ImageView dst, GaussianScratch* scratch) {
  LXG_TRY(check_view(dst, "gaussian: bad destination image"));
  if (dst.width != src.width || dst.height != src.height)
    return Status(StatusCode::kInvalidArgument, "gaussian: source and destination sizes differ");
  GaussianRows rows;
  LXG_TRY(rows.begin(src, scratch));
  const unsigned width = src.width;
  for (int y = 0; y < src.height; ++y) {
    const GaussianTaps& t = rows.taps(y);
    std::uint8_t* d = dst.row(static_cast<std::size_t>(y));
    std::memset(d, 0, width);
    GaussianRows::vertical(t, scratch->acc);
    GaussianRows::for_each_block(t.any, [&](unsigned x) {
      const std::uint32_t* acc = scratch->acc + x;
      const unsigned n = width - x < kGaussianBlock ? width - x : kGaussianBlock;
      for (unsigned l = 0; l < n; ++l) d[x + l] = static_cast<std::uint8_t>((acc[l] + 32768u) >> 16);
    });
  }
  return Status::ok();
}

}  // namespace lxg
