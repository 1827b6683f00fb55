// Persistence of weak evidence (persistence.h): weak objects alarm once seen in M of the last N
// sweeps near where they were; strong, entering and pointless ones at once.
#include <catch2/catch.hpp>

#include <vector>

#include "lxguard/scene/persistence.h"

using namespace lxg;

namespace {

const PlanBox kCr{-10000, 10000, 3000, 14000};

// An object of `points` returns around (x, y, z) mm, 200 mm across.
Object obj(std::uint32_t points, std::int32_t x, std::int32_t y, std::int32_t z = 0) {
  Object o;
  o.points = points;
  o.centroid_mm = {x, y, z};
  o.bbox_mm = {x - 100, y - 100, z - 100, x + 100, y + 100, z + 100};
  return o;
}

Persistence rule(PersistenceParams p = {}) {
  Persistence r;
  REQUIRE(r.configure(p, kCr).is_ok());
  return r;
}

// Runs one sweep; returns which objects alarm.
std::vector<bool> sweep(Persistence& r, const std::vector<Object>& objects, bool ok = true) {
  bool alarm[kMaxObjects] = {};
  r.step(Span<const Object>(objects.data(), objects.size()), ok, alarm);
  return std::vector<bool>(alarm, alarm + objects.size());
}

}  // namespace

TEST_CASE("persistence: a weak static object alarms at its third sweep of three (defaults: 3 of 4)") {
  Persistence r = rule();
  const Object weak = obj(3, 0, 8000);
  CHECK(sweep(r, {weak}) == std::vector<bool>{false});
  CHECK(sweep(r, {obj(3, 40, 8030)}) == std::vector<bool>{false});
  CHECK(sweep(r, {weak}) == std::vector<bool>{true});  // added latency: 2 sweeps
  // Once confirmed it stays so while seen at least once every N sweeps (it thins out, turns).
  CHECK(sweep(r, {}).empty());
  CHECK(sweep(r, {}).empty());
  CHECK(sweep(r, {}).empty());
  CHECK(sweep(r, {weak}) == std::vector<bool>{true});
}

TEST_CASE("persistence: 3 of 4 forgives one missed sweep; clutter that comes and goes never alarms") {
  Persistence r = rule();
  const Object weak = obj(3, 2000, 6000);
  CHECK(sweep(r, {weak}) == std::vector<bool>{false});
  CHECK(sweep(r, {}).empty());
  CHECK(sweep(r, {weak}) == std::vector<bool>{false});
  CHECK(sweep(r, {weak}) == std::vector<bool>{true});
  Persistence s = rule();
  for (int i = 0; i < 12; ++i) {  // one sweep in three: never 3 of 4
    const std::vector<Object> now = i % 3 == 0 ? std::vector<Object>{obj(3, -3000, 9000)} : std::vector<Object>{};
    for (bool a : sweep(s, now)) CHECK_FALSE(a);
  }
}

TEST_CASE("persistence: evidence that moves farther than radius_mm a sweep does not add up") {
  Persistence r = rule();
  for (int i = 0; i < 6; ++i) {
    const auto a = sweep(r, {obj(3, -8000 + i * 900, 8000)});  // 0.9 m a sweep
    CHECK(a == std::vector<bool>{false});
  }
  // A weak target walking 0.15 m a sweep is followed: it alarms at its third sweep.
  Persistence w = rule();
  CHECK(sweep(w, {obj(3, 0, 7000)}) == std::vector<bool>{false});
  CHECK(sweep(w, {obj(3, 150, 7000)}) == std::vector<bool>{false});
  CHECK(sweep(w, {obj(3, 300, 7000)}) == std::vector<bool>{true});
}

TEST_CASE("persistence: strong, entering and pointless objects alarm at once") {
  Persistence r = rule();
  CHECK(sweep(r, {obj(4, 0, 8000)}) == std::vector<bool>{true});     // weak_points 4: not weak
  CHECK(sweep(r, {obj(3, 9500, 8000)}) == std::vector<bool>{true});  // 0.4 m from the CR's x side
  CHECK(sweep(r, {obj(3, 0, 3500)}) == std::vector<bool>{true});     // near its y side
  Object shadow = obj(0, -5000, 9000);                                // a kept box without points
  CHECK(sweep(r, {shadow}) == std::vector<bool>{true});
  // A strong sighting confirms the candidate: when the same thing is weak next sweep, it alarms.
  Persistence s = rule();
  CHECK(sweep(s, {obj(40, 1000, 9000)}) == std::vector<bool>{true});
  CHECK(sweep(s, {obj(3, 1100, 9000)}) == std::vector<bool>{true});
  // Edge 0 turns the entering exception off.
  PersistenceParams p;
  p.edge_mm = 0;
  Persistence e = rule(p);
  CHECK(sweep(e, {obj(3, 9500, 8000)}) == std::vector<bool>{false});
}

TEST_CASE("persistence: a frame not fully seen is not judged; off alarms everything; reset forgets") {
  Persistence r = rule();
  const Object weak = obj(3, 0, 8000);
  CHECK(sweep(r, {weak}, false) == std::vector<bool>{true});
  CHECK(r.candidates() == 0);  // left as it was
  CHECK(sweep(r, {weak}) == std::vector<bool>{false});
  CHECK(sweep(r, {weak}) == std::vector<bool>{false});
  r.reset();
  CHECK(sweep(r, {weak}) == std::vector<bool>{false});
  CHECK(sweep(r, {weak}) == std::vector<bool>{false});
  CHECK(sweep(r, {weak}) == std::vector<bool>{true});
  PersistenceParams off;
  off.weak_points = 0;
  Persistence o = rule(off);
  CHECK(sweep(o, {weak}) == std::vector<bool>{true});
}

TEST_CASE("persistence: two weak objects near each other keep their own candidates; a full table lets through") {
  Persistence r = rule();
  const std::vector<Object> two = {obj(3, 0, 8000), obj(3, 500, 8000)};
  CHECK(sweep(r, two) == std::vector<bool>{false, false});
  CHECK(r.candidates() == 2);
  CHECK(sweep(r, two) == std::vector<bool>{false, false});
  CHECK(sweep(r, two) == std::vector<bool>{true, true});
  // More weak objects than the table holds, each far from the others and from any before:
  // those beyond its capacity alarm at once and are counted.
  Persistence f = rule();
  std::vector<Object> many;
  for (std::size_t i = 0; i < kMaxObjects; ++i) many.push_back(obj(3, -8500 + static_cast<std::int32_t>(i) * 500, 6000));
  for (bool a : sweep(f, many)) CHECK_FALSE(a);
  many.clear();
  for (std::size_t i = 0; i < kMaxObjects; ++i) many.push_back(obj(3, -8500 + static_cast<std::int32_t>(i) * 500, 12000));
  CHECK(sweep(f, many) == std::vector<bool>(kMaxObjects, false));
  CHECK(f.candidates() == kMaxPersistCandidates);
  const std::vector<Object> one_more = {obj(3, 0, 9000)};
  CHECK(sweep(f, one_more) == std::vector<bool>{true});
  CHECK(f.table_full_total() == 1);
}

TEST_CASE("persistence: settings are checked, naming the field") {
  PersistenceParams p;
  p.sweeps_n = 9;
  CHECK(validate(p).reason() == std::string("detect.persist_sweeps: N (the second) must be 1..8"));
  p = {};
  p.sweeps_m = 5;
  CHECK(validate(p).reason() == std::string("detect.persist_sweeps: M (the first) must be 1..N"));
  p = {};
  p.radius_mm = 0;
  CHECK(validate(p).reason() == std::string("detect.persist_radius_mm: must be 1..65535"));
  Persistence r;
  CHECK_FALSE(r.configure(p, kCr).is_ok());
}
