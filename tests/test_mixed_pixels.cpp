// mixed_pixels: the in-between returns at depth edges go, the surfaces on both sides stay.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "lxguard/image/raster_map.h"
#include "lxguard/scene/foreground.h"
#include "lxguard/scene/mixed_pixels.h"
#include "tests/support/ray_point.h"

namespace {

using namespace lxg;

Point pt(std::uint8_t laser, std::uint32_t az, std::uint32_t d_mm) {
  return lxgtest::ray_point(laser, static_cast<std::uint16_t>(az % 36000u), d_mm);
}

// One laser's firings every 20 cdeg over [from, to) at one range.
void surface(std::vector<Point>* f, std::uint32_t from, std::uint32_t to, std::uint8_t laser, std::uint32_t d_mm) {
  for (std::uint32_t az = from; az < to; az += 20) f->push_back(pt(laser, az, d_mm));
}

// Firing order: by azimuth (the lasers of a firing sequence share it here).
void sort_firing(std::vector<Point>* f) {
  std::stable_sort(f->begin(), f->end(), [](const Point& a, const Point& b) { return a.azimuth_cdeg < b.azimuth_cdeg; });
}

IsolatedParams tolerance() {
  IsolatedParams p;  // 150 mm or 2 %
  p.enabled = true;
  return p;
}

std::vector<Point> run(std::vector<Point> f) {
  f.resize(drop_mixed_pixels(f.data(), f.size(), tolerance()));
  return f;
}

bool has(const std::vector<Point>& f, std::uint8_t laser, std::uint32_t az, std::uint32_t d_mm) {
  for (const Point& p : f)
    if (p.laser == laser && p.azimuth_cdeg == az && p.distance_mm == d_mm) return true;
  return false;
}

}  // namespace

TEST_CASE("mixed pixels: the return between a target's edge and what is behind it goes") {
  // A target at 5 m on laser 0 over 10.0..11.0 deg; one firing past its edge the beam straddles
  // it and the far scene and reads 8 m; a firing later it reads the far scene (gated: absent).
  std::vector<Point> f;
  surface(&f, 1000, 1100, 0, 5000);
  f.push_back(pt(0, 1100, 8000));
  // The same on the edge's other side (the footprint straddles either way), and laser 2 next to
  // it, whose near return is laser 0's: another laser's edge is not this one's.
  f.push_back(pt(0, 980, 7000));
  f.push_back(pt(2, 1110, 8000));
  f.push_back(pt(2, 1140, 8000));
  sort_firing(&f);
  const std::vector<Point> out = run(f);
  CHECK(out.size() == 5 + 2);
  CHECK_FALSE(has(out, 0, 1100, 8000));
  CHECK_FALSE(has(out, 0, 980, 7000));
  CHECK(has(out, 2, 1110, 8000));
  for (std::uint32_t az = 1000; az < 1100; az += 20) CHECK(has(out, 0, az, 5000));
}

TEST_CASE("mixed pixels: a surface behind an edge stays, a lone return there goes") {
  // A second target 1 m behind the first, seen over 11.0..12.0 deg: a run on its laser, not a
  // straddling beam: all of it stays, its first firing next to the edge too.
  std::vector<Point> f;
  surface(&f, 1000, 1100, 0, 5000);
  surface(&f, 1100, 1200, 0, 6000);
  sort_firing(&f);
  CHECK(run(f).size() == f.size());
  // Two returns behind the edge, the second two firings on (within kMixedPixelSurfaceCdeg) at
  // the first's range within the tolerance: a surface, both stay; three firings on, too far to
  // continue it: the first goes.
  std::vector<Point> g;
  surface(&g, 1000, 1100, 0, 5000);
  g.push_back(pt(0, 1100, 8000));
  g.push_back(pt(0, 1140, 8100));
  CHECK(run(g).size() == g.size());
  g.back() = pt(0, 1100 + kMixedPixelSurfaceCdeg + 5, 8100);
  const std::vector<Point> out = run(g);
  CHECK(out.size() == g.size() - 1);
  CHECK_FALSE(has(out, 0, 1100, 8000));
  // ... or at a range it does not continue (a second mixed pixel): the first goes.
  g.back() = pt(0, 1140, 9000);
  CHECK_FALSE(has(run(g), 0, 1100, 8000));
  // Less than the jump behind: one surface with a step, nothing goes.
  std::vector<Point> h;
  surface(&h, 1000, 1100, 0, 5000);
  h.push_back(pt(0, 1100, 5000 + kMixedPixelJumpMm));
  CHECK(run(h).size() == h.size());
}

TEST_CASE("mixed pixels: the window is the next firing, across the turn's seam, order kept") {
  // A near return at 359.9 deg on laser 5; behind it across 0 deg one firing later (goes), three
  // firings later (stays: beyond the window, and its own surface), and on laser 7 (stays).
  std::vector<Point> f = {
      pt(5, 35990, 6000),
      pt(5, 10, 9000),
      pt(7, 10, 9000),
      pt(5, 10 + kMixedPixelSurfaceCdeg + 5, 9000),
  };
  const std::vector<Point> out = run(f);
  CHECK(out.size() == 3);
  CHECK(has(out, 5, 35990, 6000));
  CHECK_FALSE(has(out, 5, 10, 9000));
  CHECK(has(out, 5, 10 + kMixedPixelSurfaceCdeg + 5, 9000));
  CHECK(has(out, 7, 10, 9000));
  CHECK(out[0].azimuth_cdeg == 35990);
  CHECK(out[1].laser == 7);
  CHECK(out[2].laser == 5);
  // A mixed pixel is no edge for the return behind it: of 6 m, 9 m and 12 m on consecutive
  // firings the 9 m one goes and the 12 m one, one firing past it, stays.
  std::vector<Point> g = {pt(5, 1000, 6000), pt(5, 1020, 9000), pt(5, 1040, 12000)};
  const std::vector<Point> out_g = run(g);
  CHECK(out_g.size() == 2);
  CHECK(has(out_g, 5, 1040, 12000));
  // A surface receding in steps under the jump (grazing ground): nothing goes.
  CHECK(run({pt(5, 1000, 9000), pt(5, 1020, 9000 + kMixedPixelJumpMm), pt(5, 1040, 9000 + 2 * kMixedPixelJumpMm)}).size() == 3);
}

namespace {
RangeGate g_far;               // a wall at 20 m on every ray
OwnedForegroundStage g_stage;  // (large: static)
}  // namespace

TEST_CASE("mixed pixels: the front end drops them behind the gate with the isolated filter, and counts them") {
  std::vector<std::uint16_t> table(kRangeGateCells, range_gate_units(20000));
  REQUIRE(g_far.set(Span<const std::uint16_t>(table.data(), table.size()), 200).is_ok());
  // A target at 5 m on lasers 0 and 2 (next to each other in elevation); one firing past its
  // edge both lasers read about 9 m: they back each other up, so the isolated filter keeps them.
  std::vector<Point> f;
  for (std::uint32_t az = 1000; az < 1100; az += 20) {
    f.push_back(pt(0, az, 5000));
    f.push_back(pt(2, az, 5000));
  }
  f.push_back(pt(0, 1100, 9000));
  f.push_back(pt(2, 1100, 9050));
  ForegroundParams prm;
  prm.isolated.enabled = true;
  prm.clusters = false;
  prm.segments.enabled = false;
  const RasterMap map;
  std::vector<Point> work(f.size());
  const Foreground& r = g_stage.run(Span<const Point>(f.data(), f.size()), Span<Point>(work.data(), work.size()), &g_far, prm, map);
  CHECK(r.gated_points == 0);
  CHECK(r.isolated_points == 0);
  CHECK(r.mixed_points == 2);
  CHECK(r.points.size() == 10);
  for (const Point& p : r.points) CHECK(p.distance_mm == 5000);
  // The isolated filter off (its switch is theirs): both stay.
  prm.isolated.enabled = false;
  const Foreground& off = g_stage.run(Span<const Point>(f.data(), f.size()), Span<Point>(work.data(), work.size()), &g_far, prm, map);
  CHECK(off.mixed_points == 0);
  CHECK(off.points.size() == 12);
}
