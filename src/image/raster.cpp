#include "lxguard/image/raster.h"

#include <cstring>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/pixel_mapper.h"

namespace lxg {
namespace {

// One body for both point forms (they read x_mm and z_mm alike).
template <typename P>
Status raster_points_of(Span<const P> points, const RasterMap& map, std::uint8_t colour, ImageView dst,
                        RasterStats* stats) {
  LXG_TRY(check_view(dst, "raster: bad destination image"));
  if (!map.valid()) return Status(StatusCode::kInvalidArgument, "raster: invalid raster map");
  if (dst.width != map.width || dst.height != map.height)
    return Status(StatusCode::kInvalidArgument, "raster: image size differs from the map's");
  if (dst.stride == dst.width) std::memset(dst.data, 0, dst.width * std::size_t{dst.height});  // one call
  else for (std::size_t y = 0; y < dst.height; ++y) std::memset(dst.row(y), 0, dst.width);
  RasterStats s;
  const PixelMapper mapper(map);  // map_point's exact pixels without its 64-bit divisions
  const std::uint32_t inner_w = dst.width - 2u, inner_h = dst.height - 2u;  // wrap when < 2
  const std::size_t stride = dst.stride;
  const auto add = [colour](std::uint8_t* px) __attribute__((always_inline)) {
    const unsigned v = static_cast<unsigned>(*px) + colour;
#if defined(__ARM_FEATURE_SAT)
    *px = static_cast<std::uint8_t>(__builtin_arm_usat(static_cast<int>(v), 8));  // one instruction
#else
    *px = static_cast<std::uint8_t>(v > 255u ? 255u : v);
#endif
  };
  // Per point: the pixel, then the whole cross without bounds tests away from the border (all
  // but a few points), raster_cross there. drawn = points - outside, counted once at the end.
  const auto draw = [&](std::int32_t col, std::int32_t row) __attribute__((always_inline)) {
    if (static_cast<std::uint32_t>(col - 1) < inner_w && static_cast<std::uint32_t>(row - 1) < inner_h) {
      std::uint8_t* c = dst.row(static_cast<std::size_t>(row)) + col;
      add(c - stride);
      add(c - 1);
      add(c);
      add(c + 1);
      add(c + stride);
    } else {
      raster_cross(dst, static_cast<std::uint16_t>(col), static_cast<std::uint16_t>(row), colour);
    }
  };
  if (mapper.fast()) {
    // The unclamped pixel: the far edges (col == width, row == height) are not interior, and
    // the border path clamps them as map_point does.
    const std::uint32_t span_x = mapper.span_x(), span_z = mapper.span_z();
    for (const P& p : points) {
      const std::uint32_t ox = mapper.x_offset(p.x_mm), oz = mapper.z_offset(p.z_mm);
      if (ox > span_x || oz > span_z) {
        ++s.outside;
        continue;
      }
      std::uint32_t col = mapper.col_unclamped(ox), row = mapper.row_unclamped(oz);
      if (col - 1u < inner_w && row - 1u < inner_h) {
        std::uint8_t* c = dst.row(row) + col;
        add(c - stride);
        add(c - 1);
        add(c);
        add(c + 1);
        add(c + stride);
        continue;
      }
      if (col >= dst.width) col = dst.width - 1u;
      if (row >= dst.height) row = dst.height - 1u;
      raster_cross(dst, static_cast<std::uint16_t>(col), static_cast<std::uint16_t>(row), colour);
    }
  } else {
    for (const P& p : points) {
      Pixel px{};
      if (!map_point(map, p.x_mm, p.z_mm, &px)) {
        ++s.outside;
        continue;
      }
      draw(px.col, px.row);
    }
  }
  s.drawn = static_cast<std::uint32_t>(points.size()) - s.outside;
  if (stats) *stats = s;
  return Status::ok();
}

}  // namespace

Status raster_points(Span<const Point> points, const RasterMap& map, std::uint8_t colour,
                     ImageView dst, RasterStats* stats) {
  return raster_points_of(points, map, colour, dst, stats);
}
Status raster_points(Span<const XyzPoint> points, const RasterMap& map, std::uint8_t colour,
                     ImageView dst, RasterStats* stats) {
  return raster_points_of(points, map, colour, dst, stats);
}

}  // namespace lxg
