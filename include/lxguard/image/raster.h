// The XZ projection image of one frame (REFERENCE.md section 2, paper section V.A).
//
// Every point that map_point() (lxguard/image/raster_map.h, the one CR-to-pixel mapping) places on the
// image draws a 5-pixel cross: its pixel and its four 4-neighbours that lie inside the image.
// Each of those pixels gets `colour` added, saturating at 255, so overlapping crosses add up
// (the paper's colour is 34: eight overlaps reach 255). The background is 0.
#pragma once

#include <cstdint>

#include "lxguard/image/image.h"
#include "lxguard/base/point.h"
#include "lxguard/image/raster_map.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg {

struct RasterStats {
  std::uint32_t drawn = 0;    // points that drew a cross
  std::uint32_t outside = 0;  // points outside the map's x or z extent (nothing drawn)
};

// Adds one cross centred on (col, row) to dst; the caller guarantees col < width, row < height.
inline void raster_cross(ImageView dst, std::uint16_t col, std::uint16_t row, std::uint8_t colour) {
  auto add = [colour](std::uint8_t* p) {
    const unsigned s = static_cast<unsigned>(*p) + colour;
    *p = static_cast<std::uint8_t>(s > 255u ? 255u : s);
  };
  std::uint8_t* c = dst.row(row) + col;
  add(c);
  if (col > 0) add(c - 1);
  if (col + 1u < dst.width) add(c + 1);
  if (row > 0) add(c - dst.stride);
  if (row + 1u < dst.height) add(c + dst.stride);
}

// Clears dst and draws every point of `points` (x_mm and z_mm; y is the CR crop's business).
// dst must be map.width x map.height (1 x 1 up to kMaxImageWidth x kMaxImageHeight) and the map
// valid, else kInvalidArgument and dst is untouched. `stats` may be null.
Status raster_points(Span<const Point> points, const RasterMap& map, std::uint8_t colour,
                     ImageView dst, RasterStats* stats = nullptr);
// The same from XyzPoints (a frame packed to x, y, z: pipeline.h).
Status raster_points(Span<const XyzPoint> points, const RasterMap& map, std::uint8_t colour,
                     ImageView dst, RasterStats* stats = nullptr);

}  // namespace lxg
