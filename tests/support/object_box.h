// An object made of returns: its 3D box, size, centroid and count, as the segmenter measures one
// (tests of the rules that read an object's returns back from the foreground by its box).
#pragma once

#include <cstdint>
#include <vector>

#include "lxguard/base/fixed.h"
#include "lxguard/base/point.h"
#include "lxguard/scene/objects.h"

namespace lxgtest {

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
