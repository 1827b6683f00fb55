#include "lxguard/raster.h"

#include <cstring>

#include "lxguard/bitimage.h"
#include "lxguard/pixel_mapper.h"

namespace lxg {

Status raster_points(Span<const Point> points, const RasterMap& map, std::uint8_t colour,
                     ImageView dst, RasterStats* stats) {
  LXG_TRY(check_view(dst, "raster: bad destination image"));
  if (!map.valid()) return Status(StatusCode::kInvalidArgument, "raster: invalid raster map");
  if (dst.width != map.width || dst.height != map.height)
    return Status(StatusCode::kInvalidArgument, "raster: image size differs from the map's");
  for (std::size_t y = 0; y < dst.height; ++y) std::memset(dst.row(y), 0, dst.width);
  RasterStats s;
  const PixelMapper mapper(map);  // map_point's exact pixels without its 64-bit divisions
  for (const Point& p : points) {
    Pixel px{};
    if (!mapper.map(p.x_mm, p.z_mm, &px)) {
      ++s.outside;
      continue;
    }
    raster_cross(dst, px.col, px.row, colour);
    ++s.drawn;
  }
  if (stats) *stats = s;
  return Status::ok();
}

}  // namespace lxg
