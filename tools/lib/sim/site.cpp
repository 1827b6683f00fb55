// The level crossing every scenario uses. Scene frame = nominal sensor frame, metres: the VLP-16
// stands on a pole at the origin, 1.85 m above the road, beside the crossing; x runs along the
// track, y away from the sensor across it, z up. The default CR (x -12.5..12.5, y 3..14,
// z -1.7..2.3) then holds the track, the road crossing it and both sidewalks; the road surface
// (z = -1.85) lies just under the CR floor, so the ground drops out as in the paper, while the
// ballast, sleepers and rails (15-46 cm above it) remain as fixed background.
//
//          y
//   24 ____|______________________________________  building facade
//   18     |  far street (along x, outside the CR)
//  14.6 ___|_____ low wall ____   ____ low wall __  hedge behind it
//   12     |              tree  |R|  stop line
//   8.5 ===|==== track (ballast, sleepers, rails) ==|==  rails flush across the road
//   5      |   hut       barrier|R| stop line
//   0      S (sensor)     sidewalk|road x 2..9|sidewalk
#include <cmath>
#include <tuple>
#include <utility>

#include "tools/lib/sim/rng.h"
#include "tools/lib/sim/scene.h"

namespace lxg::sim {

namespace {

struct Builder {
  Site* s;
  double g;  // ground z

  std::size_t box(double x0, double x1, double y0, double y1, double h0, double h1, Material m) {
    s->prims.push_back(make_box_lohi({x0, y0, g + h0}, {x1, y1, g + h1}, m));
    return s->prims.size() - 1;
  }
  std::size_t cylinder(double x, double y, double r, double h0, double h1, Material m) {
    s->prims.push_back(make_cylinder({x, y, g + h0}, r, h1 - h0, m));
    return s->prims.size() - 1;
  }
  std::size_t sphere(double x, double y, double h, double r, Material m) {
    s->prims.push_back(make_sphere({x, y, g + h}, r, m));
    return s->prims.size() - 1;
  }
  void sway(std::size_t prim, double amp, Rng& rng) {
    Sway w;
    w.prim = prim;
    w.base = s->prims[prim].c;
    w.amp_m = amp;
    w.dir_rad = rng.uniform(0, 2 * kPi);
    w.f1_hz = rng.uniform(0.15, 0.45);
    w.f2_hz = rng.uniform(0.7, 1.3);
    w.ph1 = rng.uniform(0, 2 * kPi);
    w.ph2 = rng.uniform(0, 2 * kPi);
    s->sway.push_back(w);
  }
};

// Materials (reported reflectivity in percent; > 100 is a retro-reflector).
constexpr Material kConcrete{35, 0, 0};
constexpr Material kBallast{22, 0, 0};
constexpr Material kSleeper{38, 0, 0};
constexpr Material kRail{20, 0, 0};
constexpr Material kPaving{28, 0, 0};
constexpr Material kFacade{45, 0, 0};
constexpr Material kGlassFacade{12, 0.6, 0};
constexpr Material kHut{52, 0, 0};
constexpr Material kPaintedPost{40, 0, 0};
constexpr Material kBarrierBox{62, 0, 0};
constexpr Material kBoom{140, 0, 0};    // red/white retro-reflective stripes
constexpr Material kCross{215, 0, 0};   // St Andrew's cross: retro-reflective sheeting
constexpr Material kLamp{30, 0, 0};
constexpr Material kFoliage{46, 0.22, 0.25};
constexpr Material kHedge{42, 0.15, 0.2};
constexpr Material kBark{25, 0, 0};

}  // namespace

Site make_level_crossing(std::uint64_t seed, GroundCover cover) {
  Site site;
  site.name = "level-crossing";
  Rng rng(seed, Stream::kSite);
  Ground& gr = site.ground;
  gr.enabled = true;
  gr.z = -1.85;
  gr.roughness_m = 0.008;
  gr.seed = rng.next();
  const double wet = cover == GroundCover::kWet ? 0.55 : 1.0;
  auto ground_mat = [&](double refl) {
    return Material{cover == GroundCover::kSnow ? 80.0 : refl * wet, 0, 0};
  };
  gr.base = ground_mat(18);
  gr.regions = {
      {"road", 2.0, 9.0, -80, 80, ground_mat(9)},
      {"far street", -80, 80, 16.5, 22.5, ground_mat(9)},
      {"crossing panels", 0.4, 10.6, 6.4, 10.6, ground_mat(26)},
      {"stop line +y", 5.5, 9.0, 4.7, 5.0, ground_mat(58)},
      {"stop line -y", 2.0, 5.5, 12.0, 12.3, ground_mat(58)},
      {"centre line", 5.45, 5.55, -80, 6.4, ground_mat(50)},
      {"centre line", 5.45, 5.55, 10.6, 80, ground_mat(50)},
  };
  Builder b{&site, gr.z};

  // Sidewalks: 12 cm slabs beside the road, flush with the crossing panels over the track.
  for (double x0 : {0.4, 9.0})
    for (auto [y0, y1] : {std::pair{-60.0, 6.4}, std::pair{10.6, 60.0}}) {
      b.box(x0, x0 + 1.6, y0, y1, 0.0, 0.12, kPaving);
      site.supports.push_back({x0, x0 + 1.6, y0, y1, 0.12});
    }

  // Track along x, centre y = 8.5: ballast bed, sleepers every 0.6 m near the crossing, rails;
  // across the road the rails lie flush in the crossing panels.
  constexpr double kTrackY = 8.5, kRailHalfGauge = 0.75;
  for (auto [x0, x1] : {std::pair{-80.0, 0.2}, std::pair{10.8, 80.0}}) {
    b.box(x0, x1, 6.9, 10.1, 0.0, 0.22, kBallast);
    site.supports.push_back({x0, x1, 6.9, 10.1, 0.22});
    site.supports.push_back({x0, x1, 7.2, 9.8, 0.30});
    for (double side : {-1.0, 1.0}) {
      const double y = kTrackY + side * kRailHalfGauge;
      b.box(x0, x1, y - 0.035, y + 0.035, 0.30, 0.46, kRail);
    }
  }
  for (double x = 0.0; x > -18.0; x -= 0.6) b.box(x - 0.125, x + 0.125, 7.2, 9.8, 0.18, 0.30, kSleeper);
  for (double x = 11.0; x < 18.0; x += 0.6) b.box(x - 0.125, x + 0.125, 7.2, 9.8, 0.18, 0.30, kSleeper);
  for (double side : {-1.0, 1.0}) {
    const double y = kTrackY + side * kRailHalfGauge;
    b.box(0.2, 10.8, y - 0.035, y + 0.035, 0.0, 0.012, Material{32 * wet, 0, 0});
  }

  // Relay hut beside the track (inside the CR: it hides what stands behind it).
  b.box(-7.75, -5.25, 3.6, 5.6, 0.0, 2.6, kHut);
  b.box(-7.85, -5.15, 3.5, 5.7, 2.6, 2.72, kConcrete);  // roof overhang

  // Half barriers (booms raised) and signal posts with the St Andrew's cross, both road sides.
  for (auto [x, y, sx, sy] : {std::tuple{1.0, 5.9, 0.7, 6.5}, std::tuple{10.0, 11.1, 10.3, 10.5}}) {
    b.box(x - 0.2, x + 0.2, y - 0.2, y + 0.2, 0.0, 1.0, kBarrierBox);
    b.box(x - 0.05, x + 0.05, y - 0.05, y + 0.05, 1.0, 6.0, kBoom);
    b.cylinder(sx, sy, 0.07, 0.0, 3.4, kPaintedPost);
    b.box(sx - 0.45, sx + 0.45, sy - 0.1, sy + 0.1, 1.95, 2.25, kPaintedPost);  // lights
    b.box(sx - 0.55, sx + 0.55, sy - 0.02, sy + 0.02, 2.5, 3.3, kCross);
  }
  // Bollards at the sidewalk edge, lamp posts, a signal cabinet further along the track.
  for (auto [x, y] : {std::pair{1.9, 4.0}, std::pair{1.9, 13.4}, std::pair{9.1, 3.6}})
    b.cylinder(x, y, 0.08, 0.12, 1.1, kPaintedPost);
  for (auto [x, y] : {std::pair{-11.0, 2.2}, std::pair{13.0, 14.2}, std::pair{-3.0, 15.4},
                      std::pair{20.0, 2.5}}) {
    b.cylinder(x, y, 0.09, 0.0, 6.5, kLamp);
    b.box(x - 0.3, x + 0.3, y - 0.12, y + 0.12, 6.3, 6.45, kLamp);
  }
  b.box(14.5, 15.3, 5.2, 5.8, 0.0, 1.5, kHut);

  // Low wall behind the CR, hedge behind the wall, buildings beyond; buildings behind the sensor.
  for (auto [x0, x1] : {std::pair{-60.0, 0.2}, std::pair{10.8, 60.0}}) {
    b.box(x0, x1, 14.6, 14.8, 0.0, 1.2, kConcrete);
    b.box(x0, x1, 24.0, 30.0, 0.0, 9.0, kFacade);
    b.box(x0, x1, 23.9, 24.0, 1.0, 2.6, kGlassFacade);  // shop windows
    b.box(x0 > 0 ? 11.5 : -60.0, x0 > 0 ? 60.0 : -0.5, -16.0, -10.0, 0.0, 7.0, kFacade);
  }
  for (double x = -30.0; x < 0.0; x += 3.0) b.sway(b.box(x, x + 2.9, 15.0, 16.0, 0.0, 1.8, kHedge), 0.02, rng);
  for (double x = 11.0; x < 30.0; x += 3.0) b.sway(b.box(x, x + 2.9, 15.0, 16.0, 0.0, 1.8, kHedge), 0.02, rng);

  // Vegetation inside and at the edge of the CR: a tree and bushes that sway slowly.
  b.cylinder(-9.5, 12.8, 0.15, 0.0, 3.0, kBark);
  b.sway(b.sphere(-9.5, 12.8, 4.3, 1.7, kFoliage), 0.06, rng);
  b.sway(b.sphere(-11.8, 4.2, 0.5, 0.7, kFoliage), 0.025, rng);
  b.sway(b.sphere(-2.5, 13.6, 0.45, 0.6, kFoliage), 0.025, rng);
  b.sway(b.sphere(12.0, 4.0, 0.5, 0.65, kFoliage), 0.03, rng);
  b.sway(b.sphere(-15.0, 12.5, 0.6, 0.8, kFoliage), 0.03, rng);
  return site;
}

}  // namespace lxg::sim
