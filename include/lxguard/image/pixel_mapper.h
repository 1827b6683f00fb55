// PixelMapper: map_point (raster_map.h) made cheap for per-point loops, with identical results.
//
// map_point divides in 64 bits; the Cortex-A5 has no divide instruction, so each point would
// pay two __aeabi_ldivmod calls (~350 instructions per point measured under qemu-arm). Here
// the divisions become a multiply by a 32-bit reciprocal and one exact correction:
//   n = offset * W (< 2^32), r = floor(2^32 / span), e = (n * r) >> 32;
//   then floor(n / span) - 1 <= e <= floor(n / span) because n * r / 2^32 > n / span - 1,
//   so adding 1 when n - e * span >= span gives floor(n / span) exactly.
// Maps whose span x width does not fit in 32 bits (a CR over ~16 km) fall back to map_point.
// tests/test_pixel_mapper.cpp checks equality with map_point for every mm of several maps.
#pragma once

#include <cstdint>

#include "lxguard/image/raster_map.h"

namespace lxg {

class PixelMapper {
 public:
  constexpr explicit PixelMapper(const RasterMap& m) : map_(m) {
    if (!m.valid()) return;
    const std::uint64_t span_x = static_cast<std::uint64_t>(std::int64_t{m.x_max_mm} - m.x_min_mm);
    const std::uint64_t span_z = static_cast<std::uint64_t>(std::int64_t{m.z_max_mm} - m.z_min_mm);
    if (span_x * m.width > 0xFFFF'FFFFull || span_z * m.height > 0xFFFF'FFFFull) return;
    span_x_ = static_cast<std::uint32_t>(span_x);
    span_z_ = static_cast<std::uint32_t>(span_z);
    recip_x_ = reciprocal(span_x_);
    recip_z_ = reciprocal(span_z_);
    fast_ = true;
  }

  // Exactly map_point(map, x_mm, z_mm, out).
  constexpr bool map(std::int32_t x_mm, std::int32_t z_mm, Pixel* out) const {
    return fast_ ? map_fast(x_mm, z_mm, out) : map_point(map_, x_mm, z_mm, out);
  }

  // True when map_fast may be used (the map is valid and its spans fit). Hot loops test this
  // once and call map_fast, keeping the fallback out of the loop.
  constexpr bool fast() const { return fast_; }
  constexpr const RasterMap& raster_map() const { return map_; }

  // map() for a mapper with fast() true.
  constexpr bool map_fast(std::int32_t x_mm, std::int32_t z_mm, Pixel* out) const {
    const std::int32_t col = col_fast(x_mm);
    const std::int32_t row = row_fast(z_mm);
    if (col < 0 || row < 0) return false;
    out->col = static_cast<std::uint16_t>(col);
    out->row = static_cast<std::uint16_t>(row);
    return true;
  }
  // The column alone (-1 outside the x extent) and the row alone (-1 outside the z extent),
  // for loops that can reject most points on one coordinate. Need fast() true.
  constexpr std::int32_t col_fast(std::int32_t x_mm) const {
    // Unsigned difference: a point below the minimum wraps to a huge offset and fails the
    // single range compare (span < 2^32 is guaranteed by the constructor).
    const std::uint32_t off = static_cast<std::uint32_t>(x_mm) - static_cast<std::uint32_t>(map_.x_min_mm);
    if (off > span_x_) return -1;
    return quotient(off * map_.width, span_x_, recip_x_, map_.width);
  }
  // The pieces of col_fast / row_fast for loops that test the extent and the image border
  // together: the offset into the extent (> span_x() / span_z(): outside), and its pixel
  // floor(offset * size / span) not yet clamped, i.e. width (height) exactly when the offset is
  // the span (the far edge, which col_fast / row_fast clamp onto the last pixel).
  constexpr std::uint32_t x_offset(std::int32_t x_mm) const {
    return static_cast<std::uint32_t>(x_mm) - static_cast<std::uint32_t>(map_.x_min_mm);
  }
  constexpr std::uint32_t z_offset(std::int32_t z_mm) const {
    return static_cast<std::uint32_t>(map_.z_max_mm) - static_cast<std::uint32_t>(z_mm);
  }
  constexpr std::uint32_t span_x() const { return span_x_; }
  constexpr std::uint32_t span_z() const { return span_z_; }
  constexpr std::uint32_t col_unclamped(std::uint32_t x_off) const {
    return floor_div(x_off * map_.width, span_x_, recip_x_);
  }
  constexpr std::uint32_t row_unclamped(std::uint32_t z_off) const {
    return floor_div(z_off * map_.height, span_z_, recip_z_);
  }

  constexpr std::int32_t row_fast(std::int32_t z_mm) const {
    const std::uint32_t off = static_cast<std::uint32_t>(map_.z_max_mm) - static_cast<std::uint32_t>(z_mm);
    if (off > span_z_) return -1;
    return quotient(off * map_.height, span_z_, recip_z_, map_.height);
  }

 private:
  // floor(2^32 / d), or 2^32 - 1 for d == 1: either way n * r / 2^32 > n / d - 1.
  static constexpr std::uint32_t reciprocal(std::uint32_t d) {
    return d == 1 ? 0xFFFF'FFFFu : static_cast<std::uint32_t>((std::uint64_t{1} << 32) / d);
  }
  // min(floor(n / d), limit - 1) for n < 2^32 and r = reciprocal(d).
  // floor(n / d) for n < 2^32 and r = reciprocal(d).
  static constexpr std::uint32_t floor_div(std::uint32_t n, std::uint32_t d, std::uint32_t r) {
    std::uint32_t q = static_cast<std::uint32_t>((std::uint64_t{n} * r) >> 32);
    if (n - q * d >= d) ++q;
    return q;
  }
  // min(floor(n / d), limit - 1).
  static constexpr std::int32_t quotient(std::uint32_t n, std::uint32_t d, std::uint32_t r,
                                         std::uint16_t limit) {
    const std::uint32_t q = floor_div(n, d, r);
    return static_cast<std::int32_t>(q >= limit ? limit - 1u : q);
  }

  RasterMap map_;
  std::uint32_t span_x_ = 0;
  std::uint32_t span_z_ = 0;
  std::uint32_t recip_x_ = 0;
  std::uint32_t recip_z_ = 0;
  bool fast_ = false;
};

}  // namespace lxg
