// First-detection latency (tools/lib/latency.h): per class, and the late targets one by one.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "tools/lib/latency.h"

using namespace lxg;
using namespace lxg::tools;

namespace {

LabelTarget target(std::uint32_t id, const char* cls, std::int32_t x0, std::uint32_t points) {
  LabelTarget t;
  t.id = id;
  t.cls = cls;
  t.bbox_mm = {x0, 5000, -1700, x0 + 400, 5400, 0};
  t.points = points;
  return t;
}

// A detection box over x0 .. x0 + 400 mm (and the targets' z).
TrackedBox covering(std::int32_t x0) {
  TrackedBox b;
  b.box = {x0, x0 + 400, -1700, 0};
  return b;
}

}  // namespace

TEST_CASE("latency: a target first covered 3 or more sweeps after it appeared is listed, with its returns") {
  // Sweeps 0..9, 100 ms apart; sweep 0 calibrating. Target 1 (pedestrian) appears in sweep 1 and
  // is covered from sweep 5 (4 sweeps late); target 2 (car) appears in sweep 2, covered at once;
  // target 3 (pedestrian) appears in sweep 3 and is never covered; target 4 was there while
  // calibrating (left out); target 5 (pedestrian) is covered 2 sweeps late (not listed).
  std::vector<LabelFrame> labels;
  std::vector<DetectionFrame> dets;
  for (std::uint32_t f = 0; f < 10; ++f) {
    LabelFrame l;
    l.frame = f;
    l.t_us = 1000000 + f * 100000;
    DetectionFrame d;
    d.frame = f;
    d.t_us = l.t_us;
    d.state = f == 0 ? NodeState::kCalibrating : NodeState::kMonitor;
    if (f >= 1) l.targets.push_back(target(1, "pedestrian", 0, f + 2));
    if (f >= 5) d.detections.push_back(covering(0));
    if (f >= 2) {
      l.targets.push_back(target(2, "car", 2000, 50));
      d.detections.push_back(covering(2000));
    }
    if (f >= 3) l.targets.push_back(target(3, "pedestrian", 4000, 3));
    l.targets.push_back(target(4, "pedestrian", 6000, 10));
    if (f >= 4) l.targets.push_back(target(5, "pedestrian", 8000, 10));
    if (f >= 6) d.detections.push_back(covering(8000));
    labels.push_back(l);
    dets.push_back(d);
  }
  std::vector<LateTarget> late;
  const LatencyMap m = first_detection_latency(labels, dets, &late);
  REQUIRE(m.count("pedestrian") == 1);
  CHECK(m.at("pedestrian").targets == 2);
  CHECK(m.at("pedestrian").never == 1);
  CHECK(m.at("pedestrian").max_sweeps == 4);
  CHECK(m.at("car").targets == 1);
  CHECK(m.at("car").max_sweeps == 0);
  REQUIRE(late.size() == 2);
  CHECK(late[0].id == 1);
  CHECK(late[0].cls == "pedestrian");
  CHECK(late[0].first_frame == 1);
  CHECK(late[0].sweeps == 4);
  CHECK_FALSE(late[0].never);
  CHECK(late[0].first_points == 3);
  CHECK(late[0].max_points == 6);  // sweeps 1..4 had 3..6 returns on it
  CHECK(late[1].id == 3);
  CHECK(late[1].never);
  CHECK(late[1].sweeps == 7);
  CHECK(late_targets_json(late) ==
        "[{\"id\":1,\"class\":\"pedestrian\",\"frame\":1,\"sweeps\":4,\"never\":false,\"first_points\":3,\"max_points\":6},"
        "{\"id\":3,\"class\":\"pedestrian\",\"frame\":3,\"sweeps\":7,\"never\":true,\"first_points\":3,\"max_points\":3}]");
  const std::string table = late_targets_table(late);
  CHECK(table.find("target 1 (pedestrian) from frame 1: covered after 4 sweeps, 3 returns at first, at most 6 before") !=
        std::string::npos);
  CHECK(table.find("target 3 (pedestrian) from frame 3: never covered in 7 sweeps") != std::string::npos);
  // Without the list the per-class figures are the same.
  CHECK(first_detection_latency(labels, dets).at("pedestrian").sum_sweeps == m.at("pedestrian").sum_sweeps);
  CHECK(late_targets_table({}).empty());
}
