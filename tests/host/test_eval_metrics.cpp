#include <catch2/catch.hpp>

#include <cmath>

#include "tools/lib/eval_metrics.h"

using namespace lxg::tools;

namespace {
BoxXZ box(int x0, int x1, int z0, int z1) { return BoxXZ{x0, x1, z0, z1}; }
}  // namespace

TEST_CASE("eval: overlap needs both x and z, touching counts") {
  CHECK(overlaps(box(0, 10, 0, 10), box(10, 20, 10, 20)));
  CHECK_FALSE(overlaps(box(0, 10, 0, 10), box(11, 20, 0, 10)));
  CHECK_FALSE(overlaps(box(0, 10, 0, 10), box(0, 10, 11, 20)));
  CHECK(overlaps(box(0, 100, 0, 100), box(40, 50, 40, 50)));  // containment
}

TEST_CASE("eval: the five frame outcomes of REFERENCE.md section 5") {
  const BoxXZ a = box(0, 10, 0, 10), b = box(100, 110, 0, 10), c = box(500, 510, 0, 10);
  CHECK(classify_frame({}, {}) == Outcome::kTrueNegative);
  CHECK(classify_frame({}, {a}) == Outcome::kFalsePositiveEmpty);
  CHECK(classify_frame({a}, {a}) == Outcome::kTruePositive);
  CHECK(classify_frame({a, b}, {box(0, 110, 0, 10)}) == Outcome::kTruePositive);  // one covers two
  CHECK(classify_frame({a, b}, {a}) == Outcome::kFalseNegative);
  CHECK(classify_frame({a}, {}) == Outcome::kFalseNegative);
  CHECK(classify_frame({a}, {a, c}) == Outcome::kFalsePositiveNonEmpty);
  CHECK(classify_frame({a, b}, {a, c}) == Outcome::kFalseNegative);  // a miss outranks an extra
}

TEST_CASE("eval: rates, and NaN rather than a perfect score when undefined") {
  Confusion c;
  for (int i = 0; i < 90; ++i) c.add(Outcome::kTruePositive);
  for (int i = 0; i < 5; ++i) c.add(Outcome::kFalseNegative);
  for (int i = 0; i < 100; ++i) c.add(Outcome::kTrueNegative);
  for (int i = 0; i < 3; ++i) c.add(Outcome::kFalsePositiveEmpty);
  c.add(Outcome::kFalsePositiveNonEmpty);
  CHECK(c.frames() == 199);
  CHECK(c.sensitivity() == Approx(90.0 / 95));
  CHECK(c.specificity() == Approx(100.0 / 104));
  CHECK(c.precision() == Approx(90.0 / 94));
  const double p = 90.0 / 94, s = 90.0 / 95;
  CHECK(c.f1() == Approx(2 * p * s / (p + s)));
  Confusion empty;
  CHECK(std::isnan(empty.sensitivity()));
  CHECK(std::isnan(empty.f1()));
}

TEST_CASE("eval: ID switches and speed error") {
  std::vector<FrameForTracking> frames;
  // Target 7 moves at 10 m/s; the detection's track id changes once; the estimate reads 10.5 m/s
  // once settled (frame 2 on).
  for (int i = 0; i < 6; ++i) {
    FrameForTracking f;
    f.t_us = static_cast<std::uint32_t>(i) * 100000u;
    const int x = i * 1000;
    f.targets.push_back({7, box(x, x + 500, 0, 1000), 10000.0, true});
    const std::uint32_t track = i < 3 ? 1 : 2;
    f.detections.push_back({track, box(x - 50, x + 550, 0, 1000), 10500.0, i >= 2});
    // A detection covering two targets says nothing about either one's speed.
    f.targets.push_back({8, box(50000, 50100, 0, 100), 0.0, true});
    f.targets.push_back({9, box(50200, 50300, 0, 100), 0.0, true});
    f.detections.push_back({5, box(49900, 50400, 0, 100), 900.0, true});
    frames.push_back(f);
  }
  auto t = tracking_figures(frames);
  CHECK(t.id_switches == 1);
  CHECK(t.matched_target_frames == 18);
  CHECK(t.speed_samples == 4);
  CHECK(t.speed_mae_mm_s == Approx(500.0));
  CHECK(t.speed_max_error_mm_s == Approx(500.0));
}
