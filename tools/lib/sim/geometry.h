// Scene geometry of the simulator: vectors, rotations, and the three primitives every object is
// built from (boxes turned about z, vertical cylinders, spheres), with ray intersection.
//
// Units: metres and radians inside the simulator; the scene frame is the nominal sensor frame
// (x along the track, y away from the sensor, z up, sensor at the origin). All rays start at
// the origin, which lets the scene index cull by azimuth and elevation as seen from there.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace lxg::sim {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Row-major 3x3 rotation.
struct Mat3 {
  double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  // R = Rz(rz) * Ry(ry) * Rx(rx), angles in degrees, right-handed.
  static Mat3 rotation_deg(double rx, double ry, double rz);
  Mat3 transposed() const;
  bool is_identity() const;
};
inline Vec3 operator*(const Mat3& r, Vec3 v) {
  return {r.m[0][0] * v.x + r.m[0][1] * v.y + r.m[0][2] * v.z,
          r.m[1][0] * v.x + r.m[1][1] * v.y + r.m[1][2] * v.z,
          r.m[2][0] * v.x + r.m[2][1] * v.y + r.m[2][2] * v.z};
}

struct Aabb {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  void add(Vec3 p);
  void add(const Aabb& b);
  Aabb grown(double m) const;
  Aabb intersected(const Aabb& b) const;
  // The box of this box's corners after a rotation (conservative for rotated boxes).
  Aabb rotated(const Mat3& r) const;
};

// What a surface does to a laser pulse.
struct Material {
  double reflectivity = 30;  // reported value: 0..100 diffuse (percent), 101..255 retro-reflector
  double pass_prob = 0;      // chance a ray goes through (glass, spokes, gaps in foliage)
  double depth_m = 0;        // rays that return penetrate up to this far (foliage)
};

enum class Shape : std::uint8_t { kBox, kCylinder, kSphere };

// Who a return belongs to: the fixed scene, the ground, weather, or a target (id > 0).
inline constexpr std::int32_t kOwnerStatic = 0;
inline constexpr std::int32_t kOwnerGround = -1;
inline constexpr std::int32_t kOwnerWeather = -2;

struct Prim {
  Shape shape = Shape::kBox;
  Vec3 c;     // centre
  Vec3 half;  // box: half extents in its own frame; cylinder: (r, r, half height); sphere: (r, r, r)
  double cos_yaw = 1, sin_yaw = 0;  // box: its x axis is at angle yaw from the scene's x axis
  Material mat;
  std::int32_t owner = kOwnerStatic;

  Aabb bounds() const;
};

Prim make_box(Vec3 centre, Vec3 size, double yaw_rad, Material mat, std::int32_t owner = 0);
Prim make_box_lohi(Vec3 lo, Vec3 hi, Material mat, std::int32_t owner = 0);
Prim make_cylinder(Vec3 base_centre, double radius, double height, Material mat,
                   std::int32_t owner = 0);
Prim make_sphere(Vec3 centre, double radius, Material mat, std::int32_t owner = 0);

struct Ray {
  Vec3 o;
  Vec3 d;  // unit length
};

// The nearest entry point of the ray into the primitive at 0 < t < t_max, and the cosine of the
// angle between the ray and the surface normal there. A ray starting inside does not hit.
bool intersect(const Prim& p, const Ray& r, double t_max, double* t, double* cos_incidence);

// Sensor azimuth of a direction (x = sin a, y = cos a), degrees in [0, 360).
inline double azimuth_deg(double x, double y) {
  double a = std::atan2(x, y) / kDegToRad;
  return a < 0 ? a + 360.0 : (a >= 360.0 ? a - 360.0 : a);
}
// a - b wrapped to (-180, 180].
inline double wrap180(double a) {
  a = std::fmod(a, 360.0);
  if (a > 180.0) a -= 360.0;
  if (a <= -180.0) a += 360.0;
  return a;
}

// How a box looks from the origin: an azimuth interval [az_lo, az_hi] in degrees (az_lo in
// [0, 360), az_hi may exceed 360 when the interval crosses 0; all_az when the box surrounds the
// z axis) and an elevation interval in radians. Conservative: every ray that can hit the box
// lies inside both intervals.
struct AngularBounds {
  double az_lo = 0, az_hi = 360;
  bool all_az = true;
  double el_lo = -kPi / 2, el_hi = kPi / 2;
  bool contains(double az, double el) const {
    if (el < el_lo || el > el_hi) return false;
    if (all_az) return true;
    double rel = az - az_lo;
    if (rel < 0) rel += 360.0;
    return rel <= az_hi - az_lo;
  }
};
AngularBounds angular_bounds(const Aabb& b);

// Elevation interval (radians) of the part of box b whose azimuth lies in [az0_deg, az1_deg]
// (az1 - az0 < 180), or false when no part does. Narrower than angular_bounds() for long
// boxes (rails, walls): the caster uses it per azimuth bin.
bool wedge_elevation(const Aabb& b, double az0_deg, double az1_deg, double* el_lo, double* el_hi);

}  // namespace lxg::sim
