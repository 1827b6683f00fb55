// geom: constexpr trigonometric tables, laser geometry, pose (see geom.h).
#include "lxguard/ingest/geom.h"

#include <array>

namespace lxg {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Taylor series of sin and cos for |x| <= pi/4 (terms up to x^21 / x^20: error < 1e-18).
constexpr double taylor_sin(double x) {
  const double x2 = x * x;
  double term = x, sum = x;
  for (int n = 1; n <= 10; ++n) {
    term *= -x2 / ((2.0 * n) * (2.0 * n + 1.0));
    sum += term;
  }
  return sum;
}
constexpr double taylor_cos(double x) {
  const double x2 = x * x;
  double term = 1.0, sum = 1.0;
  for (int n = 1; n <= 10; ++n) {
    term *= -x2 / ((2.0 * n - 1.0) * (2.0 * n));
    sum += term;
  }
  return sum;
}

// sin of an angle in degrees: reduce to [0, 360), then to an octant, then Taylor.
constexpr double sin_deg_impl(double deg) {
  const auto turns = static_cast<long long>(deg / 360.0);
  double d = deg - static_cast<double>(turns) * 360.0;
  if (d < 0) d += 360.0;
  double sign = 1.0;
  if (d >= 180.0) {
    d -= 180.0;
    sign = -1.0;
  }
  if (d > 90.0) d = 180.0 - d;  // sin(180 - d) = sin(d)
  const double r = (d <= 45.0) ? taylor_sin(d * kPi / 180.0) : taylor_cos((90.0 - d) * kPi / 180.0);
  return sign * r;
}

constexpr std::int32_t to_fixed(double v, double scale) {
  const double s = v * scale;
  return static_cast<std::int32_t>(s >= 0 ? s + 0.5 : s - 0.5);
}

// One quarter wave, then the rest by symmetry (keeps the compile-time work small).
constexpr std::array<std::int32_t, kSinTableEntries> make_sin_table() {
  std::array<std::int32_t, 9001> quarter{};
  for (std::size_t i = 0; i <= 9000; ++i) quarter[i] = to_fixed(sin_deg_impl(static_cast<double>(i) / 100.0), 1073741824.0);
  std::array<std::int32_t, kSinTableEntries> t{};
  for (std::size_t i = 0; i < kSinTableEntries; ++i) {
    const std::size_t a = i % 36000;
    if (a <= 9000) t[i] = quarter[a];
    else if (a <= 18000) t[i] = quarter[18000 - a];
    else if (a <= 27000) t[i] = -quarter[a - 18000];
    else t[i] = -quarter[36000 - a];
  }
  return t;
}

constexpr std::array<std::int32_t, kSinTableEntries> kSinTable = make_sin_table();
static_assert(kSinTable[0] == 0 && kSinTable[9000] == (1 << 30) && kSinTable[27000] == -(1 << 30));
static_assert(kSinTable[3000] == (1 << 29), "sin(30 deg) = 1/2 exactly");

constexpr LaserGeometry make_geometry(const std::int16_t (&elev_cdeg)[kLasers]) {
  LaserGeometry g{};
  for (std::size_t i = 0; i < kLasers; ++i) {
    const double deg = elev_cdeg[i] / 100.0;
    g.elevation_cdeg[i] = elev_cdeg[i];
    g.cos2_q24[i] = to_fixed(2.0 * sin_deg_impl(90.0 - deg), 16777216.0);
    g.sin2_q24[i] = to_fixed(2.0 * sin_deg_impl(deg), 16777216.0);
    g.vertical_offset_mm_q8[i] = 0;
    g.z_bias_q24[i] = std::int64_t{1} << 23;
  }
  return g;
}

constexpr std::int16_t kVlp16Elevation[kLasers] = {-1500, 100,  -1300, 300,  -1100, 500,  -900, 700,
                                                   -700,  900,  -500,  1100, -300,  1300, -100, 1500};
constexpr std::int16_t kPuckHiResElevation[kLasers] = {-1000, 67,  -867, 200,  -733, 333,  -600, 467,
                                                       -467,  600, -333, 733,  -200, 867,  -67,  1000};

}  // namespace

const std::int32_t* const kSinQ30 = kSinTable.data();
constexpr LaserGeometry kVlp16GeometryValue = make_geometry(kVlp16Elevation);
constexpr LaserGeometry kPuckHiResGeometryValue = make_geometry(kPuckHiResElevation);
const LaserGeometry kVlp16Geometry = kVlp16GeometryValue;
const LaserGeometry kPuckHiResGeometry = kPuckHiResGeometryValue;
// 2 cos(-15 deg) * 2^24 = 32411092.46; a cheap check that the series and rounding are right.
static_assert(kVlp16GeometryValue.cos2_q24[0] == 32411092);

double sin_deg(double deg) { return sin_deg_impl(deg); }
double cos_deg(double deg) { return sin_deg_impl(deg + 90.0); }

const LaserGeometry* laser_geometry(Model m) {
  switch (m) {
    case Model::kVlp16: return &kVlp16Geometry;
    case Model::kPuckHiRes: return &kPuckHiResGeometry;
    default: return nullptr;
  }
}

LaserGeometry with_vertical_offsets(const LaserGeometry& base, const std::int16_t offsets_mm[kLasers]) {
  LaserGeometry g = base;
  for (std::size_t i = 0; i < kLasers; ++i) {
    g.vertical_offset_mm_q8[i] = static_cast<std::int32_t>(offsets_mm[i]) * 256;
    g.z_bias_q24[i] = (static_cast<std::int64_t>(offsets_mm[i]) << 24) + (std::int64_t{1} << 23);
  }
  return g;
}

namespace {
// Distance from v to [lo, hi] on one axis (0 inside), and to its farther end.
double axis_near(double v, double lo, double hi) { return v < lo ? lo - v : v > hi ? v - hi : 0.0; }
double axis_far(double v, double lo, double hi) { return v - lo > hi - v ? v - lo : hi - v; }
double root(double v) {  // Newton square root: no <cmath> in device code
  if (v <= 0) return 0;
  double r = v > 1 ? v : 1;
  for (int i = 0; i < 64; ++i) r = 0.5 * (r + v / r);
  return r;
}
}  // namespace

DistanceWindow make_distance_window(const LaserGeometry& g, const CropBox& c, const Pose& pose) {
  DistanceWindow window = kOpenWindow;
  // The box widened by 1 mm: coordinates are rounded (error <= 0.52 mm), so an exact point up to
  // that far outside can still land on the face. (On z this matters most: 0.5 mm of height is
  // 29 mm of range for a laser at 1 deg.)
  const double x0 = c.x_min_mm - 1.0, x1 = c.x_max_mm + 1.0, y0 = c.y_min_mm - 1.0, y1 = c.y_max_mm + 1.0;
  const double z0 = c.z_min_mm - 1.0, z1 = c.z_max_mm + 1.0;
  const double kMaxR = 2.0 * 65535;
  for (std::size_t l = 0; l < kLasers; ++l) {
    const double off = g.vertical_offset_mm_q8[l] / 256.0;
    double lo = 0, hi = kMaxR;
    if (pose.identity) {
      const double sw = sin_deg(g.elevation_cdeg[l] / 100.0), cw = cos_deg(g.elevation_cdeg[l] / 100.0);
      // Horizontal range R cos(w) between the nearest and farthest points of the xy footprint.
      const double nx = axis_near(0, x0, x1), ny = axis_near(0, y0, y1);
      const double fx = axis_far(0, x0, x1), fy = axis_far(0, y0, y1);
      lo = root(nx * nx + ny * ny) / cw;
      hi = root(fx * fx + fy * fy) / cw;
      // Height R sin(w) + off within [z0, z1].
      if (sw > 1e-9) {
        lo = lo > (z0 - off) / sw ? lo : (z0 - off) / sw;
        hi = hi < (z1 - off) / sw ? hi : (z1 - off) / sw;
      } else if (sw < -1e-9) {
        lo = lo > (z1 - off) / sw ? lo : (z1 - off) / sw;
        hi = hi < (z0 - off) / sw ? hi : (z0 - off) / sw;
      } else if (off < z0 || off > z1) {
        hi = -1;
      }
      lo -= 1, hi += 1;
    } else {
      // |p| = |R p + t - t|: the distance from the sensor (at t) to the box, +- the offset.
      const double tx = pose.t_mm[0], ty = pose.t_mm[1], tz = pose.t_mm[2];
      const double nx = axis_near(tx, x0, x1), ny = axis_near(ty, y0, y1), nz = axis_near(tz, z0, z1);
      const double fx = axis_far(tx, x0, x1), fy = axis_far(ty, y0, y1), fz = axis_far(tz, z0, z1);
      const double aoff = off < 0 ? -off : off;
      lo = root(nx * nx + ny * ny + nz * nz) - aoff - 1;
      hi = root(fx * fx + fy * fy + fz * fz) + aoff + 1;
    }
    if (lo < 2) lo = 2;  // raw >= 1
    if (hi > kMaxR) hi = kMaxR;
    if (hi < lo) {  // no distance reaches the box: only 65535 passes, and the crop drops it
      window.lo[l] = 0xFFFF;
      window.span[l] = 0;
      continue;
    }
    const auto lo_raw = static_cast<std::uint32_t>(lo / 2);            // floor
    auto hi_raw = static_cast<std::uint32_t>(hi / 2);
    if (hi_raw * 2.0 < hi) ++hi_raw;                                     // ceil
    if (hi_raw > 65535) hi_raw = 65535;
    window.lo[l] = static_cast<std::uint16_t>(lo_raw < 1 ? 1 : lo_raw);
    window.span[l] = static_cast<std::uint16_t>(hi_raw - window.lo[l]);
  }
  return window;
}

Result<Pose> make_pose(const double rotation_deg[3], const std::int32_t translation_mm[3]) {
  for (int i = 0; i < 3; ++i) {
    // NaN fails both comparisons.
    if (!(rotation_deg[i] >= -360.0 && rotation_deg[i] <= 360.0))
      return Status(StatusCode::kInvalidArgument, "pose: rotation_deg must be within -360..360");
    if (translation_mm[i] < -1000000 || translation_mm[i] > 1000000)
      return Status(StatusCode::kInvalidArgument, "pose: translation_mm must be within +-1000000");
  }
  Pose p;
  const double cx = cos_deg(rotation_deg[0]), sx = sin_deg(rotation_deg[0]);
  const double cy = cos_deg(rotation_deg[1]), sy = sin_deg(rotation_deg[1]);
  const double cz = cos_deg(rotation_deg[2]), sz = sin_deg(rotation_deg[2]);
  // R = Rz * Ry * Rx.
  const double r[3][3] = {{cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx},
                          {sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx},
                          {-sy, cy * sx, cy * cx}};
  bool identity = true;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      p.r_q30[i][j] = to_fixed(r[i][j], 1073741824.0);
      if (p.r_q30[i][j] != (i == j ? kOneQ30 : 0)) identity = false;
    }
    p.t_mm[i] = translation_mm[i];
    if (translation_mm[i] != 0) identity = false;
  }
  p.identity = identity;
  return p;
}

}  // namespace lxg
