// The shadow rule (shadow.h): a small object on the rays just past a larger one's silhouette
// joins it; one seen over its roof, one not far enough behind, one too large or across a wide gap
// stays apart.
#include <catch2/catch.hpp>

#include <vector>

#include "lxguard/base/fixed.h"
#include "lxguard/scene/isolated.h"
#include "lxguard/scene/shadow.h"
#include "tests/support/object_box.h"

using namespace lxg;

namespace {

Point ret(std::uint8_t rank, std::uint32_t az, std::uint32_t r) { return lxgtest::row_return(rank, az, r); }

// A car's side at 5 m: ranks lo..hi, azimuths from..to (every 0.2 deg), 20 mm along it per
// 0.01 deg (a vehicle's length in plan: kShadowMinLengthMm and more); `mm_per_cdeg` 1 makes a
// body of a pedestrian's width instead.
std::vector<Point> side(std::uint8_t lo, std::uint8_t hi, std::uint32_t from, std::uint32_t to, std::uint32_t r = 5000,
                        std::int32_t mm_per_cdeg = 20) {
  std::vector<Point> f;
  for (std::uint8_t k = lo; k <= hi; ++k)
    for (std::uint32_t az = from; az <= to; az += 20) {
      Point p = ret(k, az, r);
      p.x_mm = static_cast<PointCoord>(static_cast<std::int32_t>(az) * mm_per_cdeg);
      f.push_back(p);
    }
  return f;
}

struct Frame {
  std::vector<Point> points;
  ObjectList objects;
  void add(const std::vector<Point>& f) {
    points.insert(points.end(), f.begin(), f.end());
    REQUIRE(objects.push_back(lxgtest::object_of(f)).is_ok());
  }
  std::size_t join() { return join_shadows(&objects, Span<const Point>(points.data(), points.size())); }
};

}  // namespace

TEST_CASE("shadow: in-between returns one firing past a car's edge join the car") {
  Frame f;
  const auto car = side(3, 5, 900, 1000);
  const std::vector<Point> edge = {ret(4, 1010, 8000), ret(4, 1030, 8400), ret(5, 1040, 7600)};
  f.add(car);
  f.add(edge);
  CHECK(f.join() == 1);
  REQUIRE(f.objects.size() == 1);
  const Object& o = f.objects[0];
  CHECK(o.points == car.size() + edge.size());
  CHECK(o.bbox_mm[0] == 1010);  // the union of the boxes: the car's (x 18000..20000) and its edge's
  CHECK(o.bbox_mm[4] == 8400);
  CHECK(o.size_mm[1] == 8400 - 5000);
  const Object c = lxgtest::object_of(car);
  const Object e = lxgtest::object_of(edge);
  const std::int64_t nc = static_cast<std::int64_t>(car.size()), ne = static_cast<std::int64_t>(edge.size());
  CHECK(o.centroid_mm[1] == div_round(c.centroid_mm[1] * nc + e.centroid_mm[1] * ne, nc + ne));  // weighted by returns
  CHECK(o.centroid_mm[1] != c.centroid_mm[1]);
}

TEST_CASE("shadow: a pedestrian casts no shadow: the one behind him in a group stays apart") {
  Frame f;
  f.add(side(3, 5, 900, 1000, 5000, 1));  // 18 returns, 100 mm wide
  f.add({ret(4, 1010, 6000), ret(4, 1030, 6100), ret(5, 1040, 6050)});
  CHECK(f.join() == 0);
  CHECK(f.objects.size() == 2);
}

TEST_CASE("shadow: what lies less than kShadowDepthMm behind stays apart") {
  Frame f;
  f.add(side(3, 5, 900, 1000));
  f.add({ret(4, 1010, 5200), ret(4, 1030, 5250), ret(4, 1050, 5280)});
  CHECK(f.join() == 0);
  CHECK(f.objects.size() == 2);
}

TEST_CASE("shadow: a target seen over a car's roof, on a row of its own, stays apart") {
  Frame f;
  f.add(side(2, 4, 900, 1100));
  // Rank 5 over the car's top row (rank 4) at the same azimuths, 4 m behind: the roof is the
  // laser below, the one the rule does not count.
  f.add({ret(5, 980, 9000), ret(5, 1000, 9000), ret(5, 1020, 9010), ret(5, 1040, 9020)});
  CHECK(f.join() == 0);
  CHECK(f.objects.size() == 2);
}

TEST_CASE("shadow: returns through a gap in an object (a window, between wheels) join it; a wide gap does not") {
  Frame f;
  auto car = side(3, 5, 900, 1000);
  const auto rest = side(3, 5, 1250, 1350);
  car.insert(car.end(), rest.begin(), rest.end());
  f.add(car);
  f.add({ret(4, 1110, 9000), ret(4, 1130, 9100), ret(4, 1150, 9050)});  // 110..150 cdeg from either side
  CHECK(f.join() == 1);
  CHECK(f.objects.size() == 1);

  Frame g;
  auto far = side(3, 5, 900, 1000);
  const auto beyond = side(3, 5, 1400, 1500);
  far.insert(far.end(), beyond.begin(), beyond.end());
  g.add(far);
  g.add({ret(4, 1110, 9000), ret(4, 1130, 9100), ret(4, 1150, 9050)});  // 250 cdeg short of the far side
  CHECK(g.join() == 0);
  CHECK(g.objects.size() == 2);
}

TEST_CASE("shadow: a returns' run shadowed by two cars joins the larger; a run partly in the open stays") {
  Frame f;
  f.add(side(3, 5, 900, 1000));   // 18 returns
  f.add(side(3, 5, 2000, 2200));  // 33 returns
  f.add({ret(4, 1010, 9000), ret(4, 1030, 9100), ret(4, 2220, 9000), ret(4, 2240, 9050)});
  CHECK(f.join() == 1);
  REQUIRE(f.objects.size() == 2);
  CHECK(f.objects[1].points == 33 + 4);

  Frame g;
  g.add(side(3, 5, 900, 1000));
  g.add({ret(4, 1010, 9000), ret(4, 1030, 9100), ret(4, 1300, 9000)});  // the last one in the open
  CHECK(g.join() == 0);
  CHECK(g.objects.size() == 2);
}

TEST_CASE("shadow: only small objects join, and only a larger one") {
  Frame f;
  f.add(side(3, 5, 900, 1000));  // 18 returns
  std::vector<Point> big;
  for (std::uint32_t i = 0; i <= kShadowMaxPoints; ++i) big.push_back(ret(4, 1010 + (i % 2) * 20, 8000 + 10 * i));
  f.add(big);  // kShadowMaxPoints + 1 returns beside the edge: an object of its own
  CHECK(f.join() == 0);
  CHECK(f.objects.size() == 2);

  Frame g;  // the "front" object no larger than the one behind: nothing to join
  g.add({ret(4, 980, 5000), ret(4, 1000, 5000), ret(4, 990, 5010)});
  g.add({ret(4, 1010, 8000), ret(4, 1030, 8400), ret(4, 1020, 8100)});
  CHECK(g.join() == 0);
  CHECK(g.objects.size() == 2);
}
