// The Pipeline with the range gate (pipeline.h, range_gate.h) on ray-cast sweeps made here: a
// wall, a post, and a pedestrian in line with the post in XZ but four metres in front of it.
// Without the gate the pedestrian's pixels fall on the post's, lit in the learned background
// with a wide band, and it is missed; with the gate the post's points are background along
// their own rays and the pedestrian is found. Also: the two calibration phases, restarts,
// CALIBRATE, and that the golden mode never gates.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "lxguard/app/pipeline.h"

using namespace lxg;

namespace {

Pipeline g_pipe;
constexpr double kPi = 3.14159265358979323846;

struct Box {
  double x0, x1, y0, y1, z0, z1;  // m
};

// The scene (m, sensor at the origin, y the depth): a wall across the CR's far end, a post
// 0.4 m wide at x = 3 m, and optionally a pedestrian 0.25 m wide at the post's x, 6 m away.
const Box kWall{-12.5, 12.5, 13.5, 13.7, -1.7, 2.3};
const Box kPost{2.8, 3.2, 10.0, 10.4, -1.7, 2.3};
const Box kPedestrian{2.88, 3.13, 6.0, 6.3, -1.7, 0.05};

// Distance along the ray (unit direction d) to the box, or a negative value for a miss.
double hit(const Box& b, const double d[3]) {
  const double lo[3] = {b.x0, b.y0, b.z0}, hi[3] = {b.x1, b.y1, b.z1};
  double t0 = 0, t1 = 1e9;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-12) {
      if (0 < lo[i] || 0 > hi[i]) return -1;
      continue;
    }
    double a = lo[i] / d[i], c = hi[i] / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 ? t0 : -1;
}

// One sweep: the VLP-16's 16 lasers (-15..15 deg), firings every 0.2 deg from a phase that
// moves from sweep to sweep, range noise of +-30 mm; CR points only.
std::vector<Point> sweep(std::mt19937& rng, const Box* target) {
  std::vector<Point> pts;
  std::uniform_real_distribution<double> phase(0.0, 0.2), noise(-0.03, 0.03);
  const double start = -70.0 + phase(rng);
  for (double az = start; az < 70.0; az += 0.2) {
    for (int l = 0; l < 16; ++l) {
      const int elev_deg = l % 2 == 0 ? -15 + l : l;  // the VLP-16's order: -15, 1, -13, 3, ...
      const double el = elev_deg * kPi / 180, a = az * kPi / 180;
      const double d[3] = {std::cos(el) * std::sin(a), std::cos(el) * std::cos(a), std::sin(el)};
      double best = -1;
      for (const Box* b : {&kWall, &kPost, target}) {
        if (b == nullptr) continue;
        const double t = hit(*b, d);
        if (t > 0 && (best < 0 || t < best)) best = t;
      }
      if (best < 0) continue;
      const double r = best + noise(rng);
      Point p;
      p.x_mm = static_cast<std::int32_t>(std::lround(r * d[0] * 1000));
      p.y_mm = static_cast<std::int32_t>(std::lround(r * d[1] * 1000));
      p.z_mm = static_cast<std::int32_t>(std::lround(r * d[2] * 1000));
      p.distance_mm = static_cast<std::uint32_t>(std::lround(r * 1000)) / 2 * 2;
      p.laser = static_cast<std::uint8_t>(l);
      p.azimuth_cdeg = static_cast<std::uint16_t>(std::lround((az < 0 ? az + 360 : az) * 100)) % 36000;
      const Config c;
      if (p.x_mm < c.cr.x.min_mm || p.x_mm > c.cr.x.max_mm || p.y_mm < c.cr.y.min_mm || p.y_mm > c.cr.y.max_mm ||
          p.z_mm < c.cr.z.min_mm || p.z_mm > c.cr.z.max_mm)
        continue;
      pts.push_back(p);
    }
  }
  return pts;
}

Frame frame_of(const std::vector<Point>& pts, std::uint32_t t_us) {
  Frame f;
  f.points = Span<const Point>(pts.data(), pts.size());
  f.stats.t_us = t_us;
  f.stats.points = static_cast<std::uint32_t>(pts.size());
  f.stats.returns = static_cast<std::uint32_t>(pts.size()) + 5000;
  f.stats.coverage_pct = 100;
  f.stats.covered_cdeg = 18000;
  f.stats.rpm = 600;
  return f;
}

struct Feeder {
  Pipeline* pipe = &g_pipe;
  std::mt19937 rng{7};
  std::uint32_t t = 1000000;
  std::vector<Point> pts;
  const FrameReport* operator()(bool pedestrian, std::uint16_t coverage = 100) {
    return (*this)(pedestrian ? &kPedestrian : nullptr, coverage);
  }
  const FrameReport* operator()(const Box* target, std::uint16_t coverage = 100) {
    pts = sweep(rng, target);
    t += 100000;
    Frame f = frame_of(pts, t);
    f.stats.coverage_pct = coverage;
    return pipe->on_frame(f);
  }
};

void configure(BackgroundMode mode, bool gate, bool isolated = false, bool update = false, Pipeline* pipe = &g_pipe) {
  Config c;
  c.background.mode = mode;
  c.background.frame = 0;
  c.background.range_gate = gate;
  c.background.isolated = isolated;
  c.background.update = update;
  c.background.update_quiet_s = 1;
  c.background.update_interval_s = 1;
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  REQUIRE(pipe->configure(s).is_ok());
}

// Calibrates on empty sweeps, then counts the frames of `frames` with the pedestrian that
// report an object holding most of its points.
int detected_frames(bool gate, int frames, bool isolated = false) {
  configure(BackgroundMode::kLearned, gate, isolated);
  Feeder feed;
  const int calibration = gate ? 10 : 5;
  for (int k = 0; k < calibration; ++k) REQUIRE(feed(false)->state == NodeState::kCalibrating);
  for (int k = 0; k < 20; ++k) {
    const FrameReport* r = feed(false);
    REQUIRE(r->state == NodeState::kMonitor);
    REQUIRE(r->objects.empty());  // the empty scene stays clear either way
  }
  int found = 0;
  for (int k = 0; k < frames; ++k) {
    const FrameReport* r = feed(true);
    REQUIRE(r->state == NodeState::kMonitor);
    for (const Object& o : r->objects)
      if (o.centroid_mm[0] > 2700 && o.centroid_mm[0] < 3300 && o.centroid_mm[1] < 7000) {
        ++found;
        break;
      }
  }
  return found;
}

}  // namespace

TEST_CASE("pipeline gate: a pedestrian in line with a post in XZ: found with the gate, missed without") {
  const int frames = 30;
  const int with_gate = detected_frames(true, frames);
  const int without = detected_frames(false, frames);
  CHECK(with_gate == frames);
  CHECK(without == 0);  // the XZ chain alone cannot tell it from the post
}

// Stray returns (snow, rain) that are alone in 3D but line up in XZ: one return each on rays
// through x = -6 m, z rising by 50 mm a return (a blob tall enough for the min area), at depths
// 4..12 m: a laser and a few degrees of azimuth apart.
std::vector<Point> strays(std::uint32_t depth_offset_mm) {
  std::vector<Point> out;
  for (int k = 0; k < 17; ++k) {
    Point p;
    p.x_mm = -6000;
    p.y_mm = static_cast<std::int32_t>(4000 + 500 * k + depth_offset_mm);
    p.z_mm = -1200 + 50 * k;
    const double r_xy = std::hypot(p.x_mm, p.y_mm);
    p.distance_mm = static_cast<std::uint32_t>(std::lround(std::hypot(r_xy, p.z_mm))) / 2 * 2;
    const double az = std::atan2(p.x_mm, p.y_mm) * 180 / kPi;
    p.azimuth_cdeg = static_cast<std::uint16_t>(std::lround((az < 0 ? az + 360 : az) * 100)) % 36000;
    p.laser = static_cast<std::uint8_t>(2 * (k % 8));  // downward lasers, an even id apart
    out.push_back(p);
  }
  return out;
}

int frames_with_objects(bool isolated, int frames) {
  configure(BackgroundMode::kLearned, true, isolated);
  Feeder feed;
  for (int k = 0; k < 10; ++k) REQUIRE(feed(false)->state == NodeState::kCalibrating);
  int with = 0;
  for (int k = 0; k < frames; ++k) {
    std::vector<Point> pts = sweep(feed.rng, nullptr);
    const std::vector<Point> s = strays(static_cast<std::uint32_t>(37 * k % 200));
    // In firing order: each stray goes where its azimuth falls among the sweep's points.
    for (const Point& q : s) {
      auto at = std::find_if(pts.begin(), pts.end(), [&](const Point& p) {
        const int a = p.azimuth_cdeg > 18000 ? p.azimuth_cdeg - 36000 : p.azimuth_cdeg;
        const int b = q.azimuth_cdeg > 18000 ? q.azimuth_cdeg - 36000 : q.azimuth_cdeg;
        return a > b;
      });
      pts.insert(at, q);
    }
    feed.t += 100000;
    const FrameReport* r = g_pipe.on_frame(frame_of(pts, feed.t));
    REQUIRE(r->state == NodeState::kMonitor);
    if (isolated) CHECK(r->isolated_points >= s.size());
    with += r->objects.empty() ? 0 : 1;
  }
  return with;
}

TEST_CASE("pipeline gate: stray returns that line up in XZ: a detection, unless the isolated filter is on") {
  CHECK(frames_with_objects(false, 10) == 10);  // the XZ projection adds them up
  CHECK(frames_with_objects(true, 10) == 0);    // alone in 3D: dropped before the raster
  // The filter keeps what a target's surface returns: the pedestrian by the post is still found.
  CHECK(detected_frames(true, 30, true) == 30);
}

TEST_CASE("pipeline gate: two calibration phases, gated frames, restarts, CALIBRATE") {
  configure(BackgroundMode::kLearned, true);
  Feeder feed;
  const FrameReport* r = nullptr;
  for (int k = 0; k < 4; ++k) {
    r = feed(false);
    CHECK(r->state == NodeState::kCalibrating);
    CHECK_FALSE(r->range_gate);
    CHECK(r->range_gate_learned == nullptr);
  }
  r = feed(false);  // sweep 5: the gate is learned
  REQUIRE(r->range_gate_learned != nullptr);
  CHECK(r->range_gate_learned->sweeps == 5);
  CHECK(r->range_gate_learned->static_cells > 1000);
  CHECK(r->calibration == nullptr);
  CHECK(r->state == NodeState::kCalibrating);
  CHECK(g_pipe.range_gate().valid());
  // Phase 2: gated sweeps; almost every point of the empty scene is behind its static surface.
  for (int k = 0; k < 2; ++k) {
    r = feed(false);
    CHECK(r->state == NodeState::kCalibrating);
    CHECK(r->range_gate);
    CHECK(r->gated_points * 100 >= r->sweep.points * 98);
    CHECK(g_pipe.foreground_points().size() + r->gated_points == r->sweep.points);
  }
  // A frame not fully seen restarts phase 2 only (the gate stays).
  r = feed(false, 50);
  CHECK(r->state == NodeState::kFault);
  CHECK(g_pipe.range_gate().valid());
  for (int k = 0; k < 4; ++k) CHECK(feed(false)->state == NodeState::kCalibrating);
  r = feed(false);
  REQUIRE(r->calibration != nullptr);
  CHECK(r->calibration->issue == CalibrationIssue::kNone);
  CHECK(r->calibration->sweeps == 5);
  CHECK(g_pipe.has_background());
  r = feed(true);
  CHECK(r->state == NodeState::kMonitor);
  CHECK(r->range_gate);
  CHECK_FALSE(r->objects.empty());

  // CALIBRATE drops both: 5 sweeps for the gate again, then 5 for the band.
  g_pipe.start_calibration();
  CHECK_FALSE(g_pipe.range_gate().valid());
  for (int k = 0; k < 4; ++k) CHECK(feed(false)->range_gate_learned == nullptr);
  CHECK(feed(false)->range_gate_learned != nullptr);
  for (int k = 0; k < 4; ++k) CHECK(feed(false)->state == NodeState::kCalibrating);
  CHECK(feed(false)->calibration != nullptr);
  CHECK(feed(false)->state == NodeState::kMonitor);

  // A fault during phase 1 restarts it.
  g_pipe.start_calibration();
  for (int k = 0; k < 3; ++k) feed(false);
  CHECK(feed(false, 10)->state == NodeState::kFault);
  for (int k = 0; k < 4; ++k) CHECK(feed(false)->range_gate_learned == nullptr);
  CHECK(feed(false)->range_gate_learned != nullptr);
}

TEST_CASE("pipeline gate: the pedestrian during band calibration is refused, and both phases restart") {
  Config c;
  c.background.mode = BackgroundMode::kLearned;
  c.background.frame = 0;
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  REQUIRE(g_pipe.configure(s).is_ok());
  Feeder feed;
  for (int k = 0; k < 5; ++k) feed(false);
  REQUIRE(g_pipe.range_gate().valid());
  for (int k = 0; k < 4; ++k) feed(false);
  const FrameReport* r = feed(true);  // the 5th band sweep holds the pedestrian
  REQUIRE(r->calibration != nullptr);
  // Refused: behind the gate few pixels are lit, so the pedestrian's are also a large share of
  // them (kMoving, "the sweeps disagree") besides a detection (kNotEmpty).
  CHECK((r->calibration->issue == CalibrationIssue::kNotEmpty || r->calibration->issue == CalibrationIssue::kMoving));
  CHECK(r->state == NodeState::kFault);
  CHECK_FALSE(g_pipe.range_gate().valid());  // learned again first
  for (int k = 0; k < 4; ++k) CHECK(feed(false)->range_gate_learned == nullptr);
  CHECK(feed(false)->range_gate_learned != nullptr);
}

TEST_CASE("pipeline gate: golden mode and a given background never gate") {
  configure(BackgroundMode::kGolden, true);
  Feeder feed;
  const FrameReport* r = feed(false);
  CHECK(g_pipe.has_background());  // frame 0 is the golden frame
  for (int k = 0; k < 3; ++k) {
    r = feed(true);
    CHECK_FALSE(r->range_gate);
    CHECK(r->gated_points == 0);
    CHECK(g_pipe.foreground_points().size() == r->sweep.points);
  }
  CHECK_FALSE(g_pipe.range_gate().valid());
}

namespace {

// The built-in detection defaults in learned mode (gate, isolated filter, small-object rule),
// with the small-object rule's span set (0: the paper's area rule alone). Of `frames` frames
// with `target`, counts those that report an object whose centroid lies within 0.5 m of the
// target's, and (in *seen) those in which the target is hit at least 3 times (what the
// simulator labels as seen).
struct Found {
  int found = 0;
  int seen = 0;
};
Found frames_found(const Box& target, std::uint16_t small_size_mm, int frames) {
  Config c;
  c.background.mode = BackgroundMode::kLearned;
  c.background.frame = 0;
  c.detect.small_size_mm = small_size_mm;
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  REQUIRE(g_pipe.configure(s).is_ok());
  Feeder feed;
  for (int k = 0; k < 10; ++k) REQUIRE(feed(nullptr)->state == NodeState::kCalibrating);
  for (int k = 0; k < 10; ++k) REQUIRE(feed(nullptr)->objects.empty());
  const double cx = (target.x0 + target.x1) / 2 * 1000, cy = (target.y0 + target.y1) / 2 * 1000;
  Found n;
  for (int k = 0; k < frames; ++k) {
    const FrameReport* r = feed(&target);
    REQUIRE(r->state == NodeState::kMonitor);
    int hits = 0;
    for (const Point& p : feed.pts)
      hits += std::fabs(p.x_mm - cx) < 100 && std::fabs(p.y_mm - cy) < 300 ? 1 : 0;
    n.seen += hits >= 3 ? 1 : 0;
    for (const Object& o : r->objects)
      if (std::fabs(o.centroid_mm[0] - cx) < 500 && std::fabs(o.centroid_mm[1] - cy) < 500) {
        ++n.found;
        break;
      }
  }
  return n;
}

}  // namespace

TEST_CASE("pipeline gate: a 0.3 m object and a sparse target: found by the small-object rule, lost by area alone") {
  // A 0.3 m box on the CR floor 9 m out: its blob stays under the paper's min area.
  const Box small{-4.15, -3.85, 9.0, 9.3, -1.7, -1.4};
  CHECK(frames_found(small, 0, 20).found == 0);
  const Found s = frames_found(small, 60, 20);
  CHECK(s.seen == 20);
  CHECK(s.found == 20);
  // A pole 2 cm thin at 11 m: at most one firing of each laser (0.2 deg is 38 mm there), its
  // crosses 0.38 m apart in z, too far apart in the XZ image to pass the threshold; in 3D a
  // column of neighbours (clusters.h).
  const Box thin{5.0, 5.02, 11.0, 11.02, -1.7, 0.3};
  CHECK(frames_found(thin, 0, 40).found == 0);
  const Found t = frames_found(thin, 60, 40);
  CHECK(t.seen >= 10);  // (the firings miss it altogether in some sweeps)
  // (Its objects hold 4 returns or more: strong enough for the persistence rule, persistence.h,
  // to let them alarm at once.)
  CHECK(t.found == t.seen);
}

TEST_CASE("pipeline gate: a frame with more CR points than the frame buffer holds is an overload fault") {
  // With the gate on the sweep crops to the CR grown by the guard band and the Pipeline filters
  // the CR's points into its one frame buffer (kMaxFramePoints): one more is counted, reported
  // and never written past the buffer.
  configure(BackgroundMode::kLearned, true);
  std::mt19937 rng{3};
  const std::vector<Point> scene = sweep(rng, nullptr);
  REQUIRE(!scene.empty());
  std::vector<Point> pts(kMaxFramePoints + 1, scene.front());
  const FrameReport* r = g_pipe.on_frame(frame_of(pts, 2000000));
  REQUIRE(r != nullptr);
  CHECK(r->fault == FaultCode::kOverload);
  CHECK(std::string(r->fault_reason) == "frame: more CR points than the frame buffer holds");
  CHECK(r->sweep.points == kMaxFramePoints);
  CHECK(r->sweep.points_dropped == 1);
  CHECK(r->state == NodeState::kFault);
  CHECK(g_pipe.last_points().size() == kMaxFramePoints);
  // Exactly the capacity is a whole frame.
  pts.pop_back();
  r = g_pipe.on_frame(frame_of(pts, 2100000));
  REQUIRE(r != nullptr);
  CHECK(r->fault != FaultCode::kOverload);
  CHECK(r->sweep.points_dropped == 0);
}

// The range gate's learning, the band calibration and the guarded update share one storage
// (pipeline.h, PhaseBuffers): a calibration after monitoring with guarded updates (which wrote
// the shared frame) learns exactly what a fresh Pipeline learns from the same sweeps.
Pipeline g_fresh;

TEST_CASE("pipeline: the calibration phases and the guarded update share storage without leaking into each other",
          "[pipeline][gate]") {
  configure(BackgroundMode::kLearned, true, false, true);
  Feeder before;
  for (int k = 0; k < 10; ++k) REQUIRE(before(false)->state == NodeState::kCalibrating);
  const FrameReport* r = nullptr;
  for (int k = 0; k < 40; ++k) REQUIRE((r = before(false))->state == NodeState::kMonitor);
  REQUIRE(r->background_updates > 0);  // the update frame was written

  g_pipe.start_calibration();
  Feeder again;
  again.rng.seed(99);
  configure(BackgroundMode::kLearned, true, false, true, &g_fresh);
  Feeder fresh;
  fresh.pipe = &g_fresh;
  fresh.rng.seed(99);
  for (int k = 0; k < 10; ++k) {
    REQUIRE(again(false)->state == NodeState::kCalibrating);
    REQUIRE(fresh(false)->state == NodeState::kCalibrating);
  }
  REQUIRE(again(false)->state == NodeState::kMonitor);
  REQUIRE(fresh(false)->state == NodeState::kMonitor);
  const Span<const std::uint16_t> a = g_pipe.range_gate().table(), b = g_fresh.range_gate().table();
  CHECK(std::equal(a.begin(), a.end(), b.begin()));
  CHECK(g_pipe.range_gate().static_cells() == g_fresh.range_gate().static_cells());
  const Background& x = g_pipe.background();
  const Background& y = g_fresh.background();
  const std::size_t n = std::size_t{x.width} * x.height;
  REQUIRE(n == std::size_t{y.width} * y.height);
  CHECK(std::equal(x.smoothed, x.smoothed + n, y.smoothed));
  CHECK(std::equal(x.tolerance_up, x.tolerance_up + n, y.tolerance_up));
  CHECK(std::equal(x.tolerance_down, x.tolerance_down + n, y.tolerance_down));
}

TEST_CASE("pipeline: a model given during the band phase frees the phase buffers for monitoring", "[pipeline][gate]") {
  // The band phase's return counts hold the phase buffers (range_gate.h step 5); a background
  // set from outside ends the calibration, and with it that hold: the guarded update, which
  // needs those buffers, runs on the given model.
  configure(BackgroundMode::kLearned, true, false, true);
  Feeder feed;
  for (int k = 0; k < 7; ++k) REQUIRE(feed(false)->state == NodeState::kCalibrating);  // gate, then 2 band sweeps
  REQUIRE(g_pipe.range_gate_learner().counting_band());
  // An empty background, then empty frames: quiet, so the update runs once its buffers are free.
  const ConstImageView last = g_pipe.last_raw();
  const std::vector<std::uint8_t> empty(std::size_t{last.width} * last.height, 0);
  REQUIRE(g_pipe.set_background_raw(ConstImageView(empty.data(), last.width, last.height, last.width)).is_ok());
  CHECK_FALSE(g_pipe.range_gate_learner().counting_band());
  const std::vector<Point> none;
  const FrameReport* r = nullptr;
  for (int k = 0; k < 40; ++k) REQUIRE((r = g_pipe.on_frame(frame_of(none, feed.t += 100000)))->state == NodeState::kMonitor);
  CHECK(r->background_updates > 0);
}
