#include "lxguard/image/band.h"

#include <cstring>

namespace lxg {
namespace {

Status check_same(ConstImageView a, ConstImageView b, const char* reason) {
  LXG_TRY(check_view(a, reason));
  LXG_TRY(check_view(b, reason));
  if (a.width != b.width || a.height != b.height) return Status(StatusCode::kInvalidArgument, reason);
  return Status::ok();
}

// Bit l = v[l] < lo[l] || v[l] > hi[l] for the 8 lanes of a block, as bytes then packed
// (branch-free, like imageops' lanes).
inline std::uint32_t band_lanes(const std::uint8_t v[kGaussianBlock], const std::uint8_t* lo,
                                const std::uint8_t* hi) {
  std::uint8_t set[kGaussianBlock];
LXG_LANE_LOOP
  for (int l = 0; l < kGaussianBlock; ++l)
    set[l] = static_cast<std::uint8_t>((v[l] < lo[l]) | (v[l] > hi[l]));
  return pack_lane_bytes(set);
}

// The same from the vertical sums of gaussian.h (rounded to the smoothed value) for the n <= 8
// lanes that exist: the band rows are never read past their end.
inline std::uint32_t band_block(const std::uint32_t acc[kGaussianBlock], const std::uint8_t* lo,
                                const std::uint8_t* hi, unsigned n) {
  std::uint8_t v[kGaussianBlock];
LXG_LANE_LOOP
  for (int l = 0; l < kGaussianBlock; ++l) v[l] = static_cast<std::uint8_t>((acc[l] + 32768u) >> 16);
  if (n == kGaussianBlock) return band_lanes(v, lo, hi);
  std::uint8_t plo[kGaussianBlock] = {}, phi[kGaussianBlock] = {};
  std::memcpy(plo, lo, n);
  std::memcpy(phi, hi, n);
  return band_lanes(v, plo, phi) & ((1u << n) - 1u);
}

}  // namespace

Status band_bits(ConstImageView src, ConstImageView lower, ConstImageView upper, BitImage* dst) {
  LXG_TRY(check_same(src, lower, "band_bits: bad or mismatched images"));
  LXG_TRY(check_same(src, upper, "band_bits: bad or mismatched images"));
  LXG_TRY(bit_image_reset(dst, src.width, src.height));
  for (std::size_t y = 0; y < src.height; ++y) {
    const std::uint8_t* s = src.row(y);
    const std::uint8_t* lo = lower.row(y);
    const std::uint8_t* hi = upper.row(y);
    std::uint32_t* d = dst->row(y);
    for (std::size_t x = 0; x < src.width; ++x)
      d[x >> 5] |= static_cast<std::uint32_t>((s[x] < lo[x]) | (s[x] > hi[x])) << (x & 31);
  }
  return Status::ok();
}

Status gaussian_band_bits(ConstImageView raw, ConstImageView lower, ConstImageView upper,
                          const BitImage& lower_nonzero, BitImage* dst, GaussianScratch* scratch) {
  LXG_TRY(check_same(raw, lower, "gaussian_band_bits: bad or mismatched images"));
  LXG_TRY(check_same(raw, upper, "gaussian_band_bits: bad or mismatched images"));
  if (lower_nonzero.width != raw.width || lower_nonzero.height != raw.height)
    return Status(StatusCode::kInvalidArgument, "gaussian_band_bits: lower mask size differs");
  if (dst == nullptr) return Status(StatusCode::kInvalidArgument, "gaussian_band_bits: no output");
  return gaussian_test_bits(raw, lower_nonzero, dst, scratch,
                            [&](const std::uint32_t* acc, int y, unsigned x, unsigned n) {
    const std::size_t row = static_cast<std::size_t>(y);
    return band_block(acc, lower.row(row) + x, upper.row(row) + x, n);
  });
}

}  // namespace lxg
