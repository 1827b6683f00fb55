// A point known only by its ray: laser, azimuth and range (what the range gate and the
// isolated-return filter look at; coordinates stay 0).
#pragma once

#include <cstdint>

#include "lxguard/base/point.h"

namespace lxgtest {

inline lxg::Point ray_point(std::uint8_t laser, std::uint16_t azimuth_cdeg, std::uint32_t distance_mm) {
  lxg::Point p;
  p.laser = laser;
  p.azimuth_cdeg = azimuth_cdeg;
  p.distance_mm = distance_mm;
  return p;
}

}  // namespace lxgtest
