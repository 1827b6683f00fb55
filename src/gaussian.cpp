#include "lxguard/gaussian.h"

#include <cstring>

#include "lxguard/bitimage.h"

namespace lxg {
namespace {

// Blocks b0 .. b1 (inclusive) as a mask.
constexpr std::uint32_t block_range(int b0, int b1) { return (~0u >> (31 - b1)) & (~0u << b0); }

}  // namespace

Status GaussianRows::begin(ConstImageView src, GaussianScratch* scratch) {
  LXG_TRY(check_view(src, "gaussian: bad source image"));
  if (scratch == nullptr) return Status(StatusCode::kInvalidArgument, "gaussian: no scratch");
  src_ = src;
  s_ = scratch;
  next_row_ = 0;
  return Status::ok();
}

// Horizontal pass of source row r into its ring slot; an all-zero row costs only the scan.
void GaussianRows::compute_row(int r) {
  const std::size_t slot = static_cast<std::size_t>(r) & (GaussianScratch::kRing - 1);
  const std::uint8_t* s = src_.row(static_cast<std::size_t>(r));
  const int width = src_.width;
  const int last_block = (width - 1) / kGaussianBlock;

  // H[x] != 0 exactly where a nonzero pixel lies within 5 columns (reflected taps never reach
  // further), so its blocks are those meeting [first - 5, last + 5] of each source block.
  std::uint32_t m = 0;
  std::uint64_t any = 0;  // most rows are empty: one OR pass tells
  int x = 0;
  for (; x + 8 <= width; x += 8) {
    std::uint64_t w;
    std::memcpy(&w, s + x, sizeof w);
    any |= w;
  }
  for (; x < width; ++x) any |= s[x];
  for (int x0 = 0; any != 0 && x0 < width; x0 += kGaussianBlock) {
    const int n = width - x0 < kGaussianBlock ? width - x0 : kGaussianBlock;
    if (n == kGaussianBlock) {
      std::uint64_t w;
      std::memcpy(&w, s + x0, sizeof w);
      if (w == 0) continue;
    }
    int first = -1, last = -1;
    for (int l = 0; l < n; ++l)
      if (s[x0 + l] != 0) {
        if (first < 0) first = x0 + l;
        last = x0 + l;
      }
    if (first < 0) continue;
    const int lo = first - kGaussianRadius < 0 ? 0 : first - kGaussianRadius;
    const int hi = last + kGaussianRadius >= width ? width - 1 : last + kGaussianRadius;
    m |= block_range(lo / kGaussianBlock, hi / kGaussianBlock);
  }
  s_->hmask[slot] = m;
  if (m == 0) return;  // H row all zero: never read

  // The row padded by reflection, P[i] = src[refl(i - 5)], zero past the reflected part.
  std::uint8_t* p = s_->padded;
  std::memcpy(p + kGaussianRadius, s, static_cast<std::size_t>(width));
  for (int i = 0; i < kGaussianRadius; ++i) {
    p[i] = s[reflect101(i - kGaussianRadius, width)];
    p[width + kGaussianRadius + i] = s[reflect101(width + i, width)];
  }
  std::memset(p + width + 2 * kGaussianRadius, 0, GaussianScratch::kPaddedLen - static_cast<std::size_t>(width) - 2 * kGaussianRadius);

  // Blocks outside the mask are written as zeros, so every block of a nonzero row is exact.
  std::uint16_t* h = s_->h[slot];
  for (int b = 0; b <= last_block; ++b) {
    std::uint16_t* hb = h + b * kGaussianBlock;
    if (((m >> b) & 1u) == 0) {
      std::memset(hb, 0, kGaussianBlock * sizeof(std::uint16_t));
      continue;
    }
    const std::uint8_t* pb = p + b * kGaussianBlock;
    std::uint16_t a[kGaussianBlock] = {};
    for (int j = 0; j < kGaussianTaps; ++j)
      for (int l = 0; l < kGaussianBlock; ++l)
        a[l] = static_cast<std::uint16_t>(a[l] + kGaussianKernel[j] * pb[l + j]);
    std::memcpy(hb, a, sizeof a);
  }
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
    const std::uint16_t* row = s_->h[slot];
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
