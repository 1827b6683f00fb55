#include "tools/kernel-bench/scene.h"

#include <cmath>

namespace lxg::ref {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Ray (origin 0, unit direction d) against a box: entry distance or -1.
double hit_box(const Box3& b, const double d[3]) {
  double lo = 0.0, hi = 1e9;
  const double mins[3] = {b.x0, b.y0, b.z0}, maxs[3] = {b.x1, b.y1, b.z1};
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(d[a]) < 1e-12) {
      if (0.0 < mins[a] || 0.0 > maxs[a]) return -1;
      continue;
    }
    double t0 = mins[a] / d[a], t1 = maxs[a] / d[a];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return -1;
  }
  return lo > 0 ? lo : -1;
}

}  // namespace

Scene background_scene() {
  Scene s;
  for (double x = -11.0; x <= 11.0; x += 2.75) s.boxes.push_back({x, x + 0.12, 13.0, 13.12, -1.8, -0.6});
  s.boxes.push_back({-9.5, -6.0, 4.0, 4.15, -1.0, -0.85});  // lowered barrier arm
  s.boxes.push_back({8.0, 8.8, 4.5, 5.1, -1.8, -0.2});      // signal cabinet
  return s;
}

Scene crossing_scene(std::mt19937& rng, int pedestrians, int cars) {
  Scene s = background_scene();
  std::uniform_real_distribution<double> ux(-10.0, 10.0), uy(5.5, 11.5);
  for (int i = 0; i < pedestrians; ++i) {
    const double x = ux(rng), y = uy(rng);
    s.boxes.push_back({x, x + 0.5, y, y + 0.4, -1.8, -0.05});
  }
  for (int i = 0; i < cars; ++i) {
    const double x = ux(rng), y = uy(rng);
    s.boxes.push_back({x, x + 4.2, y, y + 1.8, -1.5, -0.3});
  }
  return s;
}

std::vector<Point> scan_scene(const Scene& scene, std::mt19937& rng) {
  static const int kElevation[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Point> pts;
  for (int step = 0; step < 900; ++step) {  // 270 deg .. 90 deg through 0, 0.2 deg steps
    const double az_deg = std::fmod(270.0 + 0.2 * step, 360.0);
    const double az = az_deg * kPi / 180.0;
    for (int laser = 0; laser < 16; ++laser) {
      const double om = kElevation[laser] * kPi / 180.0;
      const double d[3] = {std::cos(om) * std::sin(az), std::cos(om) * std::cos(az), std::sin(om)};
      double best = d[2] < 0 ? scene.ground_z / d[2] : 1e9;
      for (const Box3& b : scene.boxes) {
        const double t = hit_box(b, d);
        if (t > 0 && t < best) best = t;
      }
      if (best > 100.0) continue;
      const double r = std::round((best + noise(rng)) * 500.0) / 500.0;  // 2 mm resolution
      Point p;
      p.x_mm = static_cast<std::int32_t>(std::lround(r * d[0] * 1000.0));
      p.y_mm = static_cast<std::int32_t>(std::lround(r * d[1] * 1000.0));
      p.z_mm = static_cast<std::int32_t>(std::lround(r * d[2] * 1000.0));
      p.distance_mm = static_cast<std::uint32_t>(std::lround(r * 1000.0));
      p.azimuth_cdeg = static_cast<std::uint16_t>(std::lround(az_deg * 100.0) % 36000);
      p.laser = static_cast<std::uint8_t>(laser);
      if (p.x_mm < -12500 || p.x_mm > 12500 || p.y_mm < 3000 || p.y_mm > 14000 ||
          p.z_mm < -1700 || p.z_mm > 2300)
        continue;
      pts.push_back(p);
    }
  }
  return pts;
}

}  // namespace lxg::ref
