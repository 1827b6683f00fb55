// One external connected component of a binary image, as findContours(RETR_EXTERNAL) +
// boundingRect + contourArea would report it (REFERENCE.md section 3). Produced by ccl,
// consumed by objects.
#pragma once

#include <cstdint>

namespace lxg {

struct Component {
  std::uint16_t x = 0;  // bounding box in pixels: top-left column and row, width, height
  std::uint16_t y = 0;
  std::uint16_t w = 0;
  std::uint16_t h = 0;
  std::uint32_t pixels = 0;       // foreground pixels of the component
  std::uint32_t area_x2 = 0;      // 2 x contourArea (exact integer; holes not subtracted)
};

}  // namespace lxg
