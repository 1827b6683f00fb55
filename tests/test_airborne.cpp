// The airborne rule (airborne.h): a small object with free space under it is weather; one on the
// ground, one with something under it, a large one, a low one and one at the CR's side are not.
#include <catch2/catch.hpp>

#include <vector>

#include "lxguard/scene/airborne.h"
#include "lxguard/scene/isolated.h"
#include "tests/support/ray_point.h"

using namespace lxg;

namespace {

RangeGate g_gate;
const AirborneScene kScene{-1700, PlanBox{-12500, 12500, 3000, 14000}, 1000};
constexpr std::uint8_t kRank = 4;  // the object's laser: -7 deg; the one below is -9 deg (rank 3)

// A return of the laser of `rank` at azimuth az, range r, placed at (x, y, z) mm.
Point ret(std::uint8_t rank, std::uint16_t az, std::uint32_t r, std::int32_t x, std::int32_t y, std::int32_t z) {
  Point p = lxgtest::ray_point(laser_of_rank(rank), az, r);
  p.x_mm = static_cast<PointCoord>(x);
  p.y_mm = static_cast<PointCoord>(y);
  p.z_mm = static_cast<PointCoord>(z);
  return p;
}

// A clump-sized run of 5 returns on one laser at 8 m, 1.2 m over the CR floor.
std::vector<Point> run(std::uint8_t rank = kRank, std::int32_t z = -500) {
  std::vector<Point> f;
  for (int i = 0; i < 5; ++i)
    f.push_back(ret(rank, static_cast<std::uint16_t>(1000 + 20 * i), 8000, 1000 + 30 * i, 8000, z));
  return f;
}

Object box_of(const std::vector<Point>& f) {
  Object o;
  o.points = static_cast<std::uint32_t>(f.size());
  o.bbox_mm = {f[0].x_mm, f[0].y_mm, f[0].z_mm, f[0].x_mm, f[0].y_mm, f[0].z_mm};
  for (const Point& p : f) {
    for (int a = 0; a < 3; ++a) {
      const std::int32_t v = a == 0 ? p.x_mm : a == 1 ? p.y_mm : p.z_mm;
      if (v < o.bbox_mm[a]) o.bbox_mm[a] = v;
      if (v > o.bbox_mm[a + 3]) o.bbox_mm[a + 3] = v;
    }
  }
  for (int a = 0; a < 3; ++a) o.size_mm[a] = o.bbox_mm[a + 3] - o.bbox_mm[a];
  return o;
}

// The gate: every cell of the laser below (rank 3) at azimuths 800..1300 sees `below_mm`
// (0: it never returned), the object's own laser the ground far behind.
void set_gate(std::uint32_t below_mm) {
  std::vector<std::uint16_t> table(kRangeGateCells, 0);
  for (std::uint32_t az = 800; az <= 1300; az += kRangeGateBinCdeg) {
    table[std::size_t{laser_of_rank(kRank - 1)} * kRangeGateTurnBins + az / kRangeGateBinCdeg] =
        static_cast<std::uint16_t>(below_mm / kRangeGateUnitMm);
    table[std::size_t{laser_of_rank(kRank)} * kRangeGateTurnBins + az / kRangeGateBinCdeg] = 30000 / kRangeGateUnitMm;
  }
  REQUIRE(g_gate.set(Span<const std::uint16_t>(table.data(), table.size()), 200).is_ok());
}

bool is_airborne(const std::vector<Point>& fg, const Object& o, AirborneParams p = {}) {
  return airborne(o, Span<const Point>(fg.data(), fg.size()), g_gate, kScene, p);
}

}  // namespace

TEST_CASE("airborne: the free run below a return is the gap over sin(elevation) of the laser below") {
  CHECK(free_run_mm(0, 300) == 1160);   // -15 deg: 300 / 0.2588
  CHECK(free_run_mm(3, 300) == 1918);   // -9 deg
  CHECK(free_run_mm(7, 300) == 17190);  // -1 deg: a near-level ray says little about the ground
  CHECK(free_run_mm(8, 300) == 0);      // rising: kRisingFreeRunMm applies
}

TEST_CASE("airborne: a small run whose laser below passes under it to far ground is weather") {
  set_gate(12000);  // the -9 deg laser meets the ground at 12 m, beyond 8 m + 1.9 m
  const auto f = run();
  CHECK(is_airborne(f, box_of(f)));
  std::vector<Point> frame = f;
  ObjectList objects;
  REQUIRE(objects.push_back(box_of(f)).is_ok());
  Object big = box_of(f);
  big.size_mm[0] = 600;
  REQUIRE(objects.push_back(big).is_ok());
  CHECK(drop_airborne(&objects, Span<const Point>(frame.data(), frame.size()), g_gate, kScene, {}) == 1);
  REQUIRE(objects.size() == 1);
  CHECK(objects[0].size_mm[0] == 600);  // the large one stays
}

TEST_CASE("airborne: a ray below that never returned (open sky) is free space too") {
  set_gate(0);
  const auto f = run();
  CHECK(is_airborne(f, box_of(f)));
}

TEST_CASE("airborne: an object on the ground is not: the laser below meets the ground in front of it") {
  set_gate(7000);  // a dark 0.3 m rock at 8 m: the -9 deg laser hits the ground at 7 m, whatever the rock returns
  const auto f = run();
  CHECK_FALSE(is_airborne(f, box_of(f)));
  set_gate(9000);  // beyond it, but by less than the 0.3 m gap needs (1.9 m at -9 deg)
  CHECK_FALSE(is_airborne(f, box_of(f)));
}

TEST_CASE("airborne: something under it now (legs, a car in front of them) keeps it an object") {
  set_gate(12000);
  auto f = run();
  const Object o = box_of(f);
  f.push_back(ret(kRank - 1, 1100, 8050, 1050, 8050, -900));  // a leg on the laser below, 50 mm behind
  CHECK_FALSE(is_airborne(f, o));
  auto g = run();
  g.push_back(ret(kRank - 1, 1040, 6000, 800, 6000, -1000));  // a car nearer, in front of the legs
  CHECK_FALSE(is_airborne(g, o));
  auto h = run();
  h.push_back(ret(kRank - 1, 1700, 8000, 2000, 8000, -900));  // 0.8 m to the side: not under it
  CHECK(is_airborne(h, o));
}

TEST_CASE("airborne: large, low, bottom-laser and CR-side objects are never airborne; the rule can be off") {
  set_gate(12000);
  const auto f = run();
  Object big = box_of(f);
  big.size_mm[2] = 301;
  CHECK_FALSE(is_airborne(f, big));
  const auto low = run(kRank, -1500);  // 0.2 m over the CR floor
  CHECK_FALSE(is_airborne(low, box_of(low)));
  const auto bottom = run(0);  // the lowest laser: nothing below it to ask
  CHECK_FALSE(is_airborne(bottom, box_of(bottom)));
  Object side = box_of(f);
  side.bbox_mm[4] = 13500;  // within 1 m of the CR's far side: it may be walking in
  CHECK_FALSE(is_airborne(f, side));
  AirborneParams off;
  off.max_size_mm = 0;
  CHECK_FALSE(is_airborne(f, box_of(f), off));
  RangeGate none;
  CHECK_FALSE(airborne(box_of(f), Span<const Point>(f.data(), f.size()), none, kScene, {}));
}

TEST_CASE("airborne: validate names the fields") {
  AirborneParams p;
  CHECK(validate(p).is_ok());
  p.max_size_mm = 2001;
  CHECK(validate(p).reason() == std::string("detect.airborne_size_mm: must be 0..2000"));
  p.max_size_mm = 300;
  p.min_height_mm = 0;
  CHECK(validate(p).reason() == std::string("detect.airborne_height_mm: must be 1..65535"));
}
