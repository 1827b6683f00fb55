#include "tools/lib/sim/scenarios.h"

#include <cmath>
#include <functional>

#include "tools/lib/sim/rng.h"

namespace lxg::sim {

namespace {

// Routes of the crossing (scene frame, metres; see site.cpp).
constexpr double kNorth = kPi / 2, kSouth = -kPi / 2, kEast = 0, kWest = kPi;
constexpr double kWalkStartY = -4.0, kWalkEndY = 19.5;  // sidewalks, behind the sensor to the far street
constexpr double kLaneUpX = 7.25, kLaneDownX = 3.75;    // +y lane, -y lane (drive on the right)
constexpr double kLaneUpY0 = -40.0, kLaneDownY0 = 60.0, kLaneLength = 100.0;
constexpr double kStopLineUpY = 4.7, kStopLineDownY = 12.3;  // vehicle fronts stop here
constexpr double kTrackY = 8.5;
constexpr double kCrFloorZ = -1.7;  // the default CR floor, 15 cm above the road

// Whether a scan line of the (well-aimed) sensor crosses the band z_lo..z_hi at (x, y) with a
// few cm to spare. At 10 m the lines are 35 cm apart, so a body 22 cm high lying on the track,
// or the part of a 0.3 m object above the CR floor, can fall between two lines and be missed
// entirely; the scenarios that are about such targets put them where a line meets them.
bool scan_line_meets(double x, double y, double z_lo, double z_hi) {
  const double d = std::hypot(x, y);
  for (int e : kLaserElevationDeg) {
    const double z = d * std::tan(e * kDegToRad);
    if (z > z_lo + 0.04 && z < z_hi - 0.04) return true;
  }
  return false;
}

struct Script {
  World* w;
  Rng rng;
  double t0;   // targets may enter the CR from here on
  double end;  // capture length, s
  std::int32_t next_id = 1;

  Target& add(TargetClass c, const Look& look, std::vector<Keyframe> path, bool hold = false) {
    Target t;
    t.id = next_id++;
    t.cls = c;
    t.look = look;
    t.path = std::move(path);
    t.hold_end = hold;
    w->targets.push_back(std::move(t));
    return w->targets.back();
  }
  // Poisson arrivals from t0 to the end: calls f(t) for each (at least min_gap apart).
  void arrivals(double mean_gap_s, double min_gap_s, const std::function<void(double)>& f,
                double first_s = 0) {
    double t = t0 + first_s + rng.exponential(mean_gap_s * 0.5);
    while (t < end) {
      f(t);
      t += std::max(min_gap_s, rng.exponential(mean_gap_s));
    }
  }
};

double pick(Rng& rng, std::initializer_list<double> v) {
  return *(v.begin() + rng.range(0, static_cast<int>(v.size()) - 1));
}

Look person_look(Rng& rng) {
  Look k;
  k.height = rng.chance(0.1) ? rng.uniform(1.15, 1.4) : rng.uniform(1.55, 1.95);
  k.width = 0.42 * k.height / 1.75 + rng.uniform(-0.03, 0.04);
  k.refl_body = pick(rng, {4, 10, 18, 30, 45, 65, 85});
  k.refl_legs = pick(rng, {4, 8, 15, 25, 40});
  k.refl_top = k.refl_body;
  k.refl_head = rng.uniform(15, 35);
  return k;
}

Look vehicle_look(Rng& rng, TargetClass c) {
  Look k;
  const double paint = pick(rng, {4, 8, 15, 25, 40, 60, 80});
  k.refl_body = paint;
  k.refl_top = pick(rng, {10, 30, 50});
  k.refl_legs = pick(rng, {5, 15, 30});
  k.refl_head = rng.uniform(20, 70);  // helmet
  switch (c) {
    case TargetClass::kCar:
      k.length = rng.uniform(3.9, 4.8);
      k.width = rng.uniform(1.7, 1.85);
      k.height = rng.uniform(1.4, 1.55);
      break;
    case TargetClass::kVan:
      k.length = rng.uniform(4.9, 5.6);
      k.width = rng.uniform(1.95, 2.05);
      k.height = rng.uniform(2.0, 2.5);
      break;
    case TargetClass::kMotorbike:
      k.length = 2.15;
      k.width = 0.8;
      k.height = rng.uniform(1.65, 1.8);
      break;
    case TargetClass::kCyclist:
      k.length = 1.75;
      k.width = 0.6;
      k.height = rng.uniform(1.7, 1.9);
      break;
    case TargetClass::kWheelchair:
      k.length = 0.95;
      k.width = 0.66;
      k.height = 1.41;
      break;
    default: break;
  }
  return k;
}

// A walker along a sidewalk across the track; pausing before the track sometimes.
void sidewalk_walker(Script& s, double t, bool near_side, bool north, double pause_prob,
                     TargetClass cls = TargetClass::kPedestrian) {
  Rng& r = s.rng;
  const double x = near_side ? r.uniform(0.7, 1.7) : r.uniform(9.3, 10.3);
  const double speed = cls == TargetClass::kWheelchair ? r.uniform(0.6, 1.0) : r.uniform(1.0, 1.6);
  const double y0 = north ? kWalkStartY : kWalkEndY, y1 = north ? kWalkEndY : kWalkStartY;
  PathBuilder pb(t, x, y0, north ? kNorth : kSouth);
  if (r.chance(pause_prob)) {
    const double y_pause = north ? r.uniform(5.3, 6.2) : r.uniform(10.8, 11.8);
    pb.go_to(x, y_pause, speed).wait(r.uniform(1.0, 4.0));
  }
  pb.go_to(x, y1, speed);
  const Look look = cls == TargetClass::kPedestrian ? person_look(r) : [&] {
    Look k = vehicle_look(r, cls);
    const Look p = person_look(r);
    k.refl_body = p.refl_body;
    k.refl_legs = p.refl_legs;
    return k;
  }();
  s.add(cls, look, pb.build());
}

// Pedestrians walking together: same route and speed, side by side or one behind the other.
void walker_group(Script& s, double t, bool near_side, bool north, int n) {
  Rng& r = s.rng;
  const double x = near_side ? 1.2 : 9.8, speed = r.uniform(1.0, 1.4);
  const double y0 = north ? kWalkStartY : kWalkEndY, y1 = north ? kWalkEndY : kWalkStartY;
  for (int i = 0; i < n; ++i) {
    const double dx = (i % 2 ? 0.35 : -0.35), lag = (i / 2) * 0.8 / speed;
    PathBuilder pb(t + lag, x + dx, y0, north ? kNorth : kSouth);
    pb.go_to(x + dx, y1, speed);
    s.add(TargetClass::kPedestrian, person_look(r), pb.build());
  }
}

struct LaneSpec {
  double x0, y0, heading;
  double length_m;
  double stop_line_y;  // y lanes: the front stops here
};
constexpr LaneSpec kLaneUp{kLaneUpX, kLaneUpY0, kNorth, kLaneLength, kStopLineUpY};
constexpr LaneSpec kLaneDown{kLaneDownX, kLaneDownY0, kSouth, kLaneLength, kStopLineDownY};
// The far street beyond the wall, along x: moving clutter outside the CR, never labelled.
constexpr LaneSpec kStreetEast{-80.0, 18.5, kEast, 160.0, 0};
constexpr LaneSpec kStreetWest{80.0, 20.5, kWest, 160.0, 0};

struct VehicleMix {
  double car = 0.7, van = 0.15, motorbike = 0.15, cyclist = 0;
  double speed_lo = 6, speed_hi = 12;
  double stop_prob = 0.3, stop_lo = 1.5, stop_hi = 5;
};

// Vehicles on one lane with car following (queues form behind stopped ones).
class Lane {
 public:
  Lane(Script* s, LaneSpec spec, double lateral = 0) : s_(s), spec_(spec), lateral_(lateral) {}

  // Stop distance along the lane for a vehicle of length L, its front at line_y.
  double stop_at(double line_y, double L) const {
    const double centre_y = line_y - std::sin(spec_.heading) * 0.5 * L;
    return (centre_y - spec_.y0) * std::sin(spec_.heading);
  }

  Target& drive(double t, TargetClass cls, const Look& look, double speed, double stop_at_m,
                double stop_s) {
    LaneRun run;
    run.x0 = spec_.x0 + lateral_;
    run.y0 = spec_.y0;
    run.heading = spec_.heading;
    run.length_m = spec_.length_m;
    run.enter_s = t;
    run.speed_m_s = speed;
    run.vehicle_length_m = look.length;
    run.stop_at_m = stop_at_m;
    run.stop_s = stop_s;
    run.until_s = s_->end + 1;
    bool holds = false;
    const Target* leader = leader_ >= 0 ? &s_->w->targets[static_cast<std::size_t>(leader_)] : nullptr;
    auto path = drive_lane(run, leader, &holds);
    Target& tg = s_->add(cls, look, std::move(path), holds);
    leader_ = static_cast<int>(s_->w->targets.size()) - 1;
    return tg;
  }

  void vehicle(double t, const VehicleMix& m) {
    Rng& r = s_->rng;
    const double u = r.uniform() * (m.car + m.van + m.motorbike + m.cyclist);
    TargetClass c = TargetClass::kCar;
    if (u >= m.car) c = u < m.car + m.van ? TargetClass::kVan
                        : u < m.car + m.van + m.motorbike ? TargetClass::kMotorbike
                                                          : TargetClass::kCyclist;
    const Look look = vehicle_look(r, c);
    double speed = r.uniform(m.speed_lo, m.speed_hi);
    if (c == TargetClass::kCyclist) speed = r.uniform(3.5, 6.5);
    const bool stops = r.chance(m.stop_prob);
    const double stop_s = r.uniform(m.stop_lo, m.stop_hi);
    drive(t, c, look, speed, stops ? stop_at(spec_.stop_line_y, look.length) : -1, stop_s);
  }

  void stream(double mean_gap_s, const VehicleMix& m, double first_s = 0) {
    s_->arrivals(mean_gap_s, 1.5, [&](double t) { vehicle(t, m); }, first_s);
  }

 private:
  Script* s_;
  LaneSpec spec_;
  double lateral_;
  int leader_ = -1;
};

// Cyclists keep to the kerb side of each lane; groups ride two abreast.
void cyclist_stream(Script& s, double mean_gap_s, double group_prob) {
  for (bool up : {true, false}) {
    Lane lane(&s, up ? kLaneUp : kLaneDown, up ? 1.25 : -1.25);
    Lane beside(&s, up ? kLaneUp : kLaneDown, up ? 0.45 : -0.45);
    s.arrivals(mean_gap_s, 2.0, [&](double t) {
      const double speed = s.rng.uniform(3.5, 7.0);
      const bool stop = s.rng.chance(0.2);
      Look k = vehicle_look(s.rng, TargetClass::kCyclist);
      lane.drive(t, TargetClass::kCyclist, k, speed,
                 stop ? lane.stop_at(up ? kStopLineUpY : kStopLineDownY, 1.75) : -1, 2.0);
      if (s.rng.chance(group_prob)) {
        k = vehicle_look(s.rng, TargetClass::kCyclist);
        beside.drive(t + 0.3, TargetClass::kCyclist, k, speed,
                     stop ? beside.stop_at(up ? kStopLineUpY : kStopLineDownY, 1.75) : -1, 2.0);
      }
    });
  }
}

// Both lanes of the crossing road, vehicles every mean_gap_s on each.
void road_traffic(Script& s, double mean_gap_s, const VehicleMix& mix, double first_s = 0) {
  Lane up(&s, kLaneUp), down(&s, kLaneDown);
  up.stream(mean_gap_s, mix, first_s);
  down.stream(mean_gap_s, mix, first_s);
}

void far_street(Script& s, double mean_gap_s) {
  const VehicleMix mix{.car = 0.8, .van = 0.2, .motorbike = 0, .speed_lo = 8, .speed_hi = 13, .stop_prob = 0};
  for (const LaneSpec& spec : {kStreetEast, kStreetWest}) {
    Lane lane(&s, spec);
    // Already busy when the capture starts (it is outside the CR).
    s.arrivals(mean_gap_s, 2.0, [&](double t) { lane.vehicle(t, mix); }, -s.t0);
  }
}

// Someone walking along the track through the CR (a trespasser), pausing now and then.
void track_walker(Script& s, double t, bool east, double pause_prob) {
  Rng& r = s.rng;
  const double y = kTrackY + r.uniform(-0.4, 0.4), speed = r.uniform(0.9, 1.5);
  const double x0 = east ? -24.0 : 24.0, x1 = -x0;
  PathBuilder pb(t, x0, y, east ? kEast : kWest);
  if (r.chance(pause_prob)) pb.go_to(r.uniform(-8, 8), y, speed).wait(r.uniform(2, 6));
  pb.go_to(x1, y, speed);
  s.add(TargetClass::kPedestrian, person_look(r), pb.build());
}

// A walker who drops a small object on the track (between the rails) and walks on. On the
// crossing the object lies on the road (only its top ~15 cm is above the CR floor); along the
// track it lies on the sleepers.
void drop_small_object(Script& s, double t, bool on_crossing) {
  Rng& r = s.rng;
  Look k;
  k.length = r.uniform(0.26, 0.34);
  k.width = r.uniform(0.22, 0.32);
  k.height = r.uniform(0.22, 0.32);
  k.round = r.chance(0.3);
  k.refl_body = pick(r, {6, 15, 30, 50, 70});
  double x_drop = 0, y_obj = 0;
  for (int tries = 0; tries < 100; ++tries) {
    x_drop = on_crossing ? r.uniform(2.5, 8.5) : r.uniform(-11.0, -1.0);
    y_obj = kTrackY + r.uniform(-0.5, 0.5);
    const double base = s.w->site.support_z(x_drop, y_obj);
    if (scan_line_meets(x_drop, y_obj, std::max(base, kCrFloorZ), base + k.height)) break;
  }
  const double side = r.chance(0.5) ? 0.4 : -0.4;
  const double speed = r.uniform(1.0, 1.4);
  PathBuilder pb(t, -16.0, y_obj + side, kEast);
  pb.go_to(x_drop, y_obj + side, speed);
  const double t_drop = pb.time() + 0.5;
  pb.wait(1.0).go_to(24.0, y_obj + side, speed);
  s.add(TargetClass::kPedestrian, person_look(r), pb.build());
  s.add(TargetClass::kSmallObject, k, {{t_drop, x_drop, y_obj, r.uniform(-kPi, kPi), 0}}, true);
}

// --- the scenarios --------------------------------------------------------------------------

void sc_empty(Script& s) { far_street(s, 12); }

void sc_quiet(Script& s) {
  double t = s.t0;
  bool near_side = s.rng.chance(0.5);
  while (t < s.end) {
    sidewalk_walker(s, t, near_side, s.rng.chance(0.5), 0.3);
    const Target& p = s.w->targets.back();
    t = p.path.back().t_s + s.rng.uniform(3, 12) - 10.0;  // the next starts as it leaves the CR
    near_side = !near_side;
  }
  far_street(s, 30);
}

void typical(Script& s, double scale) {
  for (bool near_side : {true, false})
    for (bool north : {true, false})
      s.arrivals(32 / scale, 3, [&](double t) { sidewalk_walker(s, t, near_side, north, 0.25); });
  road_traffic(s, 16 / scale, VehicleMix{});
  cyclist_stream(s, 50 / scale, 0.2);
  s.arrivals(90 / scale, 30, [&](double t) { track_walker(s, t, s.rng.chance(0.5), 0.4); }, 10);
  s.arrivals(120 / scale, 40, [&](double t) {
    sidewalk_walker(s, t, s.rng.chance(0.5), s.rng.chance(0.5), 0.2, TargetClass::kWheelchair);
  });
  far_street(s, 10);
}

void sc_default(Script& s) { typical(s, 1.0); }

void sc_busy(Script& s) {
  for (bool near_side : {true, false})
    for (bool north : {true, false})
      s.arrivals(12, 2, [&](double t) {
        if (s.rng.chance(0.35))
          walker_group(s, t, near_side, north, s.rng.range(2, 4));
        else
          sidewalk_walker(s, t, near_side, north, 0.3);
      });
  road_traffic(s, 6, VehicleMix{.stop_prob = 0.5});
  cyclist_stream(s, 16, 0.4);
  // People on the footpath between the sensor and the CR: outside the CR, they shadow it.
  s.arrivals(15, 4, [&](double t) {
    const bool east = s.rng.chance(0.5);
    const double y = s.rng.uniform(1.3, 2.2), speed = s.rng.uniform(1.0, 1.5);
    PathBuilder pb(t, east ? -22.0 : 22.0, y, east ? kEast : kWest);
    pb.go_to(east ? -0.3 : 11.0, y, speed).go_to(east ? -0.3 : 11.0, kWalkStartY, speed);
    s.add(TargetClass::kPedestrian, person_look(s.rng), pb.build());
  });
  // Jaywalkers crossing the road inside the CR.
  s.arrivals(40, 10, [&](double t) {
    const bool east = s.rng.chance(0.5);
    const double y = s.rng.uniform(3.5, 5.5), speed = s.rng.uniform(1.2, 1.8);
    PathBuilder pb(t, east ? 1.2 : 9.8, kWalkStartY, kNorth);
    pb.go_to(east ? 1.2 : 9.8, y, speed).go_to(east ? 9.8 : 1.2, y, speed).go_to(east ? 9.8 : 1.2, kWalkEndY, speed);
    s.add(TargetClass::kPedestrian, person_look(s.rng), pb.build());
  });
  s.arrivals(60, 20, [&](double t) { track_walker(s, t, s.rng.chance(0.5), 0.3); });
  far_street(s, 5);
}

void sc_stalled_car(Script& s) {
  Lane up(&s, kLaneUp), down(&s, kLaneDown);
  const Look look = vehicle_look(s.rng, TargetClass::kCar);
  const double t = s.t0 + s.rng.uniform(0, 3);
  Target& car = up.drive(t, TargetClass::kCar, look, s.rng.uniform(6, 9), 48.5, INFINITY);
  const Keyframe stop = car.path.back();
  // The driver gets out on the left and walks off along the near sidewalk.
  const double t_out = stop.t_s + s.rng.uniform(3, 6);
  PathBuilder pb(t_out, stop.x - 0.5 * look.width - 0.35, stop.y + 0.3, kWest);
  pb.wait(1.0).go_to(1.2, stop.y + 0.3, 1.2).go_to(1.2, kWalkStartY, 1.3);
  s.add(TargetClass::kPedestrian, person_look(s.rng), pb.build());
  down.stream(14, VehicleMix{.stop_prob = 0.6}, 8);  // drivers stop beside the stalled car
  for (bool north : {true, false}) s.arrivals(40, 5, [&](double tt) { sidewalk_walker(s, tt, false, north, 0.3); }, 6);
  far_street(s, 12);
}

void sc_lying_person(Script& s) {
  Rng& r = s.rng;
  double x_lie = 0, y_lie = 0;
  for (int tries = 0; tries < 100; ++tries) {
    x_lie = r.uniform(-9.0, -2.0);
    y_lie = kTrackY + r.uniform(-0.3, 0.3);
    const double base = s.w->site.support_z(x_lie, y_lie);
    if (scan_line_meets(x_lie, y_lie, base, base + 0.22)) break;
  }
  const double speed = r.uniform(1.0, 1.3);
  PathBuilder pb(s.t0 + r.uniform(0, 2), 1.2, kWalkStartY, kNorth);
  pb.go_to(1.2, 6.0, speed).go_to(x_lie, y_lie, speed).wait(r.uniform(1.0, 3.0));
  const double heading = r.chance(0.5) ? kEast : kWest;
  pb.face(heading);
  Target& p = s.add(TargetClass::kPedestrian, person_look(r), pb.build(), true);
  p.lie_down_s = pb.time();
  for (bool north : {true, false}) s.arrivals(35, 5, [&](double t) { sidewalk_walker(s, t, false, north, 0.2); }, 8);
  Lane down(&s, kLaneDown);
  down.stream(30, VehicleMix{}, 10);
  far_street(s, 12);
}

void sc_small_object(Script& s) {
  // A first object soon, then more; on the sleepers and on the crossing.
  double t = s.t0 + s.rng.uniform(0, 3);
  bool on_crossing = s.rng.chance(0.5);
  for (int i = 0; i < 4 && t < s.end; ++i) {
    drop_small_object(s, t, on_crossing);
    on_crossing = !on_crossing;
    t += s.rng.uniform(25, 45);
  }
  for (bool north : {true, false}) s.arrivals(45, 8, [&](double tt) { sidewalk_walker(s, tt, true, north, 0.2); }, 20);
  far_street(s, 15);
}

void sc_wheelchair(Script& s) {
  Rng& r = s.rng;
  // One gets stuck on the track for a while.
  const double x = r.uniform(0.8, 1.6), speed = r.uniform(0.6, 0.9);
  PathBuilder pb(s.t0 + r.uniform(0, 2), x, kWalkStartY, kNorth);
  pb.go_to(x, kTrackY + r.uniform(-0.6, 0.6), speed).wait(r.uniform(4, 8)).go_to(x, kWalkEndY, speed);
  Look k = vehicle_look(r, TargetClass::kWheelchair);
  k.refl_body = person_look(r).refl_body;
  s.add(TargetClass::kWheelchair, k, pb.build());
  for (bool near_side : {true, false})
    s.arrivals(40, 10, [&](double t) { sidewalk_walker(s, t, near_side, r.chance(0.5), 0.3, TargetClass::kWheelchair); }, 25);
  s.arrivals(30, 5, [&](double t) { sidewalk_walker(s, t, r.chance(0.5), r.chance(0.5), 0.2); }, 10);
  far_street(s, 15);
}

void sc_cyclists(Script& s) {
  cyclist_stream(s, 9, 0.45);
  s.arrivals(40, 8, [&](double t) { sidewalk_walker(s, t, s.rng.chance(0.5), s.rng.chance(0.5), 0.2); }, 10);
  far_street(s, 15);
}

void sc_motorbikes(Script& s) {
  road_traffic(s, 9, VehicleMix{.car = 0.35, .van = 0.05, .motorbike = 0.6, .speed_lo = 8, .speed_hi = 15, .stop_prob = 0.15});
  far_street(s, 12);
}

void sc_trespasser(Script& s) {
  double t = s.t0;
  bool east = s.rng.chance(0.5);
  while (t < s.end) {
    track_walker(s, t, east, 0.5);
    t = s.w->targets.back().path.back().t_s - s.rng.uniform(2, 8);
    east = !east;
  }
  far_street(s, 15);
}

void sc_occluded(Script& s) {
  Rng& r = s.rng;
  double t = s.t0;
  while (t < s.end) {
    // Behind the relay hut (x -7.75..-5.25, y 3.6..5.6) as seen from the sensor.
    const double az = r.uniform(-56, -52) * kDegToRad, d = r.uniform(10.5, 11.5);
    const double hx = d * std::sin(az), hy = d * std::cos(az), speed = r.uniform(1.0, 1.4);
    PathBuilder pb(t, -24.0, kTrackY, kEast);
    pb.go_to(hx - 3.0, kTrackY, speed).go_to(hx, hy, speed).wait(r.uniform(8, 15));
    pb.go_to(-1.0, hy, speed).go_to(1.2, 3.0, speed).go_to(1.2, kWalkStartY, speed);
    s.add(TargetClass::kPedestrian, person_look(r), pb.build());
    // Someone else walks along the track meanwhile, hidden while behind the hut.
    track_walker(s, t + r.uniform(5, 15), r.chance(0.5), 0.0);
    t = pb.time() + r.uniform(0, 6);
  }
  far_street(s, 15);
}

void sc_stop_and_go(Script& s) {
  road_traffic(s, 8, VehicleMix{.speed_lo = 5, .speed_hi = 9, .stop_prob = 1.0, .stop_lo = 2, .stop_hi = 6});
  for (bool near_side : {true, false})
    s.arrivals(25, 4, [&](double t) { sidewalk_walker(s, t, near_side, s.rng.chance(0.5), 0.8); });
  far_street(s, 10);
}

void sc_night_rain(Script& s) {
  typical(s, 0.6);
  s.w->weather = weather_preset(WeatherKind::kRain);
}

void sc_snow(Script& s) {
  for (bool north : {true, false}) s.arrivals(30, 5, [&](double t) { sidewalk_walker(s, t, s.rng.chance(0.5), north, 0.2); });
  road_traffic(s, 30, VehicleMix{.speed_lo = 4, .speed_hi = 7});
  far_street(s, 20);
  s.w->weather = weather_preset(WeatherKind::kSnow);
}

// ---- real-sensor effects (effects.h): the scene and traffic of `typical`, one effect each ----

void sc_mixed_pixels(Script& s) {
  typical(s, 0.8);
  s.w->effects.mixed.prob = 0.5;  // half the firings that straddle an edge return in between
}

void sc_vibration(Script& s) {
  typical(s, 0.8);
  s.w->effects.vibration.enabled = true;
}

// Targets in black clothes and dark paint (reflectivity 2..6): the return model loses them more
// often, the more so the further and the more grazing.
void sc_dark_targets(Script& s) {
  typical(s, 0.8);
  for (Target& t : s.w->targets) {
    t.look.refl_body = s.rng.uniform(2, 6);
    t.look.refl_legs = s.rng.uniform(2, 6);
    t.look.refl_top = t.look.refl_body;
    t.look.refl_head = s.rng.uniform(4, 10);
  }
}

// Heavy snow: the snow preset's flakes plus drifting clumps, about 25 born a second in the CR's
// box (a dozen alive at once), light traffic as `snow`.
void sc_snow_clumps(Script& s) {
  sc_snow(s);
  s.w->effects.clumps.per_s = 25;
}

// --- scenarios that stress one object per target (issue 17) ---------------------------------

// A group of n walking together 0.5..1 m apart (centre to centre), side by side and one behind
// the other, along a sidewalk; with `split`, one of them stops before the track for a while and
// follows later (the group splits, then the one left behind walks alone).
void spaced_group(Script& s, double t, bool near_side, bool north, int n, bool split) {
  Rng& r = s.rng;
  const double x = near_side ? 1.2 : 9.8, speed = r.uniform(1.0, 1.4);
  const double gap = r.uniform(0.5, 1.0);
  const double y0 = north ? kWalkStartY : kWalkEndY, y1 = north ? kWalkEndY : kWalkStartY;
  const int stopper = split ? r.range(0, n - 1) : -1;
  for (int i = 0; i < n; ++i) {
    // Two abreast (gap apart across), rows gap apart along the way.
    const double dx = (n == 1 ? 0.0 : (i % 2 ? 0.5 : -0.5) * gap), lag = (i / 2) * gap / speed;
    PathBuilder pb(t + lag, x + dx, y0, north ? kNorth : kSouth);
    if (i == stopper) {
      const double y_pause = north ? r.uniform(5.3, 6.0) : r.uniform(11.0, 11.8);
      pb.go_to(x + dx, y_pause, speed).wait(r.uniform(2.0, 4.0));
    }
    pb.go_to(x + dx, y1, speed);
    s.add(TargetClass::kPedestrian, person_look(r), pb.build());
  }
}

void sc_groups(Script& s) {
  for (bool near_side : {true, false})
    for (bool north : {true, false})
      s.arrivals(24, 8, [&](double t) { spaced_group(s, t, near_side, north, s.rng.range(2, 4), s.rng.chance(0.5)); });
  far_street(s, 15);
}

// A car passes close beside a pedestrian: the pedestrian walks along the road's edge, 0.3 to
// 0.6 m from the side of the cars of the near lane, while they pass both ways.
void sc_car_beside_pedestrian(Script& s) {
  Rng& r = s.rng;
  Lane down(&s, kLaneDown);
  double t = s.t0 + 2.0;  // (a walker from the far side is in the CR 4 s after it starts)
  while (t < s.end) {
    const Look car = vehicle_look(r, TargetClass::kCar);
    const double side = kLaneDownX - 0.5 * car.width;  // the car's near side, x
    const double x = side - r.uniform(0.3, 0.6) - 0.2;   // the pedestrian's centre
    const bool north = r.chance(0.5);
    const double speed = r.uniform(1.0, 1.4);
    PathBuilder pb(t, x, north ? kWalkStartY : kWalkEndY, north ? kNorth : kSouth);
    pb.go_to(x, north ? kWalkEndY : kWalkStartY, speed);
    s.add(TargetClass::kPedestrian, person_look(r), pb.build());
    // The car reaches the CR while the pedestrian is in it (it enters the lane 60 m out).
    const double v = r.uniform(5, 9);
    down.drive(t + r.uniform(6, 12) - 50.0 / v, TargetClass::kCar, car, v, -1, 0);
    t = pb.time() - r.uniform(8, 12);
  }
  far_street(s, 15);
}

// Two targets cross paths: walkers along the track pass each other 0.4 to 0.8 m apart, and
// walkers on the crossing's sidewalk meet one going along the track.
void sc_crossing_paths(Script& s) {
  Rng& r = s.rng;
  double t = s.t0;
  while (t < s.end) {
    const double y = kTrackY + r.uniform(-0.3, 0.3), sep = r.uniform(0.4, 0.8);
    const double va = r.uniform(1.0, 1.5), vb = r.uniform(1.0, 1.5);
    const double meet_x = r.uniform(-8, 6);
    // Both reach meet_x at the same time t_meet.
    const double t_meet = t + 20.0;  // (neither is in the CR before t0)
    PathBuilder a(t_meet - (meet_x + 24.0) / va, -24.0, y, kEast);
    a.go_to(24.0, y, va);
    PathBuilder b(t_meet - (24.0 - meet_x) / vb, 24.0, y + sep, kWest);
    b.go_to(-24.0, y + sep, vb);
    s.add(TargetClass::kPedestrian, person_look(r), a.build());
    s.add(TargetClass::kPedestrian, person_look(r), b.build());
    // One crossing the track on the sidewalk as a track walker passes it.
    const double xs = r.chance(0.5) ? 1.2 : 9.8, vs = r.uniform(1.0, 1.4), vt = r.uniform(1.0, 1.4);
    const double t_cross = t_meet + r.uniform(6, 10);
    PathBuilder c(t_cross - (kTrackY - kWalkStartY) / vs, xs, kWalkStartY, kNorth);
    c.go_to(xs, kWalkEndY, vs);
    PathBuilder d(t_cross - (xs + 24.0) / vt, -24.0, kTrackY + 0.5, kEast);
    d.go_to(24.0, kTrackY + 0.5, vt);
    s.add(TargetClass::kPedestrian, person_look(r), c.build());
    s.add(TargetClass::kPedestrian, person_look(r), d.build());
    t = t_cross + r.uniform(4, 8);
  }
  far_street(s, 15);
}

// A person walks in line behind a post: out along the sensor's ray through the near signal
// post (0.7, 6.5) and back, so that the post stands in front of them in the XZ image (and in
// range, metres nearer); another walks across behind it (a short occlusion).
void sc_behind_post(Script& s) {
  Rng& r = s.rng;
  const double px = 0.7, py = 6.5, d = std::hypot(px, py), ux = px / d, uy = py / d;
  double t = s.t0;
  while (t < s.end) {
    const double speed = r.uniform(0.9, 1.3), r0 = r.uniform(7.2, 7.8), r1 = r.uniform(12.5, 13.5);
    const double re = 14.3;  // just beyond the CR, in front of the wall
    PathBuilder pb(t, ux * re - 4.0, uy * re, kEast);  // along the wall, then towards the post
    pb.go_to(ux * re, uy * re, speed).go_to(ux * r0, uy * r0, speed).wait(r.uniform(0.5, 2.0));
    pb.go_to(ux * r1, uy * r1, speed).go_to(ux * re, uy * re, speed).go_to(ux * re + 4.0, uy * re, speed);
    s.add(TargetClass::kPedestrian, person_look(r), pb.build());
    const double y = r.uniform(7.5, 9.5), v = r.uniform(1.0, 1.4);
    const bool east = r.chance(0.5);
    PathBuilder c(t + r.uniform(4, 10), east ? -14.0 : 14.0, y, east ? kEast : kWest);
    c.go_to(east ? 14.0 : -14.0, y, v);
    s.add(TargetClass::kPedestrian, person_look(r), c.build());
    t = pb.time() - r.uniform(4, 8);
  }
  far_street(s, 15);
}

struct Entry {
  ScenarioInfo info;
  void (*build)(Script&);
  GroundCover cover;
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> e = {
      {{"empty", "no targets: the crossing, swaying vegetation, traffic beyond the wall (outside the CR)"}, sc_empty, GroundCover::kDry},
      {{"quiet", "one pedestrian at a time crosses on a sidewalk, some pause before the track"}, sc_quiet, GroundCover::kDry},
      {{"default", "a mix: pedestrians, cars, vans, motorbikes, cyclists, a wheelchair, a trespasser; some stop and go"}, sc_default, GroundCover::kDry},
      {{"busy", "heavy traffic and groups at once: queues, occlusions, jaywalkers, people shadowing the CR"}, sc_busy, GroundCover::kDry},
      {{"stalled-car", "a car stalls on the track and stays; the driver walks off; traffic passes beside it"}, sc_stalled_car, GroundCover::kDry},
      {{"lying-person", "a person walks onto the track and lies down between the rails"}, sc_lying_person, GroundCover::kDry},
      {{"small-object", "walkers drop ~0.3 m objects on the track (sleepers and crossing), one line may hit them"}, sc_small_object, GroundCover::kDry},
      {{"wheelchair", "wheelchair users cross slowly; one gets stuck on the track for a while"}, sc_wheelchair, GroundCover::kDry},
      {{"cyclists", "cyclists both ways, often two abreast, some stop at the line"}, sc_cyclists, GroundCover::kDry},
      {{"motorbikes", "fast motorbikes and cars on both lanes"}, sc_motorbikes, GroundCover::kDry},
      {{"trespasser", "people walk along the track through the whole CR (motion along x), pausing"}, sc_trespasser, GroundCover::kDry},
      {{"occluded", "a person waits fully hidden behind the relay hut, then walks out"}, sc_occluded, GroundCover::kDry},
      {{"stop-and-go", "every vehicle stops at the stop lines; queues; pedestrians pause"}, sc_stop_and_go, GroundCover::kDry},
      {{"night-rain", "lighter default traffic in rain on a wet (darker) crossing"}, sc_night_rain, GroundCover::kWet},
      {{"snow", "light traffic in falling snow on a snow-covered crossing"}, sc_snow, GroundCover::kSnow},
      {{"mixed-pixels", "default traffic; half the beams straddling a depth edge return a range in between"}, sc_mixed_pixels, GroundCover::kDry},
      {{"vibration", "default traffic; the mast shakes: jitter per sweep, knocks of 0.1-0.3 deg, a slow drift"}, sc_vibration, GroundCover::kDry},
      {{"dark-targets", "default traffic, every target dark (reflectivity 2-6): fewer returns"}, sc_dark_targets, GroundCover::kDry},
      {{"snow-clumps", "heavy snow: light traffic, falling snow and drifting clumps of flakes (0.1-0.25 m, 0.2-0.5 s)"}, sc_snow_clumps, GroundCover::kSnow},
      {{"groups", "groups of 2 to 4 pedestrians 0.5 to 1 m apart; some split before the track"}, sc_groups, GroundCover::kDry},
      {{"car-beside-ped", "cars pass 0.3 to 0.6 m beside a pedestrian walking along the road's edge"}, sc_car_beside_pedestrian, GroundCover::kDry},
      {{"crossing-paths", "two targets cross paths: walkers along the track pass each other, meet a sidewalk walker"}, sc_crossing_paths, GroundCover::kDry},
      {{"behind-post", "a person walks in line behind a signal post and back; another walks across behind it"}, sc_behind_post, GroundCover::kDry},
  };
  return e;
}

}  // namespace

const std::vector<ScenarioInfo>& scenario_list() {
  static const std::vector<ScenarioInfo> list = [] {
    std::vector<ScenarioInfo> l;
    for (const auto& e : entries()) l.push_back(e.info);
    return l;
  }();
  return list;
}

std::optional<World> build_world(const std::string& name, std::uint64_t seed, double duration_s,
                                 double clear_s, std::string* error) {
  for (const auto& e : entries()) {
    if (name != e.info.name) continue;
    World w;
    w.scenario = name;
    w.description = e.info.summary;
    w.site = make_level_crossing(seed, e.cover);
    Script s{&w, Rng(seed, Stream::kScenario), clear_s, duration_s};
    e.build(s);
    return w;
  }
  *error = "unknown scenario '" + name + "' (see --list)";
  return std::nullopt;
}

}  // namespace lxg::sim
