// The Pipeline's frame area (pipeline.h, limits.h): a frame that fills the frame buffer is packed
// to what is read after the crop, as it comes (behind a range gate its foreground, without one
// its x, y and z), and must give the very reports of the same frame unpacked; beyond what the
// packed form holds it is a counted overload fault; a model that comes or goes while a packed
// frame is collected makes that frame a fault, never a wrong result; and one Pipeline switching
// between golden and learned mode reuses the area with no trace of the other mode. The capacity
// is made small here (PipelineSettings::frame_points) so that the real captures fill it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "tests/support/lidar_test_data.h"

using namespace lxg;

namespace {

Pipeline g_small, g_reference;  // large: off the stack

Config base_config(BackgroundMode mode, bool gate, const std::string& path = lxgtest::kVeloview) {
  Config c;  // the defaults (learned mode, range gate, filters) unless changed here
  c.lidar.source_ip = 0;
  if (path == lxgtest::kGoPcap) {  // a small room: the CR that holds its scene
    c.cr.x = {-4000, 3000};
    c.cr.y = {300, 6000};
  }
  c.background.mode = mode;
  c.background.range_gate = gate;
  c.background.frame = 1;
  return c;
}

PipelineSettings settings_of(const Config& c, std::uint32_t frame_points) {
  PipelineSettings s;
  REQUIRE(pipeline_settings(c, &s).is_ok());
  s.frame_points = frame_points;
  return s;
}

struct Seen {
  FrameReport report;
  std::vector<Object> objects;
  std::vector<std::uint32_t> ids;
  std::vector<std::uint8_t> raw;
  std::uint32_t foreground = 0;  // CR points the gate let through (0: no gate)
};

Seen seen(const Pipeline& p, const FrameReport& r) {
  Seen s;
  s.report = r;
  s.objects.assign(r.objects.begin(), r.objects.end());
  s.ids.assign(r.object_ids.begin(), r.object_ids.end());
  const ConstImageView raw = p.last_raw();
  for (std::size_t y = 0; y < raw.height; ++y) s.raw.insert(s.raw.end(), raw.row(y), raw.row(y) + raw.width);
  s.foreground = r.range_gate ? r.sweep.points - r.gated_points : 0;
  return s;
}

void require_same(const Seen& a, const Seen& b) {
  REQUIRE(a.report.frame == b.report.frame);
  CHECK(a.report.state == b.report.state);
  CHECK(a.report.fault == b.report.fault);
  CHECK(a.report.alarm == b.report.alarm);
  CHECK(a.report.sweep.points == b.report.sweep.points);
  CHECK(a.report.sweep.points_dropped == b.report.sweep.points_dropped);
  CHECK(a.report.range_gate == b.report.range_gate);
  CHECK(a.report.gated_points == b.report.gated_points);
  CHECK(a.report.isolated_points == b.report.isolated_points);
  CHECK(a.report.components == b.report.components);
  CHECK(a.raw == b.raw);
  REQUIRE(a.objects.size() == b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    CHECK(a.objects[i].points == b.objects[i].points);
    CHECK(a.objects[i].bbox_mm == b.objects[i].bbox_mm);
    CHECK(a.objects[i].centroid_mm == b.objects[i].centroid_mm);
  }
  CHECK(a.ids == b.ids);
  CHECK(a.report.tracks.size() == b.report.tracks.size());
}

// Every report of a capture through `p`, with the model of `calibration` (none: it calibrates
// itself).
std::vector<Seen> run(Pipeline& p, const PipelineSettings& s, const std::string& path,
                      const std::vector<std::uint8_t>& calibration = {}) {
  REQUIRE(p.configure(s).is_ok());
  if (!calibration.empty()) REQUIRE(p.load_calibration(ByteSpan(calibration.data(), calibration.size())).is_ok());
  std::vector<Seen> out;
  for (const auto& d : lxgtest::data_payloads(path)) {
    const FrameReport* r = p.on_datagram(PayloadKind::kData, ByteSpan(d.data(), d.size()));
    if (r) out.push_back(seen(p, *r));
  }
  if (const FrameReport* r = p.flush()) out.push_back(seen(p, *r));
  return out;
}

// The reference's learned model of a capture (with its range gate) as a calibration file.
std::vector<std::uint8_t> learned_model(const Config& c, const std::string& path) {
  const PipelineSettings s = settings_of(c, 0);
  REQUIRE(g_reference.configure(s).is_ok());
  for (const auto& d : lxgtest::data_payloads(path)) {
    g_reference.on_datagram(PayloadKind::kData, ByteSpan(d.data(), d.size()));
    if (g_reference.has_background()) break;
  }
  REQUIRE(g_reference.has_background());
  REQUIRE(g_reference.range_gate().valid());
  CalibrationFileInfo info;
  info.geometry = s.geometry;
  info.mode = BackgroundMode::kLearned;
  info.range_min_sweeps = s.range_gate.min_sweeps;
  info.range_gate_sweeps = static_cast<std::uint16_t>(s.calibration.frames);
  std::vector<std::uint8_t> file(calibration_file_bytes(s.map.width, s.map.height, true));
  const auto n = encode_calibration_file(g_reference.background(), info, MutableByteSpan(file.data(), file.size()),
                                         &g_reference.range_gate());
  REQUIRE(n.is_ok());
  file.resize(*n);
  return file;
}

std::uint32_t max_of(const std::vector<Seen>& v, std::uint32_t Seen::*field) {
  std::uint32_t m = 0;
  for (const Seen& s : v) m = s.*field > m ? s.*field : m;
  return m;
}
std::uint32_t max_cr_points(const std::vector<Seen>& v) {
  std::uint32_t m = 0;
  for (const Seen& s : v) m = s.report.sweep.points > m ? s.report.sweep.points : m;
  return m;
}

constexpr std::uint32_t kBlock = static_cast<std::uint32_t>(Sweep::kMaxBlockReturns);

}  // namespace

TEST_CASE("frame area: frames that fill the buffer, packed as they come, give the very reports of unpacked ones",
          "[pipeline][frame_area]") {
  for (const std::string& path : {lxgtest::kVeloview, lxgtest::kGoPcap}) {
    INFO(path);
    // Without a gate (golden, learned without one): packed to x, y, z, room for the largest frame.
    for (const BackgroundMode mode : {BackgroundMode::kGolden, BackgroundMode::kLearned}) {
      INFO("mode " << (mode == BackgroundMode::kGolden ? "golden" : "learned, no gate"));
      const Config c = base_config(mode, false, path);
      const std::vector<Seen> ref = run(g_reference, settings_of(c, 0), path);
      const std::uint32_t most = max_cr_points(ref);
      const std::uint32_t cap = most / 2 + kBlock + 1;  // its x, y, z fit, its Points do not
      REQUIRE(cap < most);
      const std::vector<Seen> small = run(g_small, settings_of(c, cap), path);
      REQUIRE(small.size() == ref.size());
      int packed = 0;
      for (std::size_t i = 0; i < ref.size(); ++i) {
        require_same(small[i], ref[i]);
        packed += ref[i].report.sweep.points > cap;
      }
      CHECK(packed >= 3);
    }
    // Behind a stored gate: packed to the foreground, room for the largest foreground.
    const Config c = base_config(BackgroundMode::kLearned, true, path);
    const std::vector<std::uint8_t> model = learned_model(c, path);
    const std::vector<Seen> ref = run(g_reference, settings_of(c, 0), path, model);
    const std::uint32_t cap = max_of(ref, &Seen::foreground) + kBlock + 1;
    REQUIRE(cap < max_cr_points(ref));
    const std::vector<Seen> small = run(g_small, settings_of(c, cap), path, model);
    REQUIRE(small.size() == ref.size());
    int packed = 0, gated = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      require_same(small[i], ref[i]);
      packed += ref[i].report.sweep.points > cap;
      gated += ref[i].report.range_gate;
    }
    CHECK(packed >= 3);
    CHECK(gated == static_cast<int>(ref.size()));
    // Calibrating itself: the gate's sweeps fed to the learner as they come (their CR points
    // packed to x, y, z), the band model's behind the new gate (foreground), then monitoring.
    const std::vector<Seen> ref_cal = run(g_reference, settings_of(c, 0), path);
    const std::uint32_t cap_cal = std::max(max_cr_points(ref_cal) / 2, max_of(ref_cal, &Seen::foreground)) + kBlock + 1;
    REQUIRE(cap_cal < max_cr_points(ref_cal));
    const std::vector<Seen> small_cal = run(g_small, settings_of(c, cap_cal), path);
    REQUIRE(small_cal.size() == ref_cal.size());
    int calibrating = 0, monitoring = 0;
    for (std::size_t i = 0; i < ref_cal.size(); ++i) {
      require_same(small_cal[i], ref_cal[i]);
      calibrating += ref_cal[i].report.state == NodeState::kCalibrating && ref_cal[i].report.sweep.points > cap_cal;
      monitoring += ref_cal[i].report.state == NodeState::kMonitor;
    }
    CHECK(calibrating >= 4);  // both phases packed
    CHECK(monitoring >= 1);
    REQUIRE(g_small.has_background());
    CHECK(std::memcmp(g_small.background().smoothed, g_reference.background().smoothed, sizeof g_small.background().smoothed) == 0);
    CHECK(std::memcmp(g_small.range_gate().table().data(), g_reference.range_gate().table().data(),
                      g_small.range_gate().table().size() * sizeof(std::uint16_t)) == 0);
    CHECK(std::memcmp(g_small.range_gate().unsteady().data(), g_reference.range_gate().unsteady().data(),
                      g_small.range_gate().unsteady().size()) == 0);
  }
}

TEST_CASE("frame area: more than the packed form holds is a counted overload fault, never a loss unreported",
          "[pipeline][frame_area]") {
  // Behind a gate: more foreground than the buffer holds (a gate learned at another site, the
  // other capture: nearly every CR point is in front of it or on a ray it never saw).
  {
    const std::string path = lxgtest::kGoPcap;
    const Config c = base_config(BackgroundMode::kLearned, true, path);
    const std::vector<std::uint8_t> model = learned_model(c, lxgtest::kVeloview);
    const std::vector<Seen> ref = run(g_reference, settings_of(c, 0), path, model);
    const std::uint32_t most = max_of(ref, &Seen::foreground);
    const std::uint32_t cap = most / 2 > kBlock + 8 ? most / 2 : kBlock + 8;
    REQUIRE(most > cap);
    const std::vector<Seen> small = run(g_small, settings_of(c, cap), path, model);
    REQUIRE(small.size() == ref.size());
    int overloaded = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const FrameReport& r = small[i].report;
      if (r.sweep.points_dropped > 0) {
        ++overloaded;
        CHECK(r.fault == FaultCode::kOverload);
        CHECK(std::string(r.fault_reason) == "frame: more foreground points than the frame buffer holds");
        CHECK(r.state == NodeState::kFault);
        // Every CR point is counted: packed (gated or kept) or dropped.
        CHECK(r.sweep.points + r.sweep.points_dropped == ref[i].report.sweep.points);
      }
      if (ref[i].foreground > cap) CHECK(r.sweep.points_dropped > 0);  // it cannot have fit
      CHECK((r.state == NodeState::kMonitor) == (r.fault == FaultCode::kNone));
    }
    CHECK(overloaded >= 1);
  }
  // Without a gate: more CR points than their x, y, z fill.
  {
    const std::string path = lxgtest::kVeloview;
    const Config c = base_config(BackgroundMode::kGolden, false);
    const std::vector<Seen> ref = run(g_reference, settings_of(c, 0), path);
    const std::uint32_t most = max_cr_points(ref);
    const std::uint32_t cap = most / 4 > kBlock + 8 ? most / 4 : kBlock + 8;
    const std::vector<Seen> small = run(g_small, settings_of(c, cap), path);
    REQUIRE(small.size() == ref.size());
    int overloaded = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const FrameReport& r = small[i].report;
      if (ref[i].report.sweep.points > 2 * cap) {
        ++overloaded;
        CHECK(r.fault == FaultCode::kOverload);
        CHECK(std::string(r.fault_reason) == "frame: more CR points than the frame buffer holds");
        CHECK(r.sweep.points_dropped > 0);
        CHECK(r.sweep.points + r.sweep.points_dropped == ref[i].report.sweep.points);
        CHECK(r.state != NodeState::kMonitor);
        CHECK(g_small.last_xyz_points().size() <= 2 * cap);
      }
    }
    CHECK(overloaded >= 1);
  }
}

TEST_CASE("frame area: golden and learned mode in one Pipeline reuse the area with no trace of each other",
          "[pipeline][frame_area]") {
  const std::string path = lxgtest::kVeloview;
  const Config golden = base_config(BackgroundMode::kGolden, false);
  const Config learned = base_config(BackgroundMode::kLearned, true);
  const std::vector<std::uint8_t> model = learned_model(learned, path);
  const std::vector<Seen> ref_golden = run(g_reference, settings_of(golden, 0), path);
  const std::vector<Seen> ref_learned = run(g_reference, settings_of(learned, 0), path, model);
  const std::uint32_t cap = max_cr_points(ref_golden) / 2 + kBlock + 1;
  REQUIRE(cap > max_of(ref_learned, &Seen::foreground) + kBlock);
  // One Pipeline, one capacity: golden (x, y, z), learned behind the gate (foreground), golden.
  for (int round = 0; round < 2; ++round) {
    for (const bool gate : {false, true}) {
      INFO("round " << round << (gate ? ", learned" : ", golden"));
      const std::vector<Seen> got = gate ? run(g_small, settings_of(learned, cap), path, model)
                                         : run(g_small, settings_of(golden, cap), path);
      const std::vector<Seen>& ref = gate ? ref_learned : ref_golden;
      REQUIRE(got.size() == ref.size());
      for (std::size_t i = 0; i < ref.size(); ++i) require_same(got[i], ref[i]);
    }
  }
  // A model that comes while a packed frame is collected: that frame is a fault (its x, y, z
  // cannot be gated) and used for nothing; the frames after it are the gate's.
  REQUIRE(g_small.configure(settings_of(golden, cap)).is_ok());
  struct Watch {
    bool in_feed = false;
    bool packed_mid_frame = false;
  } watch;
  g_small.set_cr_points_observer([](void* w, Span<const Point>, bool) {
    auto& v = *static_cast<Watch*>(w);
    if (v.in_feed) v.packed_mid_frame = true;  // called from inside the sweep: a packing
  }, &watch);
  bool switched = false, faulted = false;
  int after = 0;
  for (const auto& d : lxgtest::data_payloads(path)) {
    watch.in_feed = true;
    const FrameReport* r = g_small.on_datagram(PayloadKind::kData, ByteSpan(d.data(), d.size()));
    watch.in_feed = false;
    if (r != nullptr && switched && !faulted) {
      CHECK(r->fault == FaultCode::kInternal);
      CHECK(std::string(r->fault_reason) == "frame: packed for the model it was collected under, which changed");
      CHECK(r->state == NodeState::kFault);
      CHECK(r->objects.empty());
      faulted = true;
    } else if (r != nullptr && faulted) {
      CHECK(r->fault != FaultCode::kInternal);
      CHECK(r->range_gate);
      ++after;
    }
    if (r != nullptr) watch.packed_mid_frame = false;
    if (!switched && watch.packed_mid_frame && g_small.has_background()) {
      REQUIRE(g_small.load_calibration(ByteSpan(model.data(), model.size())).is_ok());
      switched = true;
    }
  }
  g_small.set_cr_points_observer(nullptr, nullptr);
  CHECK(faulted);
  CHECK(after >= 5);
}
