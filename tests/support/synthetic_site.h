// Test support (not a test file): CR point clouds of a cluttered crossing made in the test, for
// driving the detection and calibration code without a capture. The clutter has what makes the
// paper's single golden frame fail at a real site: dense static structure (rails, a relay hut, a
// post) whose returns land a little differently every sweep (the azimuth phase moves each return
// along x by up to a firing step, ranges scatter by centimetres), and a few dropouts.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "lxguard/base/point.h"
#include "lxguard/ingest/sweep.h"

namespace lxgtest {

class SyntheticSite {
 public:
  explicit SyntheticSite(unsigned seed, int jitter_x_mm = 70, int jitter_z_mm = 10)
      : rng_(seed), jx_(jitter_x_mm), jz_(jitter_z_mm) {}

  // One sweep of the static clutter, jittered.
  std::vector<lxg::Point> clutter() {
    std::vector<lxg::Point> p;
    for (int x = -12000; x <= 12000; x += 45) {  // two rails along the track
      add(&p, x, -1395, 8000);
      add(&p, x, -1380, 9500);
    }
    box(&p, -7750, -5250, -1650, 900, 70, 60, 4500);  // the relay hut's face
    box(&p, 2950, 3050, -1650, 1500, 50, 30, 6000);    // a signal post
    box(&p, -11000, -9000, -1650, -1200, 90, 45, 12000);  // a bush (sparser)
    return p;
  }
  // A box of returns (a car, a small object) at [x0, x1] x [z0, z1], spacing dx x dz, at depth y.
  void box(std::vector<lxg::Point>* p, int x0, int x1, int z0, int z1, int dx, int dz, int y_mm) {
    for (int z = z0; z <= z1; z += dz)
      for (int x = x0; x <= x1; x += dx) add(p, x, z, y_mm);
  }

 private:
  void add(std::vector<lxg::Point>* p, int x, int z, int y) {
    if (std::uniform_int_distribution<int>(0, 99)(rng_) < 2) return;  // dropout
    lxg::Point q;
    q.x_mm = x + std::uniform_int_distribution<int>(-jx_, jx_)(rng_);
    q.z_mm = z + std::uniform_int_distribution<int>(-jz_, jz_)(rng_);
    q.y_mm = y;
    q.distance_mm = static_cast<std::uint32_t>(y);
    p->push_back(q);
  }
  std::mt19937 rng_;
  int jx_, jz_;
};

// A fully seen frame of these points at lidar time t_us (the points must outlive the frame).
inline lxg::Frame frame_of(const std::vector<lxg::Point>& pts, std::uint32_t t_us) {
  lxg::Frame f;
  f.points = lxg::Span<const lxg::Point>(pts.data(), pts.size());
  f.stats.t_us = t_us;
  f.stats.points = static_cast<std::uint32_t>(pts.size());
  f.stats.returns = static_cast<std::uint32_t>(pts.size()) + 20000;  // the ground outside the CR
  f.stats.coverage_pct = 100;
  f.stats.covered_cdeg = 18000;
  f.stats.rpm = 600;
  return f;
}

}  // namespace lxgtest
