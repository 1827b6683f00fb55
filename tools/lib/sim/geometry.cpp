#include "tools/lib/sim/geometry.h"

#include <algorithm>

namespace lxg::sim {

Mat3 Mat3::rotation_deg(double rx, double ry, double rz) {
  const double cx = std::cos(rx * kDegToRad), sx = std::sin(rx * kDegToRad);
  const double cy = std::cos(ry * kDegToRad), sy = std::sin(ry * kDegToRad);
  const double cz = std::cos(rz * kDegToRad), sz = std::sin(rz * kDegToRad);
  Mat3 r;
  r.m[0][0] = cz * cy;
  r.m[0][1] = cz * sy * sx - sz * cx;
  r.m[0][2] = cz * sy * cx + sz * sx;
  r.m[1][0] = sz * cy;
  r.m[1][1] = sz * sy * sx + cz * cx;
  r.m[1][2] = sz * sy * cx - cz * sx;
  r.m[2][0] = -sy;
  r.m[2][1] = cy * sx;
  r.m[2][2] = cy * cx;
  return r;
}

Mat3 Mat3::transposed() const {
  Mat3 t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.m[i][j] = m[j][i];
  return t;
}

bool Mat3::is_identity() const {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (m[i][j] != (i == j ? 1.0 : 0.0)) return false;
  return true;
}

void Aabb::add(Vec3 p) {
  lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
  hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
}

void Aabb::add(const Aabb& b) {
  if (b.empty()) return;
  add(b.lo);
  add(b.hi);
}

Aabb Aabb::grown(double m) const {
  if (empty()) return *this;
  Aabb g;
  g.lo = {lo.x - m, lo.y - m, lo.z - m};
  g.hi = {hi.x + m, hi.y + m, hi.z + m};
  return g;
}

Aabb Aabb::intersected(const Aabb& b) const {
  Aabb r;
  r.lo = {std::max(lo.x, b.lo.x), std::max(lo.y, b.lo.y), std::max(lo.z, b.lo.z)};
  r.hi = {std::min(hi.x, b.hi.x), std::min(hi.y, b.hi.y), std::min(hi.z, b.hi.z)};
  return r;
}

Aabb Aabb::rotated(const Mat3& r) const {
  if (empty()) return *this;
  Aabb out;
  for (int i = 0; i < 8; ++i)
    out.add(r * Vec3{(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  return out;
}

Aabb Prim::bounds() const {
  Aabb b;
  double ex = half.x, ey = half.y;
  if (shape == Shape::kBox) {
    const double ac = std::fabs(cos_yaw), as = std::fabs(sin_yaw);
    ex = ac * half.x + as * half.y;
    ey = as * half.x + ac * half.y;
  }
  b.lo = {c.x - ex, c.y - ey, c.z - half.z};
  b.hi = {c.x + ex, c.y + ey, c.z + half.z};
  return b;
}

Prim make_box(Vec3 centre, Vec3 size, double yaw_rad, Material mat, std::int32_t owner) {
  Prim p;
  p.shape = Shape::kBox;
  p.c = centre;
  p.half = size * 0.5;
  p.cos_yaw = std::cos(yaw_rad);
  p.sin_yaw = std::sin(yaw_rad);
  p.mat = mat;
  p.owner = owner;
  return p;
}

Prim make_box_lohi(Vec3 lo, Vec3 hi, Material mat, std::int32_t owner) {
  return make_box((lo + hi) * 0.5, hi - lo, 0.0, mat, owner);
}

Prim make_cylinder(Vec3 base_centre, double radius, double height, Material mat,
                   std::int32_t owner) {
  Prim p;
  p.shape = Shape::kCylinder;
  p.c = {base_centre.x, base_centre.y, base_centre.z + height * 0.5};
  p.half = {radius, radius, height * 0.5};
  p.mat = mat;
  p.owner = owner;
  return p;
}

Prim make_sphere(Vec3 centre, double radius, Material mat, std::int32_t owner) {
  Prim p;
  p.shape = Shape::kSphere;
  p.c = centre;
  p.half = {radius, radius, radius};
  p.mat = mat;
  p.owner = owner;
  return p;
}

namespace {

constexpr double kEps = 1e-9;

bool intersect_box(const Prim& p, const Ray& r, double t_max, double* t_out, double* cos_out) {
  const double px = r.o.x - p.c.x, py = r.o.y - p.c.y;
  const double o[3] = {p.cos_yaw * px + p.sin_yaw * py, -p.sin_yaw * px + p.cos_yaw * py,
                       r.o.z - p.c.z};
  const double d[3] = {p.cos_yaw * r.d.x + p.sin_yaw * r.d.y,
                       -p.sin_yaw * r.d.x + p.cos_yaw * r.d.y, r.d.z};
  const double h[3] = {p.half.x, p.half.y, p.half.z};
  double t0 = kEps, t1 = t_max;
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(d[k]) < 1e-12) {
      if (o[k] < -h[k] || o[k] > h[k]) return false;
      continue;
    }
    const double inv = 1.0 / d[k];
    double ta = (-h[k] - o[k]) * inv, tb = (h[k] - o[k]) * inv;
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) {
      t0 = ta;
      axis = k;
    }
    if (tb < t1) t1 = tb;
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // the ray starts inside
  *t_out = t0;
  *cos_out = std::fabs(d[axis]);
  return true;
}

bool intersect_cylinder(const Prim& p, const Ray& r, double t_max, double* t_out,
                        double* cos_out) {
  const double px = r.o.x - p.c.x, py = r.o.y - p.c.y, pz = r.o.z - p.c.z;
  const double rad = p.half.x, hz = p.half.z;
  double best = t_max;
  bool found = false;
  const double a = r.d.x * r.d.x + r.d.y * r.d.y;
  if (a > 1e-15) {
    const double b = px * r.d.x + py * r.d.y;
    const double c = px * px + py * py - rad * rad;
    const double disc = b * b - a * c;
    if (disc >= 0 && c > 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = pz + t * r.d.z;
      if (t > kEps && t < best && z >= -hz && z <= hz) {
        best = t;
        *cos_out = std::fabs((px + t * r.d.x) * r.d.x + (py + t * r.d.y) * r.d.y) / rad;
        found = true;
      }
    }
  }
  if (std::fabs(r.d.z) > 1e-15 && (pz > hz || pz < -hz)) {
    const double cap = pz > hz ? hz : -hz;
    const double t = (cap - pz) / r.d.z;
    if (t > kEps && t < best) {
      const double hx = px + t * r.d.x, hy = py + t * r.d.y;
      if (hx * hx + hy * hy <= rad * rad) {
        best = t;
        *cos_out = std::fabs(r.d.z);
        found = true;
      }
    }
  }
  if (found) *t_out = best;
  return found;
}

bool intersect_sphere(const Prim& p, const Ray& r, double t_max, double* t_out, double* cos_out) {
  const Vec3 oc = r.o - p.c;
  const double rad = p.half.x;
  const double b = dot(oc, r.d);
  const double c = dot(oc, oc) - rad * rad;
  if (c <= 0) return false;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double t = -b - std::sqrt(disc);
  if (t <= kEps || t >= t_max) return false;
  const Vec3 n = (oc + r.d * t) * (1.0 / rad);
  *t_out = t;
  *cos_out = std::fabs(dot(n, r.d));
  return true;
}

}  // namespace

bool intersect(const Prim& p, const Ray& r, double t_max, double* t, double* cos_incidence) {
  switch (p.shape) {
    case Shape::kBox: return intersect_box(p, r, t_max, t, cos_incidence);
    case Shape::kCylinder: return intersect_cylinder(p, r, t_max, t, cos_incidence);
    case Shape::kSphere: return intersect_sphere(p, r, t_max, t, cos_incidence);
  }
  return false;
}

AngularBounds angular_bounds(const Aabb& b) {
  AngularBounds a;
  if (b.empty()) {
    a.all_az = false;
    a.az_lo = a.az_hi = 0;
    a.el_lo = 1;
    a.el_hi = -1;  // contains nothing
    return a;
  }
  const double xs[2] = {b.lo.x, b.hi.x}, ys[2] = {b.lo.y, b.hi.y};
  double rho_max = 0;
  for (double x : xs)
    for (double y : ys) rho_max = std::max(rho_max, std::hypot(x, y));
  const double dx = b.lo.x > 0 ? b.lo.x : (b.hi.x < 0 ? -b.hi.x : 0.0);
  const double dy = b.lo.y > 0 ? b.lo.y : (b.hi.y < 0 ? -b.hi.y : 0.0);
  const double rho_min = std::hypot(dx, dy);
  const double margin = 1e-9;
  a.el_hi = std::atan2(b.hi.z, b.hi.z >= 0 ? rho_min : rho_max) + margin;
  a.el_lo = std::atan2(b.lo.z, b.lo.z >= 0 ? rho_max : rho_min) - margin;
  if (rho_min <= 0) {
    a.all_az = true;
    return a;
  }
  // Seen from outside, a rectangle's azimuth interval is spanned by its corners (< 180 deg).
  const double ref = azimuth_deg(xs[0], ys[0]);
  double lo = 0, hi = 0;
  for (double x : xs)
    for (double y : ys) {
      const double rel = wrap180(azimuth_deg(x, y) - ref);
      lo = std::min(lo, rel);
      hi = std::max(hi, rel);
    }
  a.all_az = false;
  a.az_lo = ref + lo - 1e-7;
  if (a.az_lo < 0) a.az_lo += 360.0;
  if (a.az_lo >= 360.0) a.az_lo -= 360.0;
  a.az_hi = a.az_lo + (hi - lo) + 2e-7;
  return a;
}

namespace {
struct P2 {
  double x, y;
};
// Keeps the part of a convex polygon where n.x * x + n.y * y >= 0 (Sutherland-Hodgman).
int clip_half_plane(const P2* in, int n, double nx, double ny, P2* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const P2 a = in[i], b = in[(i + 1) % n];
    const double fa = nx * a.x + ny * a.y, fb = nx * b.x + ny * b.y;
    if (fa >= 0) out[m++] = a;
    if ((fa >= 0) != (fb >= 0)) {
      const double f = fa / (fa - fb);
      out[m++] = {a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f};
    }
  }
  return m;
}
double segment_distance(P2 a, P2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  double f = len2 > 0 ? -(a.x * dx + a.y * dy) / len2 : 0;
  f = std::clamp(f, 0.0, 1.0);
  return std::hypot(a.x + dx * f, a.y + dy * f);
}
}  // namespace

bool wedge_elevation(const Aabb& b, double az0_deg, double az1_deg, double* el_lo, double* el_hi) {
  if (b.empty()) return false;
  P2 poly[4] = {{b.lo.x, b.lo.y}, {b.hi.x, b.lo.y}, {b.hi.x, b.hi.y}, {b.lo.x, b.hi.y}};
  P2 mid[8], out[12];
  const double a0 = az0_deg * kDegToRad, a1 = az1_deg * kDegToRad;
  // Clockwise of the direction (sin a0, cos a0), and counter-clockwise of (sin a1, cos a1).
  int n = clip_half_plane(poly, 4, std::cos(a0), -std::sin(a0), mid);
  n = clip_half_plane(mid, n, -std::cos(a1), std::sin(a1), out);
  if (n == 0) return false;
  double rho_min = std::numeric_limits<double>::infinity(), rho_max = 0;
  for (int i = 0; i < n; ++i) {
    rho_max = std::max(rho_max, std::hypot(out[i].x, out[i].y));
    rho_min = std::min(rho_min, segment_distance(out[i], out[(i + 1) % n]));
  }
  if (b.lo.x <= 0 && b.hi.x >= 0 && b.lo.y <= 0 && b.hi.y >= 0) rho_min = 0;
  *el_hi = std::atan2(b.hi.z, b.hi.z >= 0 ? rho_min : rho_max);
  *el_lo = std::atan2(b.lo.z, b.lo.z >= 0 ? rho_max : rho_min);
  return true;
}

}  // namespace lxg::sim
