// One lidar return after decoding, in millimetres in the sensor frame (after the mounting pose
// when one is configured). Produced by vlp16 + geom, consumed by raster, objects and tools.
#pragma once

#include <cstdint>

namespace lxg {

// kLastAndStrongest: dual-return mode where both blocks hold the same record (the only return).
enum class ReturnKind : std::uint8_t { kStrongest = 0, kLast = 1, kSecond = 2, kLastAndStrongest = 3 };

// What the stages after the crop read, and what `lxguard decode` prints: 24 bytes, one frame
// buffer of kMaxFramePoints of them (the firmware's largest buffer: limits.h). No time per
// point: the frame's time (FrameStats::t_us) is what the pipeline reports and tracks with.
struct Point {
  std::int32_t x_mm = 0;
  std::int32_t y_mm = 0;
  std::int32_t z_mm = 0;
  std::uint32_t distance_mm = 0;
  std::uint16_t azimuth_cdeg = 0;   // interpolated, 0..35999
  std::uint8_t laser = 0;           // 0..15
  std::uint8_t reflectivity = 0;
  ReturnKind return_kind = ReturnKind::kStrongest;
};
static_assert(sizeof(Point) == 24, "the frame buffer's size is planned with 24-byte points");

}  // namespace lxg
