#include "lxguard/image/imageops.h"

#include <cstring>

namespace lxg {
namespace {

inline std::uint8_t absdiff_u8(std::uint8_t a, std::uint8_t b) {
  return static_cast<std::uint8_t>(a > b ? a - b : b - a);
}
inline std::uint8_t binary(bool set) { return static_cast<std::uint8_t>(set ? 255u : 0u); }

bool same_size(ConstImageView a, ConstImageView b) {
  return a.width == b.width && a.height == b.height;
}

Status check_pair(ConstImageView a, ConstImageView b, const char* reason) {
  LXG_TRY(check_view(a, reason));
  LXG_TRY(check_view(b, reason));
  if (!same_size(a, b)) return Status(StatusCode::kInvalidArgument, reason);
  return Status::ok();
}

// Bit l of the result: |round(V[l]) - background[l]| > t, for the 8 lanes of a block (V the
// vertical sums of gaussian.h). Lanes are computed as bytes with max - min for the difference
// (branch-free; compilers vectorise it), then packed (gaussian.h).
inline std::uint32_t lane_bits(const std::uint32_t v[kGaussianBlock], const std::uint8_t* bg,
                               std::uint8_t t) {
  std::uint8_t g[kGaussianBlock], set[kGaussianBlock];
LXG_LANE_LOOP
  for (int l = 0; l < kGaussianBlock; ++l) g[l] = static_cast<std::uint8_t>((v[l] + 32768u) >> 16);
LXG_LANE_LOOP
  for (int l = 0; l < kGaussianBlock; ++l) {
    const std::uint8_t hi = g[l] > bg[l] ? g[l] : bg[l], lo = g[l] > bg[l] ? bg[l] : g[l];
    set[l] = static_cast<std::uint8_t>(static_cast<std::uint8_t>(hi - lo) > t);
  }
  return pack_lane_bytes(set);
}

// The same for the n <= 8 lanes of a block that exist (the last block of a row may be partial:
// the background row is never read past its end).
inline std::uint32_t block_bits(const std::uint32_t v[kGaussianBlock], const std::uint8_t* bg,
                                unsigned n, std::uint8_t t) {
  if (n == kGaussianBlock) return lane_bits(v, bg, t);
  std::uint8_t part[kGaussianBlock] = {};
  std::memcpy(part, bg, n);
  return lane_bits(v, part, t) & ((1u << n) - 1u);
}

}  // namespace

// dst[x] = f(a[x], b[x]) over same-sized views (b == a for the one-input kernels).
template <typename F>
Status pixelwise(ConstImageView a, ConstImageView b, ImageView dst, const char* reason, F f) {
  LXG_TRY(check_pair(a, b, reason));
  LXG_TRY(check_pair(a, dst, reason));
  for (std::size_t y = 0; y < a.height; ++y) {
    const std::uint8_t* pa = a.row(y);
    const std::uint8_t* pb = b.row(y);
    std::uint8_t* d = dst.row(y);
    for (std::size_t x = 0; x < a.width; ++x) d[x] = f(pa[x], pb[x]);
  }
  return Status::ok();
}

Status absdiff(ConstImageView a, ConstImageView b, ImageView dst) {
  return pixelwise(a, b, dst, "absdiff: bad or mismatched images", absdiff_u8);
}

Status threshold(ConstImageView src, std::uint8_t t, ImageView dst) {
  return pixelwise(src, src, dst, "threshold: bad or mismatched images",
                   [t](std::uint8_t v, std::uint8_t) { return binary(v > t); });
}

Status absdiff_threshold(ConstImageView a, ConstImageView b, std::uint8_t t, ImageView dst) {
  return pixelwise(a, b, dst, "absdiff_threshold: bad or mismatched images",
                   [t](std::uint8_t u, std::uint8_t v) { return binary(absdiff_u8(u, v) > t); });
}

Status threshold_bits(ConstImageView src, std::uint8_t t, BitImage* dst) {
  return pack_bits_above(src, t, dst);
}

Status gaussian_absdiff_threshold(ConstImageView raw, ConstImageView background_smoothed,
                                  std::uint8_t t, ImageView dst, GaussianScratch* scratch) {
  LXG_TRY(check_pair(raw, background_smoothed,
                     "gaussian_absdiff_threshold: bad or mismatched input images"));
  LXG_TRY(check_pair(raw, dst, "gaussian_absdiff_threshold: bad or mismatched destination"));
  GaussianRows rows;
  LXG_TRY(rows.begin(raw, scratch));
  const unsigned width = raw.width;
  for (int y = 0; y < raw.height; ++y) {
    const GaussianTaps& tp = rows.taps(y);
    const std::uint8_t* bg = background_smoothed.row(static_cast<std::size_t>(y));
    std::uint8_t* d = dst.row(static_cast<std::size_t>(y));
    for (unsigned x = 0; x < width; ++x) d[x] = binary(bg[x] > t);  // smoothed frame 0 here
    GaussianRows::vertical(tp, scratch->acc);
    GaussianRows::for_each_block(tp.any, [&](unsigned x) {
      const std::uint32_t* acc = scratch->acc + x;
      const unsigned n = width - x < kGaussianBlock ? width - x : kGaussianBlock;
      const std::uint32_t bits = block_bits(acc, bg + x, n, t);
      for (unsigned l = 0; l < n; ++l) d[x + l] = binary((bits >> l) & 1u);
    });
  }
  return Status::ok();
}

Status gaussian_absdiff_threshold_bits(ConstImageView raw, ConstImageView background_smoothed,
                                       const BitImage& background_above_t, std::uint8_t t,
                                       BitImage* dst, GaussianScratch* scratch) {
  LXG_TRY(check_pair(raw, background_smoothed,
                     "gaussian_absdiff_threshold: bad or mismatched input images"));
  if (background_above_t.width != raw.width || background_above_t.height != raw.height)
    return Status(StatusCode::kInvalidArgument,
                  "gaussian_absdiff_threshold: background mask size differs");
  if (dst == nullptr) return Status(StatusCode::kInvalidArgument, "gaussian_absdiff_threshold: no output");
  return gaussian_test_bits(raw, background_above_t, dst, scratch,
                            [&](const std::uint32_t* acc, int y, unsigned x, unsigned n) {
    return block_bits(acc, background_smoothed.row(static_cast<std::size_t>(y)) + x, n, t);
  });
}

}  // namespace lxg
