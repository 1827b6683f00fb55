// Objects made of returns (tests of the rules that read an object's returns back from the
// foreground by its box: shadow.h, tilt.h).
#pragma once

#include <cstdint>
#include <vector>

#include "lxguard/base/fixed.h"
#include "lxguard/base/point.h"
#include "lxguard/scene/isolated.h"
#include "lxguard/scene/objects.h"
#include "tests/support/ray_point.h"

namespace lxgtest {

// A return of the laser of elevation `rank` at azimuth az (cdeg), range r (mm). Its coordinates
// only keep objects' boxes apart (the rules read lasers, azimuths and ranges): x the azimuth,
// y the range, z 100 per rank.
inline lxg::Point row_return(std::uint8_t rank, std::uint32_t az, std::uint32_t r) {
  lxg::Point p = ray_point(lxg::laser_of_rank(rank), static_cast<std::uint16_t>(az), r);
  p.x_mm = static_cast<lxg::PointCoord>(az);
  p.y_mm = static_cast<lxg::PointCoord>(r);
  p.z_mm = static_cast<lxg::PointCoord>(100 * rank);
  return p;
}

// Its 3D box, size, centroid and count, as the segmenter measures an object.

inline lxg::Object object_of(const std::vector<lxg::Point>& f) {
  lxg::Object o;
  o.points = static_cast<std::uint32_t>(f.size());
  if (f.empty()) return o;
  o.bbox_mm = {f[0].x_mm, f[0].y_mm, f[0].z_mm, f[0].x_mm, f[0].y_mm, f[0].z_mm};
  std::int64_t sum[3] = {};
  for (const lxg::Point& p : f) {
    const std::int32_t v[3] = {p.x_mm, p.y_mm, p.z_mm};
    for (std::size_t a = 0; a < 3; ++a) {
      if (v[a] < o.bbox_mm[a]) o.bbox_mm[a] = v[a];
      if (v[a] > o.bbox_mm[a + 3]) o.bbox_mm[a + 3] = v[a];
      sum[a] += v[a];
    }
  }
  for (std::size_t a = 0; a < 3; ++a) {
    o.size_mm[a] = o.bbox_mm[a + 3] - o.bbox_mm[a];
    o.centroid_mm[a] = static_cast<std::int32_t>(lxg::div_round(sum[a], static_cast<std::int64_t>(f.size())));
  }
  return o;
}

}  // namespace lxgtest
