// geom: fixed-point spherical -> Cartesian (mm), mounting pose, CR crop, field-of-view window.
//
// Sensor frame (REFERENCE.md section 1): x = R cos(w) sin(a), y = R cos(w) cos(a), z = R sin(w),
// w = laser elevation, a = azimuth, R = distance. All tables are constexpr (built by the compiler
// from a Taylor series in double; nothing from <cmath> runs on the device):
//   sin(a) in Q30 for a = 0..449.99 deg in 0.01 deg steps (cos(a) = sin(a + 90 deg)): 180 KB;
//   per laser 2cos(w) and 2sin(w) in Q24 (the 2 folds in the 2 mm distance unit).
// Arithmetic: r_xy = raw * 2cos(w) in Q8 mm (64-bit product, rounded), x = round(r_xy * sin(a)
// / 2^38), y likewise, z = round(raw * 2sin(w) / 2^24) + vertical offset. Worst case against the
// exact double formula at the same integer azimuth, over every laser and azimuth up to the
// largest encodable range (131.07 m): 0.51 mm (the final rounding is 0.5 mm; the tables and the
// Q8 intermediate add < 0.01 mm). test_geom.cpp checks it exhaustively per azimuth.
// With a pose: p' = R p + t, R from rotation_deg [rx, ry, rz] as R = Rz * Ry * Rx (rotate about x
// first, then y, then z; right-handed, degrees), applied in Q30 to the Q8 sensor coordinates and
// rounded once: worst case 0.52 mm.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/fixed.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/status.h"
#include "lxguard/ingest/vlp16.h"

namespace lxg {

inline constexpr std::size_t kSinTableEntries = 45000;  // 0..449.99 deg
extern const std::int32_t* const kSinQ30;               // kSinQ30[a] = round(sin(a/100 deg) * 2^30)

// Double-precision sin/cos without <cmath> (Taylor series after octant reduction, |error| <
// 1e-15). Constexpr for the tables; also used once at config time for the pose matrix.
double sin_deg(double deg);
double cos_deg(double deg);

// Per-laser factors of one sensor model.
struct LaserGeometry {
  std::int32_t cos2_q24[kLasers];    // round(2 cos(w) * 2^24)
  std::int32_t sin2_q24[kLasers];    // round(2 sin(w) * 2^24)
  std::int32_t vertical_offset_mm_q8[kLasers];  // calibration, 0 by default (Q8 mm)
  // (offset << 16) + 2^23: the offset and the rounding constant of z, in Q24 (one accumulate).
  std::int64_t z_bias_q24[kLasers];
  std::int16_t elevation_cdeg[kLasers];
};
// Elevation tables in 0.01 deg, laser id order (REFERENCE.md section 1).
extern const LaserGeometry kVlp16Geometry;
extern const LaserGeometry kPuckHiResGeometry;
// The geometry of a model; nullptr for models we do not decode.
const LaserGeometry* laser_geometry(Model m);
// A copy of `base` with per-laser vertical offsets (mm) from a calibration.
LaserGeometry with_vertical_offsets(const LaserGeometry& base, const std::int16_t offsets_mm[kLasers]);

// Mounting pose, computed once from the config.
struct Pose {
  bool identity = true;
  std::int32_t r_q30[3][3] = {{kOneQ30, 0, 0}, {0, kOneQ30, 0}, {0, 0, kOneQ30}};
  std::int32_t t_mm[3] = {0, 0, 0};
};
// rotation_deg must be finite and within +-360; translation within +-1000 m.
Result<Pose> make_pose(const double rotation_deg[3], const std::int32_t translation_mm[3]);

// The critical region: an axis-aligned box, inclusive on both ends, in mm after the pose.
struct CropBox {
  std::int32_t x_min_mm = -12500, x_max_mm = 12500;
  std::int32_t y_min_mm = 3000, y_max_mm = 14000;
  std::int32_t z_min_mm = -1700, z_max_mm = 2300;

  static constexpr CropBox everything() {
    return CropBox{INT32_MIN, INT32_MAX, INT32_MIN, INT32_MAX, INT32_MIN, INT32_MAX};
  }
  constexpr bool valid() const { return x_min_mm <= x_max_mm && y_min_mm <= y_max_mm && z_min_mm <= z_max_mm; }
  // Every coordinate of the box within +-limit_mm (what the points can hold: point.h).
  constexpr bool within(std::int32_t limit_mm) const {
    return x_min_mm >= -limit_mm && x_max_mm <= limit_mm && y_min_mm >= -limit_mm && y_max_mm <= limit_mm &&
           z_min_mm >= -limit_mm && z_max_mm <= limit_mm;
  }
  bool operator==(const CropBox&) const = default;
  // Unsigned range trick: one subtract and one compare per axis.
  constexpr bool contains(std::int32_t x, std::int32_t y, std::int32_t z) const {
    return in(x, x_min_mm, x_max_mm) && in(y, y_min_mm, y_max_mm) && in(z, z_min_mm, z_max_mm);
  }
  static constexpr bool in(std::int32_t v, std::int32_t lo, std::int32_t hi) {
    return static_cast<std::uint32_t>(v) - static_cast<std::uint32_t>(lo) <=
           static_cast<std::uint32_t>(hi) - static_cast<std::uint32_t>(lo);
  }
};

// The raw-distance window of the crop (see DistanceWindow in vlp16.h): per laser, the distances that can
// put a return inside `crop` widened by 1 mm on every face (coordinates are rounded), so that
// the window never drops a return the crop would keep (test_geom checks every window edge over all
// lasers and azimuths; test_sweep compares with the uncropped stream on real data). Without a
// pose: the box's z range bounds R sin(w) and its xy footprint bounds R cos(w); with a pose:
// the sensor-to-box distance bounds R. Computed once per configuration, in double.
DistanceWindow make_distance_window(const LaserGeometry& g, const CropBox& crop, const Pose& pose);

// Field of view [start, end) in 0.01 deg, crossing 0 when start > end; start == end is the
// full circle. Both in 0..35999.
struct FovWindow {
  std::uint16_t start_cdeg = 27000;
  std::uint16_t end_cdeg = 9000;

  static constexpr FovWindow full() { return FovWindow{0, 0}; }
  constexpr bool valid() const { return start_cdeg < kFullTurnCdeg && end_cdeg < kFullTurnCdeg; }
  constexpr std::uint32_t width_cdeg() const {
    return end_cdeg == start_cdeg ? kFullTurnCdeg
                                  : static_cast<std::uint32_t>((end_cdeg + kFullTurnCdeg - start_cdeg) % kFullTurnCdeg);
  }
  // Azimuth measured from the window start, 0..35999.
  constexpr std::uint32_t offset_cdeg(std::uint32_t az) const {
    return az >= start_cdeg ? az - start_cdeg : az + kFullTurnCdeg - start_cdeg;
  }
  constexpr bool contains(std::uint32_t az) const { return offset_cdeg(az) < width_cdeg(); }
};

// Sensor coordinates (Q8 mm, not rounded) of a return at integer azimuth `az_cdeg`.
struct Q8Xyz {
  std::int32_t x, y, z;
};
inline Q8Xyz spherical_to_q8(const LaserGeometry& g, std::uint16_t raw, std::size_t laser, std::uint32_t az_cdeg) {
  const std::int32_t rxy = static_cast<std::int32_t>(
      (static_cast<std::uint64_t>(raw) * static_cast<std::uint32_t>(g.cos2_q24[laser]) + (1u << 15)) >> 16);
  const std::int64_t s = kSinQ30[az_cdeg], c = kSinQ30[az_cdeg + 9000];
  return Q8Xyz{static_cast<std::int32_t>(round_shift(rxy * s, 30)),
               static_cast<std::int32_t>(round_shift(rxy * c, 30)),
               static_cast<std::int32_t>(round_shift(static_cast<std::int64_t>(raw) * g.sin2_q24[laser], 16)) +
                   g.vertical_offset_mm_q8[laser]};
}

// The no-pose arithmetic one coordinate at a time (sweep.cpp tests the crop between them):
// r_xy = raw * 2cos(w) in Q8 mm, then x, y from it and the azimuth, z from raw alone.
// r_xy rounded to Q8 without a 64-bit product: with cos2 = hi 2^16 + lo, (raw cos2 + 2^15) >> 16
// = raw hi + ((raw lo + 2^15) >> 16) exactly, and raw lo + 2^15 < 2^32 (raw, lo < 2^16).
inline std::int32_t rxy_q8_split(std::uint32_t raw, std::uint32_t cos2_hi, std::uint32_t cos2_lo) {
  return static_cast<std::int32_t>(raw * cos2_hi + ((raw * cos2_lo + (1u << 15)) >> 16));
}
inline std::int32_t rxy_q8(std::uint32_t raw, std::int32_t cos2_q24) {
  const auto c = static_cast<std::uint32_t>(cos2_q24);
  return rxy_q8_split(raw, c >> 16, c & 0xFFFFu);
}
// round_shift(v, 38) from the high word of v alone: with v = hi 2^32 + lo (0 <= lo < 2^32),
// floor((v + 2^37) / 2^38) = floor((hi + 32) / 64), as lo / 2^38 < 1 / 64 never carries.
inline std::int32_t round_shift_38(std::int64_t v) {
  return (static_cast<std::int32_t>(v >> 32) + 32) >> 6;
}
inline std::int32_t x_mm_of(std::int32_t rxy_q8_mm, std::uint32_t az_cdeg) {
  return round_shift_38(static_cast<std::int64_t>(rxy_q8_mm) * kSinQ30[az_cdeg]);
}
inline std::int32_t y_mm_of(std::int32_t rxy_q8_mm, std::uint32_t az_cdeg) {
  return round_shift_38(static_cast<std::int64_t>(rxy_q8_mm) * kSinQ30[az_cdeg + 9000]);
}
inline std::int32_t z_mm_of(std::uint32_t raw, std::int32_t sin2_q24, std::int64_t z_bias_q24) {
  return static_cast<std::int32_t>((static_cast<std::int64_t>(raw) * sin2_q24 + z_bias_q24) >> 24);
}

// Cartesian mm in the sensor frame, no pose (the fast path: each coordinate rounded once).
inline void spherical_to_mm(const LaserGeometry& g, std::uint16_t raw, std::size_t laser, std::uint32_t az_cdeg,
                            std::int32_t* x, std::int32_t* y, std::int32_t* z) {
  const std::int32_t rxy = rxy_q8(raw, g.cos2_q24[laser]);
  *x = x_mm_of(rxy, az_cdeg);
  *y = y_mm_of(rxy, az_cdeg);
  *z = z_mm_of(raw, g.sin2_q24[laser], g.z_bias_q24[laser]);
}

// Applies the pose to Q8 sensor coordinates and rounds to mm.
inline void apply_pose(const Pose& p, const Q8Xyz& q, std::int32_t* x, std::int32_t* y, std::int32_t* z) {
  std::int32_t* out[3] = {x, y, z};
  for (int i = 0; i < 3; ++i) {
    const std::int64_t acc = static_cast<std::int64_t>(p.r_q30[i][0]) * q.x +
                             static_cast<std::int64_t>(p.r_q30[i][1]) * q.y +
                             static_cast<std::int64_t>(p.r_q30[i][2]) * q.z;
    *out[i] = static_cast<std::int32_t>(round_shift(acc, 38)) + p.t_mm[i];
  }
}

}  // namespace lxg
