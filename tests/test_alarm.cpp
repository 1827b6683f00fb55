#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/track/alarm.h"
#include "lxguard/base/lidar_time.h"

using namespace lxg;

namespace {

constexpr std::uint32_t kFrameUs = 100'000;

Alarm make_alarm(std::uint32_t hold_off) {
  Alarm a;
  REQUIRE(a.configure(AlarmParams{hold_off}).is_ok());
  return a;
}

// Feeds frames described by a string: '.' empty, 'O' one object, 'F' fault empty,
// 'X' fault with an object. Returns the states, one letter each:
// c clear, O obstacle, h holding, v verifying, F fault; upper/lower case of the alarm flag is
// checked separately through `alarms` ('1' raised, '0' not).
struct Trace {
  std::string states;
  std::string alarms;
};
Trace run(Alarm& a, const std::string& frames, std::uint32_t t0 = 0) {
  Trace out;
  std::uint32_t t = t0;
  for (char f : frames) {
    const bool ok = f == '.' || f == 'O';
    const std::uint32_t detections = (f == 'O' || f == 'X') ? 1 : 0;
    const AlarmStatus& s = a.update(ok, t, detections, Span<const Track>());
    const char* letters = "cOhvF";
    out.states += letters[static_cast<int>(s.state)];
    out.alarms += s.alarm ? '1' : '0';
    t = (t + kFrameUs) % kLidarHourUs;
  }
  return out;
}

}  // namespace

TEST_CASE("alarm: state names") {
  CHECK(std::string(alarm_state_name(AlarmState::kClear)) == "clear");
  CHECK(std::string(alarm_state_name(AlarmState::kObstacle)) == "obstacle");
  CHECK(std::string(alarm_state_name(AlarmState::kHolding)) == "holding");
  CHECK(std::string(alarm_state_name(AlarmState::kVerifying)) == "verifying");
  CHECK(std::string(alarm_state_name(AlarmState::kFault)) == "fault");
}

TEST_CASE("alarm: starts unverified, clears only after hold_off empty frames") {
  Alarm a = make_alarm(3);
  CHECK(a.status().state == AlarmState::kVerifying);
  const Trace t = run(a, "....");
  CHECK(t.states == "vvcc");
  CHECK(t.alarms == "0000");
}

TEST_CASE("alarm: hold-off, one noisy empty frame cannot clear an alarm") {
  Alarm a = make_alarm(3);
  const Trace t = run(a, "...O.O..O...O");
  CHECK(t.states == "vvcOhOhhOhhcO");
  CHECK(t.alarms == "0001111111101");
  CHECK(a.status().present == 1);
}

TEST_CASE("alarm: a frame not fully seen is never clear and breaks the clear run") {
  Alarm a = make_alarm(3);
  // Obstacle, two clear, a fault, then the run of three starts again.
  Trace t = run(a, "O..F...");
  CHECK(t.states == "OhhFhhc");
  CHECK(t.alarms == "1111110");
  // From clear, a fault reports fault (not clear) and needs three good empty frames again,
  // without raising the obstacle flag: no object was seen.
  t = run(a, "FF...");
  CHECK(t.states == "FFvvc");
  CHECK(t.alarms == "00000");
  // Only faults: never clear, however long.
  Alarm b = make_alarm(1);
  t = run(b, std::string(50, 'F'));
  CHECK(t.states == std::string(50, 'F'));
  // An object in a partial frame raises the alarm; the state says fault.
  t = run(b, "X.");
  CHECK(t.states == "Fc");
  CHECK(t.alarms == "10");
}

TEST_CASE("alarm: an invalid time stamp is a fault") {
  Alarm a = make_alarm(1);
  CHECK(a.update(true, 0, 0, Span<const Track>()).state == AlarmState::kClear);
  CHECK(a.update(true, kLidarHourUs, 0, Span<const Track>()).state == AlarmState::kFault);
  CHECK(a.update(true, 0xFFFFFFFFu, 0, Span<const Track>()).state == AlarmState::kFault);
  CHECK(a.update(true, 200'000, 0, Span<const Track>()).state == AlarmState::kClear);
}

TEST_CASE("alarm: hold_off 0 still needs one empty frame; hold_off 1 clears on the first") {
  for (std::uint32_t hold : {0u, 1u}) {
    Alarm a = make_alarm(hold);
    const Trace t = run(a, ".O.F.");
    CHECK(t.states == "cOcFc");
    CHECK(t.alarms == "01000");
  }
}

TEST_CASE("alarm: coasting tracks keep the alarm, matched tracks are not counted twice") {
  Alarm a = make_alarm(2);
  Track seen;
  seen.id = 4;
  seen.object = 0;
  Track coasting;
  coasting.id = 5;
  coasting.object = -1;
  const Track both[] = {seen, coasting};
  AlarmStatus s = a.update(true, 0, 1, both);
  CHECK(s.present == 2);
  CHECK(s.state == AlarmState::kObstacle);
  // No detection, but a coasting track (an occluded object): still an obstacle.
  const Track only_coasting[] = {coasting};
  s = a.update(true, kFrameUs, 0, only_coasting);
  CHECK(s.present == 1);
  CHECK(s.state == AlarmState::kObstacle);
  // Tracks gone, detections gone: hold-off, then clear.
  CHECK(a.update(true, 2 * kFrameUs, 0, Span<const Track>()).state == AlarmState::kHolding);
  CHECK(a.update(true, 3 * kFrameUs, 0, Span<const Track>()).state == AlarmState::kClear);
  // Objects the tracker could not take (over capacity) are part of the detections count.
  CHECK(a.update(true, 4 * kFrameUs, 40, Span<const Track>()).present == 40);
}

TEST_CASE("alarm: time raised and the longest dwell, across the top of the hour") {
  Alarm a = make_alarm(2);
  Tracker tracker;
  REQUIRE(tracker.configure(TrackerParams{}).is_ok());
  std::uint32_t t = kLidarHourUs - 1'000'000;
  auto frame = [&](std::vector<Object> objs) {
    REQUIRE(tracker.update({objs.data(), objs.size()}, t).is_ok());
    const AlarmStatus& s = a.update(true, t, static_cast<std::uint32_t>(objs.size()), tracker.tracks());
    t = (t + kFrameUs) % kLidarHourUs;
    return s;
  };
  Object car;
  car.centroid_mm = {0, 6000, 0};
  car.points = 50;
  Object walker;
  walker.centroid_mm = {-9000, 9000, 0};
  walker.points = 8;
  AlarmStatus s = frame({car});
  CHECK(s.alarm);
  CHECK(s.raised_us == 0);
  CHECK(s.longest_dwell_id == 1);
  CHECK(s.longest_dwell_us == 0);
  for (int f = 1; f < 20; ++f) s = frame({car});
  s = frame({car, walker});  // frame 20
  CHECK(s.raised_us == 20 * kFrameUs);
  CHECK(s.longest_dwell_id == 1);
  CHECK(s.longest_dwell_us == 20 * kFrameUs);
  // The stalled car stays for an hour and a half of frames: still raised, dwell exact.
  for (int f = 21; f < 54'000; ++f) s = frame({car});
  CHECK(s.state == AlarmState::kObstacle);
  CHECK(s.alarm);
  CHECK(s.raised_us == 53'999ull * kFrameUs);
  CHECK(s.longest_dwell_id == 1);
  CHECK(s.longest_dwell_us == 53'999ull * kFrameUs);
  CHECK(tracker.tracks().size() == 1);
  // The car leaves: the track coasts for max_disappeared frames, then the hold-off runs.
  std::string states;
  for (int f = 0; f < 9; ++f) states += alarm_state_name(frame({}).state)[0];
  CHECK(states == "ooooohccc");  // 5 coasting frames (max_disappeared), dropped on the 6th
  CHECK(a.status().raised_us == 0);
  CHECK(a.status().longest_dwell_id == 0);
}

TEST_CASE("alarm: reset returns to unverified") {
  Alarm a = make_alarm(2);
  run(a, "...O");
  a.reset();
  CHECK(a.status().state == AlarmState::kVerifying);
  CHECK_FALSE(a.status().alarm);
  const Trace t = run(a, "..");
  CHECK(t.states == "vc");
}
