// One lidar return after decoding, in millimetres in the sensor frame (after the mounting pose
// when one is configured). Produced by vlp16 + geom, consumed by raster, objects and tools.
#pragma once

#include <cstdint>

namespace lxg {

// kLastAndStrongest: dual-return mode where both blocks hold the same record (the only return).
enum class ReturnKind : std::uint8_t { kStrongest = 0, kLast = 1, kSecond = 2, kLastAndStrongest = 3 };

// The coordinates' width is a build-time capacity (limits.h's rule): the firmware keeps only the
// points of its crop box (the CR, grown by the range gate's guard band), which validation keeps
// within +-kMaxPointCoordMm, so 16 bits hold them and the frame buffer (its largest buffer) is a
// third smaller; the host keeps 32 bits, since `lxguard decode` prints every return of the
// VLP-16's 131 m reach uncropped. A board that needs a larger CR sets LXG_WIDE_POINTS=1.
#ifndef LXG_WIDE_POINTS
#if defined(LXG_FIRMWARE)
#define LXG_WIDE_POINTS 0
#else
#define LXG_WIDE_POINTS 1
#endif
#endif
#if LXG_WIDE_POINTS
using PointCoord = std::int32_t;
#define LXG_POINT_COORD_LIMIT_MM 2147483647
#else
using PointCoord = std::int16_t;
#define LXG_POINT_COORD_LIMIT_MM 32767
#endif
// Every coordinate a point can hold is within +-kMaxPointCoordMm (symmetric: -32767..32767).
inline constexpr std::int32_t kMaxPointCoordMm = LXG_POINT_COORD_LIMIT_MM;

// What the stages after the crop read, and what `lxguard decode` prints: 24 bytes with wide
// coordinates, 16 with compact ones; one frame buffer of kMaxFramePoints of them (limits.h). No
// time per point: the frame's time (FrameStats::t_us) is what the pipeline reports and tracks with.
struct Point {
  PointCoord x_mm = 0;
  PointCoord y_mm = 0;
  PointCoord z_mm = 0;
  std::uint16_t azimuth_cdeg = 0;   // interpolated, 0..35999
  std::uint32_t distance_mm = 0;
  std::uint8_t laser = 0;           // 0..15
  std::uint8_t reflectivity = 0;
  ReturnKind return_kind = ReturnKind::kStrongest;
};
static_assert(sizeof(Point) == (LXG_WIDE_POINTS ? 24 : 16), "the frame buffer's size is planned with these points");

}  // namespace lxg
