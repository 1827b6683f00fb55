// The CR-to-pixel mapping shared by the rasteriser and the object measurer, so that "the points
// whose pixel falls inside a box" means the same pixels the image was drawn from.
//
// The image spans the CR's x extent (columns, left = x_min) and z extent (rows, row 0 = z_max,
// the highest point). With the CR box inclusive on both ends:
//   col = floor((x - x_min) * W / (x_max - x_min)), and x == x_max maps to W - 1;
//   row = floor((z_max - z) * H / (z_max - z_min)), and z == z_min maps to H - 1.
// Every point inside the CR therefore lands on exactly one pixel; points outside map to none.
// Integer arithmetic only (64-bit products: 25 m x 256 px fits easily).
#pragma once

#include <cstdint>

namespace lxg {

struct RasterMap {
  std::int32_t x_min_mm = -12500;
  std::int32_t x_max_mm = 12500;
  std::int32_t z_min_mm = -1700;
  std::int32_t z_max_mm = 2300;
  std::uint16_t width = 160;
  std::uint16_t height = 160;

  constexpr bool valid() const {
    return x_max_mm > x_min_mm && z_max_mm > z_min_mm && width > 0 && height > 0;
  }
};

struct Pixel {
  std::uint16_t col;
  std::uint16_t row;
};

// Pixel of (x, z), or false when the point is outside the map's x or z extent (or the map is
// invalid). y is not the map's business: the CR crop handles it.
constexpr bool map_point(const RasterMap& m, std::int32_t x_mm, std::int32_t z_mm, Pixel* out) {
  if (!m.valid() || x_mm < m.x_min_mm || x_mm > m.x_max_mm || z_mm < m.z_min_mm ||
      z_mm > m.z_max_mm)
    return false;
  const std::int64_t span_x = std::int64_t{m.x_max_mm} - m.x_min_mm;
  const std::int64_t span_z = std::int64_t{m.z_max_mm} - m.z_min_mm;
  std::int64_t col = (std::int64_t{x_mm} - m.x_min_mm) * m.width / span_x;
  std::int64_t row = (std::int64_t{m.z_max_mm} - z_mm) * m.height / span_z;
  if (col >= m.width) col = m.width - 1;
  if (row >= m.height) row = m.height - 1;
  out->col = static_cast<std::uint16_t>(col);
  out->row = static_cast<std::uint16_t>(row);
  return true;
}

}  // namespace lxg
