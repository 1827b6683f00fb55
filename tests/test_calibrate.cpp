// Calibration (calibrate.h): the model of one sweep is the paper's chain bit for bit; the learned
// model ignores a cluttered site's scatter where the paper's golden frame alarms, and still finds
// objects; the self-checks refuse bad calibrations naming the sweep; the guarded update moves
// the reference slowly and never absorbs a stalled object; and on the real captures with a CR of
// thousands of static returns, calibrating on the first 5 sweeps leaves no false alarm while the
// paper's method alarms on nearly every sweep.
#include <catch2/catch.hpp>

#include <cmath>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "lxguard/site/calibrate.h"
#include "lxguard/image/imageops.h"
#include "lxguard/app/pipeline.h"
#include "lxguard/image/raster.h"
#include "tests/kernel_testing.h"
#include "tests/support/lidar_test_data.h"
#include "tests/support/synthetic_site.h"

using namespace lxg;
using lxg::testing::TestImage;

namespace {

const RasterMap kMap;  // the paper's 160 x 160 over the default CR
OwnedCalibrator g_cal;
Background g_bg, g_ref;
DetectScratch g_scratch;
GaussianScratch g_gs;
Pipeline g_pipe;

using Raw = std::vector<std::uint8_t>;

Raw raster(const std::vector<Point>& pts) {
  Raw r(kMaxImagePixels);
  REQUIRE(raster_points(Span<const Point>(pts.data(), pts.size()), kMap, 34,
                        ImageView{r.data(), kMap.width, kMap.height, kMap.width})
              .is_ok());
  return r;
}
ConstImageView view(const Raw& r) { return ConstImageView(r.data(), kMap.width, kMap.height, kMap.width); }

FrameStats stats(std::uint32_t returns = 30000, std::uint16_t coverage = 100) {
  FrameStats s;
  s.returns = returns;
  s.points = 5000;
  s.coverage_pct = coverage;
  return s;
}

// Components the area limit keeps (the paper's 13 dilations and 1100 px^2).
int detections(const Raw& raw, Background* bg, ComponentList* out = nullptr) {
  ComponentList comps;
  DetectParams p;
  REQUIRE(detect_components(view(raw), bg, p, &g_scratch, &comps).is_ok());
  int kept = 0;
  for (const Component& c : comps) kept += component_kept(c, ObjectParams{});
  if (out) *out = comps;
  return kept;
}

Status calibrate(const std::vector<Raw>& sweeps, CalibrationParams p = {}, Background* out = &g_bg) {
  p.mode = BackgroundMode::kLearned;
  p.frames = static_cast<std::uint16_t>(sweeps.size());
  REQUIRE(g_cal.begin(p, kMap.width, kMap.height, DetectParams{}, ObjectParams{}).is_ok());
  for (std::size_t k = 0; k < sweeps.size(); ++k)
    REQUIRE(g_cal.add_sweep(view(sweeps[k]), stats(), static_cast<std::uint32_t>(k), &g_gs).is_ok());
  return g_cal.finish(out, &g_scratch);
}

std::vector<Raw> site_sweeps(lxgtest::SyntheticSite& site, int n) {
  std::vector<Raw> v;
  for (int k = 0; k < n; ++k) v.push_back(raster(site.clutter()));
  return v;
}

}  // namespace

TEST_CASE("calibrate: a model of one sweep is the paper's golden frame, bit for bit") {
  lxgtest::SyntheticSite site(1);
  const Raw golden = raster(site.clutter());
  REQUIRE(background_from_raw(view(golden), &g_ref, &g_gs).is_ok());
  for (BackgroundMode mode : {BackgroundMode::kGolden, BackgroundMode::kLearned}) {
    CalibrationParams p;
    p.mode = mode;
    p.frames = 1;
    REQUIRE(g_cal.begin(p, kMap.width, kMap.height, DetectParams{}, ObjectParams{}).is_ok());
    REQUIRE(g_cal.add_sweep(view(golden), stats(), 5, &g_gs).is_ok());
    REQUIRE(g_cal.complete());
    REQUIRE(g_cal.finish(&g_bg, &g_scratch).is_ok());
    CHECK_FALSE(g_cal.report().leave_one_out);
    CHECK_FALSE(g_bg.learned);
    CHECK(std::equal(g_bg.smoothed, g_bg.smoothed + kMaxImagePixels, g_ref.smoothed));
    CHECK(std::count(g_bg.tolerance_up, g_bg.tolerance_up + kMaxImagePixels, 0) == kMaxImagePixels);
    CHECK(std::count(g_bg.tolerance_down, g_bg.tolerance_down + kMaxImagePixels, 0) == kMaxImagePixels);
    // Frames through the chain: the same mask as absdiff + threshold of the two smoothed images.
    std::mt19937 rng(3);
    for (int it = 0; it < 12; ++it) {
      const Raw frame = it % 2 ? raster(site.clutter()) : [&] {
        TestImage r = lxg::testing::random_image(rng, kMap.width, kMap.height, 1);
        Raw out(kMaxImagePixels);
        for (int y = 0; y < kMap.height; ++y)
          for (int x = 0; x < kMap.width; ++x) out[static_cast<std::size_t>(y) * kMap.width + x] = r.at(x, y);
        return out;
      }();
      ComponentList a, b;
      const int da = detections(frame, &g_bg, &a);
      const BitImage mask = g_scratch.binary;
      const int db = detections(frame, &g_ref, &b);
      CHECK(da == db);
      REQUIRE(a.size() == b.size());
      for (std::size_t i = 0; i < a.size(); ++i) CHECK(std::memcmp(&a[i], &b[i], sizeof(Component)) == 0);
      TestImage f(kMap.width, kMap.height), bgs(kMap.width, kMap.height);
      for (int y = 0; y < kMap.height; ++y)
        for (int x = 0; x < kMap.width; ++x) {
          f.at(x, y) = frame[static_cast<std::size_t>(y) * kMap.width + x];
          bgs.at(x, y) = g_ref.smoothed[y * kMap.width + x];
        }
      TestImage want = lxg::testing::naive_gaussian(f);
      REQUIRE(absdiff_threshold(want.cview(), bgs.cview(), 9, want.view()).is_ok());
      int diff = 0;
      for (int y = 0; y < kMap.height; ++y)
        for (int x = 0; x < kMap.width; ++x) diff += mask.get(x, y) != (want.at(x, y) != 0);
      CHECK(diff == 0);
    }
  }
}

TEST_CASE("calibrate: the learned model ignores the site's scatter where the golden frame alarms") {
  lxgtest::SyntheticSite site(2);
  const std::vector<Raw> cal = site_sweeps(site, 5);
  REQUIRE(calibrate(cal).is_ok());
  const CalibrationReport& rep = g_cal.report();
  CHECK(g_bg.learned);
  CHECK(rep.leave_one_out);
  CHECK(rep.worst_area_x2 < rep.limit_area_x2);
  CHECK(rep.in_sample_excess <= -9);  // every calibration sweep lies t inside its band
  CHECK(rep.tolerant_px > 1000);
  CHECK(rep.mean_band_x16 > 19 * 16);  // wider than the paper's band where the site is lit
  REQUIRE(background_from_raw(view(cal[0]), &g_ref, &g_gs).is_ok());
  int learned = 0, golden = 0;
  for (int k = 0; k < 40; ++k) {
    const Raw sweep = raster(site.clutter());
    learned += detections(sweep, &g_bg) > 0;
    golden += detections(sweep, &g_ref) > 0;
  }
  CHECK(learned == 0);
  CHECK(golden >= 30);  // the paper's method: a false alarm on most sweeps of this site

  // Small objects over open ground are found exactly as before: there the band is the paper's.
  static Background open;
  const Raw empty = raster({});
  REQUIRE(background_from_raw(view(empty), &open, &g_gs).is_ok());
  for (int k = 0; k < 10; ++k) {
    std::vector<Point> small;  // about 0.35 m x 0.3 m, one or two scan lines
    site.box(&small, 7800 + 40 * k, 8150 + 40 * k, -1500, -1200, 60, 40, 9000);
    std::vector<Point> scene = site.clutter();
    scene.insert(scene.end(), small.begin(), small.end());
    ComponentList got;
    CHECK(detections(raster(scene), &g_bg, &got) == 1);
    CHECK(detections(raster(small), &open) == 1);
  }
}

TEST_CASE("calibrate: refusals name the sweep") {
  lxgtest::SyntheticSite site(3);
  std::vector<Raw> cal = site_sweeps(site, 5);
  CalibrationParams p;
  p.mode = BackgroundMode::kLearned;
  p.frames = 5;

  SECTION("a sweep not fully seen") {
    REQUIRE(g_cal.begin(p, kMap.width, kMap.height, DetectParams{}, ObjectParams{}).is_ok());
    REQUIRE(g_cal.add_sweep(view(cal[0]), stats(), 10, &g_gs).is_ok());
    REQUIRE(g_cal.add_sweep(view(cal[1]), stats(), 11, &g_gs).is_ok());
    const Status st = g_cal.add_sweep(view(cal[2]), stats(30000, 80), 12, &g_gs);
    CHECK(st.code() == StatusCode::kFailedPrecondition);
    CHECK(std::string(st.reason()) == "calibration: a sweep covered too little of the field of view");
    CHECK(g_cal.report().issue == CalibrationIssue::kCoverage);
    CHECK(g_cal.report().failed_sweep == 2);
    CHECK(g_cal.report().sweep[2].frame == 12);
    FrameStats dropped = stats();
    dropped.points_dropped = 1;
    CHECK(std::string(g_cal.add_sweep(view(cal[2]), dropped, 12, &g_gs).reason()) ==
          "calibration: a sweep lost points (frame buffer full)");
    CHECK_FALSE(g_cal.complete());
    CHECK(g_cal.finish(&g_bg, &g_scratch).code() == StatusCode::kFailedPrecondition);
  }
  SECTION("a sweep with far fewer returns (a blocked window)") {
    REQUIRE(g_cal.begin(p, kMap.width, kMap.height, DetectParams{}, ObjectParams{}).is_ok());
    for (int k = 0; k < 5; ++k)
      REQUIRE(g_cal.add_sweep(view(cal[k]), stats(k == 3 ? 9000 : 30000), static_cast<std::uint32_t>(k), &g_gs).is_ok());
    const Status st = g_cal.finish(&g_bg, &g_scratch);
    CHECK(st.code() == StatusCode::kFailedPrecondition);
    CHECK(g_cal.report().issue == CalibrationIssue::kFewReturns);
    CHECK(g_cal.report().failed_sweep == 3);
  }
  SECTION("a sweep that is not empty") {
    std::vector<Point> scene = site.clutter();
    site.box(&scene, 5000, 6800, -1600, -400, 70, 50, 8500);  // someone walking through
    cal[1] = raster(scene);
    const Status st = calibrate(cal);
    CHECK(std::string(st.reason()) == "calibration: a sweep is not empty (it holds a detection the others do not)");
    CHECK(g_cal.report().issue == CalibrationIssue::kNotEmpty);
    CHECK(g_cal.report().failed_sweep == 1);
    CHECK(g_cal.report().sweep[1].detections >= 1);
    for (int k : {0, 2, 3, 4}) CHECK(g_cal.report().sweep[k].detections == 0);
  }
  SECTION("a moving scene") {
    for (int k = 0; k < 5; ++k) {
      std::vector<Point> moved = site.clutter();
      for (Point& q : moved) q.z_mm += 120 * k;  // a sensor sagging on its mount
      cal[k] = raster(moved);
    }
    const Status st = calibrate(cal);
    CHECK(std::string(st.reason()) == "calibration: the scene was moving (the sweeps disagree with each other)");
    CHECK(g_cal.report().issue == CalibrationIssue::kMoving);
    CHECK(g_cal.report().failed_sweep >= 0);
  }
  SECTION("a refused calibration leaves its output invalid, even a model it was given") {
    // (Its envelopes are built in the output's planes, calibrate.h: a refusal must never leave
    // a valid model with scribbled planes.)
    REQUIRE(calibrate(cal).is_ok());
    REQUIRE(g_bg.valid());
    std::vector<Point> scene = site.clutter();
    site.box(&scene, 5000, 6800, -1600, -400, 70, 50, 8500);
    cal[2] = raster(scene);
    CHECK(calibrate(cal).code() == StatusCode::kFailedPrecondition);
    CHECK_FALSE(g_bg.valid());
  }
  SECTION("a model is not written by a refused calibration") {
    g_bg.width = g_bg.height = 0;
    std::vector<Point> scene = site.clutter();
    site.box(&scene, 5000, 6800, -1600, -400, 70, 50, 8500);
    cal[4] = raster(scene);
    CHECK_FALSE(calibrate(cal).is_ok());
    CHECK_FALSE(g_bg.valid());
  }
}

TEST_CASE("calibrate: parameters are validated by their config names") {
  CalibrationParams p;
  CHECK(validate(p).is_ok());
  p.frames = 17;
  CHECK(std::string(validate(p).reason()) == "background.calibration_frames: must be 1..16");
  p = {};
  p.tolerance_x_px = 5;
  CHECK(std::string(validate(p).reason()) == "background.tolerance_px: each must be 0..4");
  UpdateParams u;
  CHECK(validate(u).is_ok());
  u.interval_s = 0;
  CHECK(std::string(validate(u).reason()) == "background.update_interval_s: must be 1..86400");
  BackgroundMode m = BackgroundMode::kGolden;
  CHECK(parse_background_mode("learned", &m));
  CHECK(m == BackgroundMode::kLearned);
  CHECK_FALSE(parse_background_mode("Learned", &m));
  CHECK(std::string(background_mode_name(m)) == "learned");
  CHECK(g_cal.begin(p, 0, 10, DetectParams{}, ObjectParams{}).code() == StatusCode::kInvalidArgument);
  CHECK(g_cal.add_sweep(view(raster({})), stats(), 0, &g_gs).code() == StatusCode::kFailedPrecondition);
}

TEST_CASE("calibrate: the update moves the reference by at most a step, never under the mask") {
  TestImage flat(40, 30, 100);
  REQUIRE(background_from_smoothed(flat.cview(), &g_bg).is_ok());
  REQUIRE(background_prepare(&g_bg, 9).is_ok());
  TestImage frame(40, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) frame.at(x, y) = static_cast<std::uint8_t>(x < 20 ? 110 : 99);
  BitImage fg;
  REQUIRE(bit_image_reset(&fg, 40, 30).is_ok());
  for (int y = 10; y < 20; ++y) bit_row_set_range(fg.row(static_cast<std::size_t>(y)), 15, 24);
  const std::uint32_t changed = background_update(&g_bg, frame.cview(), fg, 2);
  CHECK(changed == 40 * 30 - 10 * 10);
  CHECK(g_bg.above_threshold == -1);  // the band follows the reference
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const bool masked = y >= 10 && y < 20 && x >= 15 && x < 25;
      const int want = masked ? 100 : x < 20 ? 102 : 99;
      CHECK(g_bg.smoothed[y * 40 + x] == want);
    }
  // Nothing to do, or a frame of another size: no change.
  CHECK(background_update(&g_bg, TestImage(41, 30).cview(), fg, 2) == 0);
}

TEST_CASE("calibrate: no number of updates absorbs an object standing in the CR") {
  lxgtest::SyntheticSite site(4);
  REQUIRE(calibrate(site_sweeps(site, 5)).is_ok());
  Raw smoothed(kMaxImagePixels);
  for (int k = 0; k < 600; ++k) {  // far more steps than the car's contrast: a full absorption
    std::vector<Point> scene = site.clutter();
    site.box(&scene, 4000, 8500, -1600, -300, 80, 60, 8500);  // a stalled car on the track
    const Raw raw = raster(scene);
    REQUIRE(detections(raw, &g_bg) >= 1);
    REQUIRE(gaussian11(view(raw), ImageView{smoothed.data(), kMap.width, kMap.height, kMap.width}, &g_gs).is_ok());
    // Even with no guard at all, only pixels away from the detection move.
    background_update(&g_bg, view(smoothed), g_scratch.dilated, 1);
  }
  std::vector<Point> scene = site.clutter();
  site.box(&scene, 4000, 8500, -1600, -300, 80, 60, 8500);
  CHECK(detections(raster(scene), &g_bg) >= 1);
}

namespace {

struct RunCount {
  int monitored = 0, detected = 0, alarmed = 0, faults = 0;
  std::uint32_t min_points = UINT32_MAX;
  std::uint32_t min_gated = UINT32_MAX;  // gated points, monitored frames
  std::uint32_t farthest_object_mm = 0;  // centroid distance of the farthest detection before
                                         // sweep 36 (the VeloView scene moves from there on)
  int off_drifting_wall = 0;  // detections from sweep 36 on neither near the sensor nor on the
                              // VeloView wall that moves (test_calibrate_cli.cpp: kDriftFrom)
  bool calibrated = false;
};

RunCount run_capture(const std::string& path, const Config& c) {
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  REQUIRE(g_pipe.configure(s).is_ok());
  RunCount n;
  auto count = [&](const FrameReport* r) {
    if (!r) return;
    if (r->calibration && r->calibration->issue == CalibrationIssue::kNone) n.calibrated = true;
    if (r->state == NodeState::kFault) ++n.faults;
    if (r->state != NodeState::kMonitor) return;
    ++n.monitored;
    n.detected += !r->objects.empty();
    n.alarmed += r->alarm;
    n.min_points = std::min(n.min_points, r->sweep.points);
    if (r->range_gate) n.min_gated = std::min(n.min_gated, r->gated_points);
    for (const Object& o : r->objects) {
      const double d = std::sqrt(double(o.centroid_mm[0]) * o.centroid_mm[0] +
                                 double(o.centroid_mm[1]) * o.centroid_mm[1] +
                                 double(o.centroid_mm[2]) * o.centroid_mm[2]);
      if (r->frame < 36)
        n.farthest_object_mm = std::max(n.farthest_object_mm, static_cast<std::uint32_t>(d));
      else if (!(d <= 1500 || (d > 6800 && d < 7600)))  // (segments.h: a part of the near surface
                                                          // has its own centroid, up to 1.4 m out)
        ++n.off_drifting_wall;
    }
  };
  for (const auto& d : lxgtest::datagrams(path))
    count(g_pipe.on_datagram(d.kind, ByteSpan(d.payload.data(), d.payload.size())));
  count(g_pipe.flush());
  return n;
}

// The CRs of the real-capture tests: thousands of static returns per sweep (the captures' first
// sweep is partial, hence calibration from frame 1). tests/data/calib/ has the same as JSON.
Config capture_config(bool veloview, BackgroundMode mode, bool gate = false) {
  Config c;
  c.background.range_gate = gate;
  c.lidar.source_ip = 0;  // the captures come from 192.168.1.200 / 10.0.0.100
  if (veloview) {
    c.fov = {0, 36000};
    c.cr.x = {-500, 3000};
    c.cr.y = {-3000, 8000};
  } else {
    c.cr.x = {-4000, 3000};
    c.cr.y = {300, 3000};
  }
  c.background.frame = 1;
  c.background.mode = mode;
  return c;
}

}  // namespace

// The XZ band model alone (no range gate), as issue 8 asks; with the gate see the next test.
TEST_CASE("calibrate: real captures, calibrated on their first 5 sweeps, raise no false alarm") {
  for (bool veloview : {true, false}) {
    const std::string path = veloview ? lxgtest::kVeloview : lxgtest::kGoPcap;
    INFO(path);
    const RunCount learned = run_capture(path, capture_config(veloview, BackgroundMode::kLearned));
    CHECK(learned.calibrated);
    CHECK(learned.monitored >= (veloview ? 44 : 7));
    CHECK(learned.min_points >= 3000);  // thousands of static returns in every sweep
    CHECK(learned.detected == 0);
    CHECK(learned.alarmed == 0);
    // The paper's method on the same CR: one golden frame, threshold 9.
    const RunCount golden = run_capture(path, capture_config(veloview, BackgroundMode::kGolden));
    CHECK(golden.monitored >= (veloview ? 48 : 11));
    CHECK(golden.detected * 10 >= golden.monitored * 9);
    CHECK(golden.alarmed * 10 >= golden.monitored * 9);
  }
}

// With the range gate the same captures calibrate on 5 + 5 sweeps. The vlp16-go recording
// stays clear. The VeloView capture is not an empty scene: from sweep 6 something stands
// 0.8 m from the sensor (laser 12 at 185 deg reads 24 m in sweeps 1..5, 0.78 m in 6..36), and
// from sweep 36 another surface comes to 0.9 m at 92 deg (9.4 m before). In XZ both fall on the
// room's clutter and the band model alone never sees them; along their rays they are metres in
// front of the static surface, and the gate finds them: every detection is one of those two,
// within 1.2 m of the sensor (tests/data/calib/README.md has the per-ray evidence). From sweep
// 36 the scene itself moves (a wall at 7.4 m comes 130 mm nearer by sweep 50), and the
// small-object rule may see that wall's edge: allowed there, 6.8..7.6 m out.
TEST_CASE("calibrate: real captures with the range gate: clear, except real objects near the sensor") {
  for (bool veloview : {true, false}) {
    const std::string path = veloview ? lxgtest::kVeloview : lxgtest::kGoPcap;
    INFO(path);
    const RunCount n = run_capture(path, capture_config(veloview, BackgroundMode::kLearned, true));
    CHECK(n.calibrated);
    CHECK(n.monitored >= (veloview ? 39 : 1));
    CHECK(n.min_points >= 3000);
    CHECK(n.min_gated * 100 >= n.min_points * 95);  // the static returns are gated
    if (!veloview) {
      CHECK(n.detected == 0);
      CHECK(n.alarmed == 0);
    } else {
      CHECK(n.detected >= 15);
      CHECK(n.farthest_object_mm <= 1200);
      CHECK(n.off_drifting_wall == 0);
    }
  }
}

TEST_CASE("calibrate: the pipeline calibrates from its input, refuses a moving scene, recalibrates") {
  Config c;
  c.background.mode = BackgroundMode::kLearned;
  c.background.range_gate = false;  // the synthetic site's points carry no rays (test_pipeline_gate)
  c.background.frame = 2;
  c.background.calibration_frames = 4;
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  REQUIRE(g_pipe.configure(s).is_ok());
  lxgtest::SyntheticSite site(5);
  std::uint32_t t = 1000000;
  std::vector<Point> pts;
  auto feed = [&](int shift_mm) {
    pts = site.clutter();
    for (Point& q : pts) q.z_mm += shift_mm;
    t += 100000;
    return g_pipe.on_frame(lxgtest::frame_of(pts, t));
  };
  for (int k = 0; k < 2; ++k) CHECK(feed(0)->state == NodeState::kCalibrating);  // before frame 2
  for (int k = 0; k < 3; ++k) CHECK(feed(150 * k)->state == NodeState::kCalibrating);
  const FrameReport* r = feed(450);  // the 4th sweep: the scene moved all along
  REQUIRE(r->calibration != nullptr);
  CHECK(r->calibration->issue == CalibrationIssue::kMoving);
  CHECK(r->state == NodeState::kFault);
  CHECK(r->fault == FaultCode::kBackground);
  CHECK_FALSE(g_pipe.has_background());
  for (int k = 0; k < 3; ++k) CHECK(feed(0)->state == NodeState::kCalibrating);
  r = feed(0);
  REQUIRE(r->calibration != nullptr);
  CHECK(r->calibration->issue == CalibrationIssue::kNone);
  CHECK(r->background_learned);
  CHECK(g_pipe.has_background());
  r = feed(0);
  CHECK(r->state == NodeState::kMonitor);
  CHECK(r->objects.empty());
  // CALIBRATE on command: the model goes, the next 4 sweeps make a new one.
  g_pipe.start_calibration();
  CHECK_FALSE(g_pipe.has_background());
  for (int k = 0; k < 3; ++k) CHECK(feed(0)->state == NodeState::kCalibrating);
  CHECK(feed(0)->calibration->issue == CalibrationIssue::kNone);
  CHECK(feed(0)->state == NodeState::kMonitor);
}

TEST_CASE("calibrate: guarded update runs only when quiet, and a stalled car stays detected") {
  Config c;
  c.background.mode = BackgroundMode::kLearned;
  c.background.range_gate = false;  // (as above: no rays)
  c.background.frame = 0;
  c.background.update = true;
  c.background.update_quiet_s = 5;
  c.background.update_interval_s = 1;
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  REQUIRE(g_pipe.configure(s).is_ok());
  lxgtest::SyntheticSite site(6);
  std::uint32_t t = 3590000000u;  // the lidar hour wraps during the run
  std::vector<Point> pts;
  auto feed = [&](bool car) {
    pts = site.clutter();
    if (car) site.box(&pts, 4000, 8500, -1600, -300, 80, 60, 8500);
    t = (t + 100000) % kLidarHourUs;
    return g_pipe.on_frame(lxgtest::frame_of(pts, t));
  };
  for (int k = 0; k < 5; ++k) feed(false);
  REQUIRE(g_pipe.has_background());
  // 30 s of the empty site: after 5 quiet seconds, one update per second.
  const FrameReport* r = nullptr;
  for (int k = 0; k < 300; ++k) {
    r = feed(false);
    REQUIRE(r->state == NodeState::kMonitor);
    REQUIRE(r->objects.empty());
  }
  CHECK(r->background_updates >= 24);
  CHECK(r->background_updates <= 26);
  CHECK(r->background_last_update_t_us != 0);
  const std::uint32_t before = r->background_updates;
  // The car stalls for 2 minutes: detected in every frame, the alarm up, no update.
  for (int k = 0; k < 1200; ++k) {
    r = feed(true);
    REQUIRE(r->objects.size() >= 1);
    REQUIRE(r->alarm);
    REQUIRE(r->background_updates == before);
  }
  // It leaves: the alarm clears after the hold-off, updates resume after the quiet time.
  for (int k = 0; k < 100; ++k) r = feed(false);
  CHECK_FALSE(r->alarm);
  CHECK(r->alarm_status.state == AlarmState::kClear);
  CHECK(r->background_updates > before);
}
