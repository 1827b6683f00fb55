// The tilt rule (tilt.h): a return no nearer than what the laser next to it in elevation sees,
// on a ray with a deep edge beside it, is what a shaken mast explains; an object made only of
// such returns waits for the persistence rule, any other alarms at once.
#include <catch2/catch.hpp>

#include <vector>

#include "lxguard/scene/isolated.h"
#include "lxguard/scene/persistence.h"
#include "lxguard/scene/tilt.h"
#include "tests/support/object_box.h"

using namespace lxg;

namespace {

RangeGate g_gate;
constexpr std::uint8_t kRank = 4;  // -7 deg: passes over the rail top onto the ground
constexpr std::uint32_t kGroundMm = 15100, kRailMm = 11200;

// Azimuths 800..1300: the laser (kRank) meets the ground at 15.1 m, the laser below it the rail
// top at `below_mm`, the laser above the ground at 20 m.
void set_gate(std::uint32_t below_mm) {
  std::vector<std::uint16_t> table(kRangeGateCells, 0);
  for (std::uint32_t az = 800; az <= 1300; az += kRangeGateBinCdeg) {
    const std::size_t b = az / kRangeGateBinCdeg;
    table[std::size_t{laser_of_rank(kRank - 1)} * kRangeGateTurnBins + b] = static_cast<std::uint16_t>(below_mm / kRangeGateUnitMm);
    table[std::size_t{laser_of_rank(kRank)} * kRangeGateTurnBins + b] = static_cast<std::uint16_t>(kGroundMm / kRangeGateUnitMm);
    table[std::size_t{laser_of_rank(kRank + 1)} * kRangeGateTurnBins + b] = static_cast<std::uint16_t>(20000 / kRangeGateUnitMm);
  }
  REQUIRE(g_gate.set(Span<const std::uint16_t>(table.data(), table.size()), 200).is_ok());
}

Point ret(std::uint8_t rank, std::uint32_t az, std::uint32_t r) { return lxgtest::row_return(rank, az, r); }

// The tilted ray on the rail top: 6 returns along it (strong by the persistence rule's count).
std::vector<Point> rail_run(std::uint32_t r = kRailMm + 50) {
  std::vector<Point> f;
  for (std::uint32_t i = 0; i < 6; ++i) f.push_back(ret(kRank, 1000 + 20 * i, r + 10 * i));
  return f;
}

bool explained(const std::vector<Point>& f) {
  return tilt_explained(lxgtest::object_of(f), Span<const Point>(f.data(), f.size()), g_gate);
}

}  // namespace

TEST_CASE("tilt: a return at the rail top the laser below sees, 4 m in front of the ground, is tilt-explained") {
  set_gate(kRailMm);
  CHECK(g_gate.foreground(ret(kRank, 1000, kRailMm)));  // the gate alone lets it through
  CHECK(g_gate.tilt_explained(ret(kRank, 1000, kRailMm), kTiltEdgeMm));
  CHECK(g_gate.tilt_explained(ret(kRank, 1000, kRailMm - 150), kTiltEdgeMm));  // within the margin
  CHECK(g_gate.tilt_explained(ret(kRank, 1000, 14000), kTiltEdgeMm));          // between the two surfaces
  CHECK(explained(rail_run()));
}

TEST_CASE("tilt: nearer than what the neighbours see, a smooth surface, or no static range: not explained") {
  set_gate(kRailMm);
  CHECK_FALSE(g_gate.tilt_explained(ret(kRank, 1000, kRailMm - 300), kTiltEdgeMm));  // something in front of the rail
  CHECK_FALSE(g_gate.tilt_explained(ret(kRank, 2000, 9000), kTiltEdgeMm));          // a cell with no static range
  set_gate(kGroundMm - 900);  // the laser below on the ground 0.9 m nearer: no edge between the rays
  CHECK_FALSE(g_gate.tilt_explained(ret(kRank, 1000, kGroundMm - 900), kTiltEdgeMm));
  RangeGate none;
  CHECK_FALSE(none.tilt_explained(ret(kRank, 1000, kRailMm), kTiltEdgeMm));
}

TEST_CASE("tilt: an object with one return the tilt cannot explain is not tilt-explained") {
  set_gate(kRailMm);
  auto f = rail_run();
  f.push_back(ret(kRank + 1, 1040, kRailMm + 100));  // a body over the rail's ring, on the laser above
  CHECK_FALSE(explained(f));
  CHECK_FALSE(explained(rail_run(kRailMm - 600)));  // a 0.6 m box in front of the rail
}

TEST_CASE("tilt: a tilt-explained object waits for the persistence rule; it alarms if it stays") {
  set_gate(kRailMm);
  const auto f = rail_run();
  ObjectList objects;
  REQUIRE(objects.push_back(lxgtest::object_of(f)).is_ok());
  bool tilted[kMaxObjects] = {};
  mark_tilt_explained(objects.span(), Span<const Point>(f.data(), f.size()), g_gate, tilted);
  REQUIRE(tilted[0]);
  Persistence rule;
  REQUIRE(rule.configure({}, PlanBox{-30000, 30000, -30000, 30000}).is_ok());
  bool alarm[kMaxObjects] = {};
  CHECK(rule.step(objects.span(), true, alarm, tilted) == 1);  // 6 returns, yet held: a knock's swing
  CHECK_FALSE(alarm[0]);
  CHECK(rule.step(objects.span(), true, alarm, tilted) == 1);
  CHECK(rule.step(objects.span(), true, alarm, tilted) == 0);  // seen in 3 of 4 sweeps: a thing lies there
  CHECK(alarm[0]);
  Persistence plain;
  REQUIRE(plain.configure({}, PlanBox{-30000, 30000, -30000, 30000}).is_ok());
  CHECK(plain.step(objects.span(), true, alarm) == 0);  // without the flag: strong, at once
  CHECK(alarm[0]);
}
