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

// What the stages after the crop read, and what `lxguard decode` prints. No time per point: the
// frame's time (FrameStats::t_us) is what the pipeline reports and tracks with. One frame buffer of
// kMaxFramePoints of them (limits.h), the firmware's largest buffer, so its points are packed
// (CompactPoint, 12 bytes); the host keeps plain fields (24 bytes) with its 32-bit coordinates.
//
// CompactPoint: 16-bit coordinates and the rest in one 32-bit word. The distance is the VLP-16's
// u16 in 2 mm units times 2 (at most 131,070 mm: 17 bits, 18 kept so that the word has no unused
// bit), the laser 0..15, the return kind 0..3. The fields keep the names and values of the wide
// point, so every stage reads both alike; a value beyond a field's width cannot arise from a
// VLP-16 return (sweep.cpp store_point is the one writer in device code).
struct CompactPoint {
  std::int16_t x_mm = 0;
  std::int16_t y_mm = 0;
  std::int16_t z_mm = 0;
  std::uint16_t azimuth_cdeg = 0;   // interpolated, 0..35999
  std::uint32_t distance_mm : 18 = 0;
  std::uint32_t laser : 4 = 0;      // 0..15
  ReturnKind return_kind : 2 = ReturnKind::kStrongest;
  std::uint8_t reflectivity = 0;
};
inline constexpr std::uint32_t kCompactPointMaxDistanceMm = (1u << 18) - 1u;
static_assert(sizeof(CompactPoint) == 12, "three words: the frame buffer's size is planned with these points");
static_assert(__has_unique_object_representations(CompactPoint), "no padding: points compare bytewise");

// A CompactPoint made in one go: its last word composed with shifts and stored once (assigning
// the bit-fields one by one costs the sweep's decode a read-modify-write each, +5 % ARM
// instructions per dual-return packet). distance_mm <= kCompactPointMaxDistanceMm, laser <= 15.
struct CompactPointWords {
  std::int16_t x_mm, y_mm, z_mm;
  std::uint16_t azimuth_cdeg;
  std::uint32_t packed;  // distance_mm | laser << 18 | return kind << 22 | reflectivity << 24
};
constexpr std::uint32_t compact_point_word(std::uint32_t distance_mm, std::uint32_t laser, ReturnKind kind,
                                           std::uint8_t reflectivity) {
  return distance_mm | laser << 18 | static_cast<std::uint32_t>(kind) << 22 | static_cast<std::uint32_t>(reflectivity) << 24;
}
static_assert(sizeof(CompactPointWords) == sizeof(CompactPoint), "the words are the point's bytes");
constexpr CompactPoint make_compact_point(std::int16_t x_mm, std::int16_t y_mm, std::int16_t z_mm,
                                          std::uint16_t azimuth_cdeg, std::uint32_t distance_mm,
                                          std::uint32_t laser, ReturnKind kind, std::uint8_t reflectivity) {
  const std::uint32_t packed = compact_point_word(distance_mm, laser, kind, reflectivity);
  return __builtin_bit_cast(CompactPoint, (CompactPointWords{x_mm, y_mm, z_mm, azimuth_cdeg, packed}));
}
// The word's layout is the compiler's bit-field allocation (GCC, little-endian): checked here at
// compile time where the compiler can (Clang, which builds the fuzz targets, cannot yet bit_cast a
// bit-field in a constant expression; tests/test_point.cpp checks the layout at run time anyway).
#if !defined(__clang__)
static_assert(make_compact_point(-3, 4, -5, 35999, 131070, 15, ReturnKind::kLastAndStrongest, 255).distance_mm == 131070 &&
              make_compact_point(-3, 4, -5, 35999, 131070, 15, ReturnKind::kLastAndStrongest, 255).laser == 15 &&
              make_compact_point(-3, 4, -5, 35999, 131070, 15, ReturnKind::kLastAndStrongest, 255).return_kind == ReturnKind::kLastAndStrongest &&
              make_compact_point(-3, 4, -5, 35999, 131070, 15, ReturnKind::kLastAndStrongest, 255).reflectivity == 255 &&
              make_compact_point(-3, 4, -5, 35999, 131070, 15, ReturnKind::kLastAndStrongest, 255).z_mm == -5 &&
              make_compact_point(0, 0, 0, 0, 2, 1, ReturnKind::kLast, 7).distance_mm == 2 &&
              make_compact_point(0, 0, 0, 0, 2, 1, ReturnKind::kLast, 7).laser == 1 &&
              make_compact_point(0, 0, 0, 0, 2, 1, ReturnKind::kLast, 7).return_kind == ReturnKind::kLast &&
              make_compact_point(0, 0, 0, 0, 2, 1, ReturnKind::kLast, 7).reflectivity == 7,
              "make_compact_point's word matches the bit-fields");
#endif

// What the stages after the crop read of a point when no range gate is in front of them (golden
// mode, the paper's chain, and learned mode without a gate: raster and box measures read x, y
// and z only): half a Point in every build (6 bytes on the firmware, 12 on the host), so that the
// frame buffer holds the field of view's worst case in these (limits.h, pipeline.h).
struct XyzPoint {
  PointCoord x_mm = 0;
  PointCoord y_mm = 0;
  PointCoord z_mm = 0;
};
static_assert(__has_unique_object_representations(XyzPoint), "no padding: points compare bytewise");

#if LXG_WIDE_POINTS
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
static_assert(sizeof(Point) == 24, "the frame buffer's size is planned with these points");
#else
using Point = CompactPoint;
#endif
static_assert(2 * sizeof(XyzPoint) == sizeof(Point), "two XyzPoints in a Point's bytes: the frame area's two forms");

}  // namespace lxg
