#include <catch2/catch.hpp>

#include <cmath>

#include "tools/lib/object_metrics.h"

using namespace lxg::tools;

namespace {
// A target / an object 600 x 600 x 1700 mm centred at (x, y).
ObjTarget target(std::uint32_t id, int x, int y, int vx = 0) {
  return ObjTarget{id, "pedestrian", {x - 300, y - 300, -1500, x + 300, y + 300, 200}, {vx, 0, 0}};
}
ObjReported object(std::uint32_t track, int x, int y, int vx = 0, bool settled = true) {
  ObjReported o;
  o.track_id = track;
  o.bbox_mm = {x - 200, y - 250, -1400, x + 200, y + 250, 150};
  o.settled = settled;
  o.velocity_mm_s = {vx, 0, 0};
  return o;
}
}  // namespace

TEST_CASE("object metrics: assignment takes the most pairs, then the least cost") {
  // Row 0 could take column 0 cheaply, but then row 1 gets nothing: two pairs win.
  const std::vector<std::vector<double>> c = {{1, 5}, {2, kNoPair}};
  const auto a = min_cost_assignment(c, 2);
  CHECK(a[0] == 1);
  CHECK(a[1] == 0);
  const auto b = min_cost_assignment({{kNoPair}, {3}}, 1);  // rectangular, refused pairs stay out
  CHECK(b[0] == -1);
  CHECK(b[1] == 0);
}

TEST_CASE("object metrics: one object over two targets matches one of them") {
  ObjFrame f;
  f.targets = {target(1, 0, 8000), target(2, 700, 8000)};
  ObjReported merged = object(5, 350, 8000);
  merged.bbox_mm[0] = -300;
  merged.bbox_mm[3] = 1000;
  f.objects = {merged};
  const ObjectMetrics m = object_metrics({f});
  CHECK(m.gt == 2);
  CHECK(m.matched == 1);
  CHECK(m.fn() == 1);
  CHECK(m.fp() == 0);
  CHECK(m.mota() == Approx(0.5));
  // Far apart in y: no match at all (the XZ overlap alone would have matched it).
  ObjFrame g;
  g.targets = {target(1, 0, 8000)};
  g.objects = {object(5, 0, 11000)};
  CHECK(object_metrics({g}).matched == 0);
}

TEST_CASE("object metrics: ID switches, fragmentations, IDF1 and the speed error") {
  std::vector<ObjFrame> frames;
  for (int i = 0; i < 10; ++i) {
    ObjFrame f;
    const int x = i * 150;
    f.targets.push_back(target(1, x, 8000, 1500));
    // Track 7 follows the target for frames 0..5, frame 6 is missed, track 9 takes over.
    if (i < 6) f.objects.push_back(object(7, x, 8000, i < 5 ? 1200 : 1700, i >= 1));
    if (i > 6) f.objects.push_back(object(9, x, 8000, 1500, true));
    frames.push_back(f);
  }
  const ObjectMetrics m = object_metrics(frames);
  CHECK(m.gt == 10);
  CHECK(m.dt == 9);
  CHECK(m.matched == 9);
  CHECK(m.id_switches == 1);
  CHECK(m.fragmentations == 1);
  CHECK(m.idtp == 6);  // target 1 <-> track 7, 6 sweeps together
  CHECK(m.idf1() == Approx(12.0 / 19));
  CHECK(m.mota() == Approx(1.0 - 2.0 / 10));
  REQUIRE(m.speed_error_mm_s.size() == 8);  // frame 0's track is not settled
  CHECK(percentile(m.speed_error_mm_s, 0.5) == Approx(250.0));
  CHECK(percentile(m.speed_error_mm_s, 1.0) == Approx(300.0));
  CHECK(m.speed_hist[6] == 4);  // 300 mm/s errors
  CHECK(m.classes.at("pedestrian").id_switches == 1);
  CHECK(std::isnan(ObjectMetrics{}.mota()));
}
