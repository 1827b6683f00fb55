// The Pipeline's own contract (pipeline.h) and fill_alert, on frames made here: "never clear
// before a model", the report's states through a calibration, faults that keep their reasons,
// CALIBRATE, and the alert of a report.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "lxguard/base/lidar_time.h"

using namespace lxg;

namespace {

Pipeline g_pipe;

// A golden-mode pipeline on the default CR that takes frame 0 as its background.
PipelineSettings golden_settings() {
  Config c;
  c.background.frame = 0;
  c.background.mode = BackgroundMode::kGolden;  // the default is learned
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  return s;
}

// A fully seen frame holding `points` (CR coordinates), at lidar time t_us.
Frame frame_of(const std::vector<Point>& points, std::uint32_t t_us) {
  Frame f;
  f.points = Span<const Point>(points.data(), points.size());
  f.stats.t_us = t_us;
  f.stats.points = static_cast<std::uint32_t>(points.size());
  f.stats.coverage_pct = 100;
  return f;
}

// A person-sized block of points 6 m ahead of the sensor, in the default CR.
std::vector<Point> person(std::int32_t x_mm) {
  std::vector<Point> pts;
  for (std::int32_t x = x_mm; x < x_mm + 500; x += 20)
    for (std::int32_t z = -1600; z < 100; z += 20) {
      Point p;
      p.x_mm = x;
      p.y_mm = 6000;
      p.z_mm = z;
      p.distance_mm = 6000;
      pts.push_back(p);
    }
  return pts;
}

}  // namespace

TEST_CASE("pipeline: never clear before a model; the frame that sets it is still calibrating") {
  PipelineSettings s = golden_settings();
  s.background_frame = 2;
  REQUIRE(g_pipe.configure(s).is_ok());
  const std::vector<Point> empty;
  for (std::uint32_t k = 0; k < 3; ++k) {
    const FrameReport* r = g_pipe.on_frame(frame_of(empty, 1000 + k * 100000));
    REQUIRE(r != nullptr);
    CHECK(r->frame == k);
    CHECK(r->state == NodeState::kCalibrating);
    CHECK_FALSE(r->alarm);
  }
  CHECK(g_pipe.has_background());
  const FrameReport* r = g_pipe.on_frame(frame_of(empty, 400000));
  REQUIRE(r != nullptr);
  CHECK(r->state == NodeState::kMonitor);
  CHECK(r->objects.empty());
}

TEST_CASE("pipeline: a target after the model is detected, tracked and alarmed; faults keep their reasons") {
  REQUIRE(g_pipe.configure(golden_settings()).is_ok());
  const std::vector<Point> empty, target = person(0);
  REQUIRE(g_pipe.on_frame(frame_of(empty, 0))->state == NodeState::kCalibrating);
  const FrameReport* r = nullptr;
  for (std::uint32_t k = 1; k <= 4; ++k) r = g_pipe.on_frame(frame_of(target, k * 100000));
  REQUIRE(r != nullptr);
  CHECK(r->state == NodeState::kMonitor);
  REQUIRE(r->objects.size() == 1);
  REQUIRE(r->tracks.size() == 1);
  CHECK(r->object_ids[0] == r->tracks[0].id);
  CHECK(r->alarm);

  // A frame not fully seen is a fault with its reason; its detection still raises the alarm.
  Frame partial = frame_of(target, 500000);
  partial.stats.coverage_pct = 50;
  r = g_pipe.on_frame(partial);
  CHECK(r->state == NodeState::kFault);
  CHECK(r->fault == FaultCode::kFovCoverage);
  CHECK(std::strstr(r->fault_reason, "covered too little") != nullptr);
  CHECK(r->alarm);

  // The tracker's own reason reaches the report (a time stamp past the hour).
  r = g_pipe.on_frame(frame_of(target, kLidarHourUs + 5));
  CHECK(r->state == NodeState::kFault);
  CHECK(r->fault == FaultCode::kInternal);
  CHECK(std::string(r->fault_reason) == "tracker: time stamp past the hour");
}

TEST_CASE("pipeline: CALIBRATE drops the model, tracks and alarm, and learns again from the next frame") {
  REQUIRE(g_pipe.configure(golden_settings()).is_ok());
  const std::vector<Point> empty, target = person(0);
  g_pipe.on_frame(frame_of(empty, 0));
  for (std::uint32_t k = 1; k <= 4; ++k) g_pipe.on_frame(frame_of(target, k * 100000));
  g_pipe.start_calibration();
  CHECK_FALSE(g_pipe.has_background());
  const FrameReport* r = g_pipe.on_frame(frame_of(empty, 600000));
  CHECK(r->state == NodeState::kCalibrating);
  CHECK(r->tracks.empty());
  CHECK_FALSE(r->alarm);
  CHECK(g_pipe.has_background());
  r = g_pipe.on_frame(frame_of(empty, 700000));
  CHECK(r->state == NodeState::kMonitor);
  CHECK(r->objects.empty());
}

TEST_CASE("fill_alert: tracks first, then untracked objects; a stamp past the hour is no lidar time") {
  FrameReport r;
  r.frame = 7;
  r.t_us = 123456;
  r.state = NodeState::kMonitor;
  r.alarm = true;
  Object objects[2];
  objects[0].points = 10;
  objects[0].bbox_mm = {0, 1, 2, 10, 11, 12};
  objects[0].centroid_mm = {5, 6, 7};
  objects[1].points = 4;
  objects[1].bbox_mm = {-10, -11, -12, -1, -2, -3};
  objects[1].centroid_mm = {-5, -6, -7};
  const std::uint32_t ids[2] = {0, 9};  // object 1 belongs to track 9; object 0 is untracked
  Track tracks[2];
  tracks[0].id = 9;
  tracks[0].object = 1;
  tracks[0].position_mm = {-5, -6, -7};
  tracks[0].velocity_mm_s = {100, 0, 0};
  tracks[0].dwell_us = 2500000;
  tracks[1].id = 4;  // coasting: no object this frame
  tracks[1].object = -1;
  tracks[1].position_mm = {1000, 2000, 0};
  tracks[1].missed = 2;
  r.objects = Span<const Object>(objects, 2);
  r.object_ids = Span<const std::uint32_t>(ids, 2);
  r.tracks = Span<const Track>(tracks, 2);

  Alert a;
  a.node_id = 1;
  fill_alert(r, &a);
  CHECK(a.lidar_time_valid);
  CHECK(a.lidar_t_us == 123456);
  CHECK(a.frame == 7);
  CHECK(a.alarm);
  REQUIRE(a.objects.size() == 3);
  CHECK(a.objects[0].id == 9);
  CHECK(a.objects[0].points == 4);
  CHECK(a.objects[0].bbox_mm == objects[1].bbox_mm);
  CHECK(a.objects[0].velocity_mm_s == tracks[0].velocity_mm_s);
  CHECK(a.objects[0].dwell_ms == 2500);
  CHECK(a.objects[1].id == 4);  // a coasting track: a point box at its predicted position
  CHECK(a.objects[1].unseen_frames == 2);
  CHECK(a.objects[1].bbox_mm == std::array<std::int32_t, 6>{1000, 2000, 0, 1000, 2000, 0});
  CHECK(a.objects[2].id == 0);
  CHECK(a.objects[2].centroid_mm == objects[0].centroid_mm);
  CHECK(check_alert(a).is_ok());

  r.t_us = kLidarHourUs;  // at the hour: not a lidar time (it used to give an alert the receiver refused)
  fill_alert(r, &a);
  CHECK_FALSE(a.lidar_time_valid);
  CHECK(a.lidar_t_us == 0);
  CHECK(check_alert(a).is_ok());
}
