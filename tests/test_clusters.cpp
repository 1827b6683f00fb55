// Clusters (clusters.h): deep foreground returns linked by the isolated filter's neighbour
// relation, kept by count and span, as pixel boxes; and their hand-over to the image chain's
// component list.
#include <catch2/catch.hpp>

#include <vector>

#include "lxguard/scene/clusters.h"
#include "lxguard/scene/foreground.h"
#include "tests/support/ray_point.h"

using namespace lxg;

namespace {

OwnedClusterFinder g_finder;
RangeGate g_gate;
OwnedRangeGateLearner g_learner;

// A point with its ray and its coordinates (mm).
Point at(std::uint8_t laser, std::uint16_t azimuth_cdeg, std::uint32_t distance_mm, std::int32_t x, std::int32_t z) {
  Point p = lxgtest::ray_point(laser, azimuth_cdeg, distance_mm);
  p.x_mm = x;
  p.y_mm = static_cast<std::int32_t>(distance_mm);
  p.z_mm = z;
  return p;
}

// A gate whose only static surface is a wall at 10 m on every laser between 0 and 20 deg.
void wall_gate() {
  std::vector<Point> sweep;
  for (std::uint8_t l = 0; l < 16; ++l)
    for (std::uint16_t a = 0; a < 2000; a += 20) sweep.push_back(lxgtest::ray_point(l, a, 10000));
  RangeGateParams p;
  REQUIRE(g_learner.begin(p, 2).is_ok());
  REQUIRE(g_learner.add_sweep(Span<const Point>(sweep.data(), sweep.size()), 1).is_ok());
  REQUIRE(g_learner.add_sweep(Span<const Point>(sweep.data(), sweep.size()), 2).is_ok());
  REQUIRE(g_learner.finish(&g_gate).is_ok());
}

ClusterParams params(std::uint8_t min_points = 3, std::uint16_t min_size_mm = 60) {
  ClusterParams c;
  c.link.enabled = true;
  c.rule.small_points = min_points;
  c.rule.small_size_mm = min_size_mm;
  return c;
}

// Three returns of one firing column on lasers -3, -1, +1 deg (ids 12, 14, 1) at `range`, in
// firing order, at x_mm, z 100 mm apart.
std::vector<Point> column(std::uint16_t azimuth_cdeg, std::uint32_t range, std::int32_t x) {
  return {at(12, azimuth_cdeg, range, x, -200), at(14, azimuth_cdeg, range + 20, x, -100),
          at(1, azimuth_cdeg, range + 10, x, 0)};
}

}  // namespace

TEST_CASE("clusters: a column of deep returns on neighbouring lasers is a cluster; its box") {
  wall_gate();
  const RasterMap map;  // 25 m x 4 m in 160 x 160: 156.25 mm x 25 mm per pixel
  const std::vector<Point> pts = column(500, 6000, 1000);
  g_finder.find(Span<const Point>(pts.data(), pts.size()), g_gate, params(), map);
  REQUIRE(g_finder.boxes().size() == 1);
  const Component& c = g_finder.boxes()[0];
  Pixel lo, hi;
  REQUIRE(map_point(map, 1000, 0, &lo));
  REQUIRE(map_point(map, 1000, -200, &hi));
  CHECK(c.x == lo.col);
  CHECK(c.w == 1);
  CHECK(c.y == lo.row);
  CHECK(c.y + c.h - 1 == hi.row);
  CHECK(c.area_x2 == 0);  // under any min area: objects.h judges it as a small candidate
  CHECK(g_finder.clustered() == 3);

  // Four points are asked for: three are not enough.
  g_finder.find(Span<const Point>(pts.data(), pts.size()), g_gate, params(4), map);
  CHECK(g_finder.boxes().empty());
  // A span under the minimum (200 mm in z here) keeps nothing.
  g_finder.find(Span<const Point>(pts.data(), pts.size()), g_gate, params(3, 201), map);
  CHECK(g_finder.boxes().empty());
  // A span in depth counts too: a run along y of 3 returns of one laser, 100 mm apart in range.
  const std::vector<Point> along = {at(12, 500, 6000, 1000, -200), at(12, 520, 6100, 1000, -200),
                                    at(12, 540, 6200, 1000, -200)};
  g_finder.find(Span<const Point>(along.data(), along.size()), g_gate, params(3, 200), map);
  CHECK(g_finder.boxes().size() == 1);
  // min_size_mm 0: no clusters at all.
  g_finder.find(Span<const Point>(pts.data(), pts.size()), g_gate, params(1, 0), map);
  CHECK(g_finder.boxes().empty());
}

TEST_CASE("clusters: shallow returns, lone returns and far-apart returns make none") {
  wall_gate();
  const RasterMap map;
  // Just in front of the wall (within the depth of 500 mm): what leaks from static clutter.
  std::vector<Point> shallow = column(500, 9600, 1000);
  g_finder.find(Span<const Point>(shallow.data(), shallow.size()), g_gate, params(), map);
  CHECK(g_finder.boxes().empty());
  CHECK(g_finder.clustered() == 0);
  // Lasers two apart in elevation (-3 and +1 deg): no link.
  std::vector<Point> gaps = {at(12, 500, 6000, 1000, -200), at(1, 500, 6000, 1000, 0), at(12, 700, 6000, 1200, -200)};
  g_finder.find(Span<const Point>(gaps.data(), gaps.size()), g_gate, params(2), map);
  CHECK(g_finder.boxes().empty());
  // Ranges too far apart (2 % of 6 m = 120 mm, so 150 mm is the tolerance): 6.0 / 6.2 / 6.4 m.
  std::vector<Point> depth = {at(12, 500, 6000, 1000, -200), at(14, 500, 6200, 1000, -100), at(1, 500, 6400, 1000, 0)};
  g_finder.find(Span<const Point>(depth.data(), depth.size()), g_gate, params(2, 1), map);
  CHECK(g_finder.boxes().empty());
}

TEST_CASE("clusters: two groups apart in azimuth, in order; a run along one laser") {
  wall_gate();
  const RasterMap map;
  std::vector<Point> pts = column(300, 5000, -2000);
  const std::vector<Point> b = column(900, 5000, 2000);  // 6 deg later: beyond the 60 cdeg window
  pts.insert(pts.end(), b.begin(), b.end());
  // A run of 5 firings 0.2 deg apart on laser 6 (-9 deg) at 7 m, 24 mm apart in x.
  for (int k = 0; k < 5; ++k) pts.push_back(at(6, static_cast<std::uint16_t>(1500 + 20 * k), 7000, 4000 + 24 * k, -1000));
  g_finder.find(Span<const Point>(pts.data(), pts.size()), g_gate, params(), map);
  REQUIRE(g_finder.boxes().size() == 3);
  Pixel p;
  REQUIRE(map_point(map, -2000, 0, &p));
  CHECK(g_finder.boxes()[0].x == p.col);
  REQUIRE(map_point(map, 2000, 0, &p));
  CHECK(g_finder.boxes()[1].x == p.col);
  REQUIRE(map_point(map, 4000, -1000, &p));
  CHECK(g_finder.boxes()[2].x == p.col);
  CHECK(g_finder.boxes()[2].h == 1);
}

TEST_CASE("clusters: handed to the component list only where the image chain has nothing") {
  wall_gate();
  const RasterMap map;
  std::vector<Point> pts = column(300, 5000, -2000);
  const std::vector<Point> b = column(900, 5000, 2000);
  pts.insert(pts.end(), b.begin(), b.end());
  g_finder.find(Span<const Point>(pts.data(), pts.size()), g_gate, params(), map);
  REQUIRE(g_finder.boxes().size() == 2);
  ComponentList comps;
  Component image;  // an image component covering the second cluster
  image.x = g_finder.boxes()[1].x > 2 ? static_cast<std::uint16_t>(g_finder.boxes()[1].x - 2) : 0;
  image.y = 0;
  image.w = 5;
  image.h = 160;
  image.area_x2 = 5000;
  REQUIRE(comps.push_back(image).is_ok());
  CHECK(append_clusters(g_finder.boxes(), &comps) == 1);
  REQUIRE(comps.size() == 2);
  CHECK(comps[1].x == g_finder.boxes()[0].x);
  // A full list counts what it cannot take.
  ComponentList full;
  while (!full.full()) REQUIRE(full.push_back(Component{200, 200, 1, 1, 1, 0}).is_ok());
  CHECK(append_clusters(g_finder.boxes(), &full) == 0);
  CHECK(full.dropped() == 2);
}

TEST_CASE("clusters: more deep points than it can hold are counted, not clustered") {
  wall_gate();
  const RasterMap map;
  std::vector<Point> pts;
  for (std::size_t i = 0; i < kMaxClusterPoints + 10; ++i)
    pts.push_back(at(static_cast<std::uint8_t>(i % 16), static_cast<std::uint16_t>(i * 4 % 36000), 3000, 0, 0));
  g_finder.find(Span<const Point>(pts.data(), pts.size()), g_gate, params(), map);
  CHECK(g_finder.clustered() == kMaxClusterPoints);
  CHECK(g_finder.skipped() == 10);
}

TEST_CASE("clusters: boxes that meet are handed over as one (one target was reported twice)") {
  // The veloview capture (issue 17): one target near the sensor, split in 3D by a gap of two
  // firings on its laser, made two clusters with the same one-pixel box: two objects measured
  // from the same points, with the identical bbox, tracked as two.
  ComponentList clusters;
  REQUIRE(clusters.push_back(Component{78, 80, 1, 1, 0, 0}).is_ok());
  REQUIRE(clusters.push_back(Component{90, 10, 2, 2, 0, 0}).is_ok());   // elsewhere: its own
  REQUIRE(clusters.push_back(Component{78, 80, 1, 1, 0, 0}).is_ok());   // the same box again
  REQUIRE(clusters.push_back(Component{78, 79, 3, 2, 0, 0}).is_ok());   // meets the first
  REQUIRE(clusters.push_back(Component{80, 77, 10, 3, 0, 0}).is_ok());  // meets the union only
  ComponentList comps;
  CHECK(append_clusters(clusters, &comps) == 2);
  REQUIRE(comps.size() == 2);
  CHECK(comps[0].x == 78);
  CHECK(comps[0].y == 77);
  CHECK(comps[0].w == 12);
  CHECK(comps[0].h == 4);
  CHECK(comps[1].x == 90);
  // A box that joins two appended ones folds them into the first.
  ComponentList bridge;
  REQUIRE(bridge.push_back(Component{10, 10, 2, 2, 0, 0}).is_ok());
  REQUIRE(bridge.push_back(Component{20, 10, 2, 2, 0, 0}).is_ok());
  REQUIRE(bridge.push_back(Component{11, 10, 10, 1, 0, 0}).is_ok());
  ComponentList out;
  CHECK(append_clusters(bridge, &out) == 1);
  REQUIRE(out.size() == 1);
  CHECK(out[0].x == 10);
  CHECK(out[0].w == 12);
}

TEST_CASE("clusters: the front end runs the clusters and the segments only with their scratch free") {
  // The Pipeline lends the front end's scratch from the calibration phases' storage: while a
  // calibration holds it (params.clusters false) neither the clusters nor the segmenter may
  // touch it; the foreground points are the same either way.
  wall_gate();
  static OwnedForegroundStage front;
  const RasterMap map;
  std::vector<Point> pts = column(500, 6000, 1000);
  const std::vector<Point> more = column(520, 6010, 1010);
  pts.insert(pts.end(), more.begin(), more.end());
  ForegroundParams p;
  p.isolated.enabled = false;
  p.objects.small_points = 3;
  p.objects.small_size_mm = 60;
  std::vector<Point> work = pts;
  const Foreground& with = front.run(Span<const Point>(pts.data(), pts.size()), Span<Point>(work.data(), work.size()),
                                     &g_gate, p, map);
  REQUIRE(with.clusters != nullptr);
  REQUIRE(with.segments != nullptr);
  CHECK(with.clusters->size() == 1);
  CHECK(with.segments->size() == 1);
  const std::size_t kept = with.points.size();
  p.clusters = false;
  work = pts;
  const Foreground& without = front.run(Span<const Point>(pts.data(), pts.size()), Span<Point>(work.data(), work.size()),
                                        &g_gate, p, map);
  CHECK(without.clusters == nullptr);
  CHECK(without.segments == nullptr);
  CHECK_FALSE(without.segments_overflow);
  CHECK(without.points.size() == kept);
}
