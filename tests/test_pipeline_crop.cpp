// With a model the sweep crops to the CR itself (the guard band of the range gate is for
// calibration only: Pipeline::fit_sweep_crop): every report must be what the guard-band frames
// cropped by the pipeline give, and Sweep::set_crop must change the crop from the next block on.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "lxguard/ingest/sweep.h"
#include "tests/support/lidar_test_data.h"

using namespace lxg;

namespace {

Pipeline g_direct, g_reference;  // large: off the stack
Sweep g_sweep;
std::vector<Point> g_buffer(kMaxFramePoints);

Config gate_config(bool full_circle) {
  Config c;  // the defaults: learned mode, range gate, filters
  c.lidar.source_ip = 0;
  if (full_circle) c.fov = {0, 36000};  // frames split mid-packet: points decoded after a frame ends
  c.cr.x = {-4000, 3000};
  c.cr.y = {300, 6000};
  c.background.frame = 1;
  return c;
}

void require_same(const FrameReport& a, const FrameReport& b) {
  REQUIRE(a.frame == b.frame);
  CHECK(a.state == b.state);
  CHECK(a.alarm == b.alarm);
  CHECK(a.fault == b.fault);
  CHECK(a.sweep.points == b.sweep.points);
  CHECK(a.sweep.points_dropped == b.sweep.points_dropped);
  CHECK(a.range_gate == b.range_gate);
  CHECK(a.gated_points == b.gated_points);
  CHECK(a.isolated_points == b.isolated_points);
  CHECK(a.components == b.components);
  REQUIRE(a.objects.size() == b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    CHECK(a.objects[i].points == b.objects[i].points);
    CHECK(std::memcmp(&a.objects[i].bbox_mm, &b.objects[i].bbox_mm, sizeof a.objects[i].bbox_mm) == 0);
  }
  CHECK(a.tracks.size() == b.tracks.size());
}

}  // namespace

TEST_CASE("pipeline crop: monitoring crops in the sweep, with the very reports of the guard-band frames; CALIBRATE widens it again") {
  for (bool full_circle : {true, false}) {
    const std::string path = full_circle ? lxgtest::kVeloview : lxgtest::kGoPcap;
    INFO(path);
    PipelineSettings s;
    REQUIRE(pipeline_settings(gate_config(full_circle), &s).is_ok());
    REQUIRE(s.sweep.crop != s.cr);  // the gate's guard band
    REQUIRE(g_direct.configure(s).is_ok());
    REQUIRE(g_reference.configure(s).is_ok());
    // The reference: the sweep always with the guard band, its frames given to on_frame, which
    // crops them to the CR in the pipeline as before.
    REQUIRE(g_sweep.configure(s.sweep, Span<Point>(g_buffer.data(), g_buffer.size())).is_ok());
    CHECK(g_direct.sweep().config().crop == s.sweep.crop);
    int compared = 0, monitored = 0;
    for (const auto& p : lxgtest::data_payloads(path)) {
      const ByteSpan payload(p.data(), p.size());
      const FrameReport* a = g_direct.on_datagram(PayloadKind::kData, payload);
      const FeedResult f = g_sweep.feed(payload);
      REQUIRE((a != nullptr) == (f.frame != nullptr));
      if (!a) continue;
      const FrameReport direct = *a;  // (the spans stay g_direct's until its next call)
      const FrameReport* b = g_reference.on_frame(*f.frame);
      REQUIRE(b != nullptr);
      require_same(direct, *b);
      ++compared;
      monitored += direct.state == NodeState::kMonitor;
      // After the frame: the CR alone once a model is there, the guard band while calibrating.
      CHECK(g_direct.sweep().config().crop == (g_direct.has_background() ? s.cr : s.sweep.crop));
    }
    CHECK(compared >= (full_circle ? 45 : 12));
    CHECK(monitored >= (full_circle ? 30 : 1));
    CHECK(g_direct.sweep().config().crop == s.cr);
  }
  // CALIBRATE: back to the guard band at once; calibrated again, the CR.
  PipelineSettings s;
  REQUIRE(pipeline_settings(gate_config(true), &s).is_ok());
  REQUIRE(g_direct.configure(s).is_ok());
  int frames = 0, changed = 0;
  bool recalibrated = false;
  for (const auto& p : lxgtest::data_payloads(lxgtest::kVeloview)) {
    const FrameReport* r = g_direct.on_datagram(PayloadKind::kData, ByteSpan(p.data(), p.size()));
    if (!r) continue;
    changed += r->sweep.crop_changed;
    if (++frames == 15) {
      REQUIRE(g_direct.has_background());
      g_direct.start_calibration();
      CHECK(g_direct.sweep().config().crop == s.sweep.crop);
    }
    if (frames > 15 && r->state == NodeState::kMonitor) recalibrated = true;
  }
  CHECK(recalibrated);
  CHECK(changed >= 1);  // a full circle: the frame decoded across each change says so
  CHECK(g_direct.sweep().config().crop == s.cr);
}

TEST_CASE("sweep: set_crop changes the crop from the next block on; the frame it interrupts says so") {
  const auto ps = lxgtest::data_payloads(lxgtest::kVeloview);
  SweepConfig wide;
  wide.fov = FovWindow{27000, 9000};
  wide.crop = CropBox{-6000, 6000, -1000, 9000, -1500, 1500};
  SweepConfig narrow = wide;
  narrow.crop = CropBox{-2000, 3000, 500, 6000, -800, 1000};
  static Sweep a, b;  // large
  static std::vector<Point> buf_a(kMaxFramePoints), buf_b(kMaxFramePoints);
  REQUIRE(a.configure(wide, Span<Point>(buf_a.data(), buf_a.size())).is_ok());
  REQUIRE(b.configure(narrow, Span<Point>(buf_b.data(), buf_b.size())).is_ok());
  bool switched = false, interrupted_seen = false;
  std::size_t after = 0;
  int frame_in_progress = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const ByteSpan payload(ps[i].data(), ps[i].size());
    const FeedResult fa = a.feed(payload), fb = b.feed(payload);
    REQUIRE((fa.frame != nullptr) == (fb.frame != nullptr));
    if (fa.frame) {
      if (!switched) {
        CHECK_FALSE(fa.frame->stats.crop_changed);
      } else if (frame_in_progress-- > 0) {  // the frame collected across the change
        CHECK(fa.frame->stats.crop_changed);
        interrupted_seen = true;
      } else {
        CHECK_FALSE(fa.frame->stats.crop_changed);
        REQUIRE(fa.frame->points.size() == fb.frame->points.size());
        CHECK(std::memcmp(fa.frame->points.data(), fb.frame->points.data(), fa.frame->points.size() * sizeof(Point)) == 0);
        ++after;
      }
    }
    // Mid-frame: a packet inside the window (azimuth 0..90 deg), once the first frames are out.
    if (!switched && i > ps.size() / 3 && ps[i][2] + 256 * ps[i][3] < 4500) {
      a.set_crop(narrow.crop);
      CHECK(a.config().crop == narrow.crop);
      switched = true;
      frame_in_progress = 1;
    }
  }
  CHECK(switched);
  CHECK(interrupted_seen);
  CHECK(after >= 10);
}
