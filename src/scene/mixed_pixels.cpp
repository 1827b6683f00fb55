#include "lxguard/scene/mixed_pixels.h"

namespace lxg {

namespace {
// Whether q is the near side of a depth edge next to p: on p's laser, nearer by the jump.
bool nearer_edge(const Point& p, const Point& q) {
  return q.laser == p.laser && q.distance_mm + kMixedPixelJumpMm < p.distance_mm;
}
// Whether q continues p's surface along p's laser (the isolated filter's range tolerance).
bool same_surface(const Point& p, const Point& q, const IsolatedParams& params) {
  return q.laser == p.laser && backs_up(p, q, params);
}
constexpr std::uint32_t kScanCdeg =
    kMixedPixelWindowCdeg > kMixedPixelSurfaceCdeg ? kMixedPixelWindowCdeg : kMixedPixelSurfaceCdeg;
}  // namespace

std::size_t drop_mixed_pixels(Point* points, std::size_t count, const IsolatedParams& params) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Point p = points[i];
    bool edge = false, surface = false;
    // Ahead: the points not judged yet (firing order: azimuth moves forward along the array;
    // more than half a turn ahead means behind, as in isolated.cpp).
    for (std::size_t j = i + 1; j < count && !surface; ++j) {
      const std::uint32_t ahead = forward_cdeg(p.azimuth_cdeg, points[j].azimuth_cdeg);
      if (ahead > kScanCdeg && ahead < 18000u) break;
      edge = edge || (ahead <= kMixedPixelWindowCdeg && nearer_edge(p, points[j]));
      surface = ahead <= kMixedPixelSurfaceCdeg && same_surface(p, points[j], params);
    }
    // Behind: the points kept so far (a mixed pixel is neither an edge nor a surface for another).
    for (std::size_t j = kept; j-- > 0 && !surface;) {
      const std::uint32_t behind = forward_cdeg(points[j].azimuth_cdeg, p.azimuth_cdeg);
      if (behind > kScanCdeg && behind < 18000u) break;
      edge = edge || (behind <= kMixedPixelWindowCdeg && nearer_edge(p, points[j]));
      surface = behind <= kMixedPixelSurfaceCdeg && same_surface(p, points[j], params);
    }
    if (!edge || surface) points[kept++] = p;
  }
  return kept;
}

}  // namespace lxg
