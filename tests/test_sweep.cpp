// sweep: frame assembly on every real capture (frames, rotations, rpm, model, return mode, zero
// rejections), every point against an independent double-precision decode written here, FoV
// windows emitted as soon as the azimuth leaves them, lost packets, the hour wrap, crop + pose,
// buffer overflow, stream changes and hostile input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "lxguard/ingest/sweep.h"
#include "tests/support/lidar_test_data.h"

using namespace lxg;
using Payloads = std::vector<std::vector<std::uint8_t>>;

namespace {

// --- An independent reference decoder (double precision, straight from REFERENCE.md) --------

const double kElevVlp16[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};

struct RefPoint {
  int laser;
  int azimuth_cdeg;
  std::uint32_t distance_mm;
  double x, y, z;
  int reflectivity;
  ReturnKind kind;
  std::uint32_t t_us;
  std::size_t packet;  // index of the payload it came from
};
struct RefFrame {
  std::vector<RefPoint> points;
};

std::uint16_t rd16(const std::vector<std::uint8_t>& b, std::size_t at) { return static_cast<std::uint16_t>(b[at] | b[at + 1] << 8); }

// Frames of the window [start, start + width): points of one rotation (rotations split where the
// point's offset from the window start drops by more than half a turn) inside the window.
std::vector<RefFrame> reference(const Payloads& ps, int start, int width) {
  const double pi = std::acos(-1.0);
  std::vector<RefFrame> frames;
  int prev_d = -1;
  long rotation = -1, frame_rotation = -2;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto& b = ps[i];
    const bool dual = b[1204] == 0x39;
    const std::uint32_t ts = rd16(b, 1200) | static_cast<std::uint32_t>(rd16(b, 1202)) << 16;
    double az[12];
    for (int k = 0; k < 12; ++k) az[k] = rd16(b, k * 100 + 2) % 36000;
    const int stride = dual ? 2 : 1;
    for (int k = 0; k < 12; k += stride) {
      const int nk = k + stride < 12 ? k + stride : k;
      const int pk = k + stride < 12 ? k : k - stride;
      double step = (k + stride < 12 ? az[nk] - az[k] : az[k] - az[pk]);
      if (step < 0) step += 36000;
      for (int ch = 0; ch < 32; ++ch) {
        const std::size_t o = static_cast<std::size_t>(k) * 100 + 4 + 3 * ch;
        struct Rec {
          std::uint16_t raw;
          int refl;
          ReturnKind kind;
        } recs[2];
        int n = 0;
        if (!dual) {
          if (rd16(b, o)) recs[n++] = {rd16(b, o), b[o + 2], b[1204] == 0x38 ? ReturnKind::kLast : ReturnKind::kStrongest};
        } else {
          const std::uint16_t r1 = rd16(b, o), r2 = rd16(b, o + 100);
          const int f1 = b[o + 2], f2 = b[o + 102];
          const bool same = r1 == r2 && f1 == f2;
          if (r1) recs[n++] = {r1, f1, same ? ReturnKind::kLastAndStrongest : ReturnKind::kLast};
          if (r2 && !same) recs[n++] = {r2, f2, (!r1 || f2 > f1) ? ReturnKind::kStrongest : ReturnKind::kSecond};
        }
        if (!n) continue;
        const int seq = (dual ? k : 2 * k) + ch / 16;  // firing sequence in the packet
        const int laser = ch % 16;
        const double in_block_ns = (ch / 16) * 55296.0 + laser * 2304.0;
        const double a = az[k] + step * in_block_ns / 110592.0;
        const int az_int = static_cast<int>(std::floor(a + 0.5)) % 36000;
        const double t = ts + (seq * 55296.0 + laser * 2304.0) / 1000.0;
        const std::uint32_t t_us = static_cast<std::uint32_t>(std::floor(t + 0.5)) % 3600000000u;
        int d = (az_int - start + 36000) % 36000;
        if (prev_d >= 0 && d < prev_d - 18000) ++rotation;
        if (prev_d < 0) rotation = 0;
        prev_d = d;
        if (d >= width) continue;
        if (rotation != frame_rotation) {
          frames.emplace_back();
          frame_rotation = rotation;
        }
        const double w = kElevVlp16[laser] * pi / 180, al = az_int / 100.0 * pi / 180;
        for (int r = 0; r < n; ++r) {
          const double R = 2.0 * recs[r].raw;
          frames.back().points.push_back({laser, az_int, 2u * recs[r].raw, R * std::cos(w) * std::sin(al),
                                          R * std::cos(w) * std::cos(al), R * std::sin(w), recs[r].refl, recs[r].kind,
                                          t_us, i});
        }
      }
    }
  }
  return frames;
}

// --- Running the sweep ------------------------------------------------------------------------

struct GotFrame {
  FrameStats stats;
  std::vector<Point> points;
  std::size_t emitted_at;  // payload index whose feed returned it (payloads.size() = flush)
};
struct Run {
  std::vector<GotFrame> frames;
  std::uint32_t feeds = 0, rejected = 0;
  Vlp16Counters counters;
  SweepCounters events{kSweepEventNames};
  Status model = Status::ok();
  Model id_model = Model::kUnknown;
  std::uint16_t rpm = 0;
  ReturnMode mode = ReturnMode::kStrongest;
};

Run run(const Payloads& ps, const SweepConfig& cfg, std::size_t buffer_points = kMaxFramePoints) {
  static std::vector<Point> buffer;
  buffer.assign(buffer_points, Point{});
  static Sweep sweep;  // large: keep it off the stack
  REQUIRE(sweep.configure(cfg, Span<Point>(buffer.data(), buffer.size())));
  Run r;
  auto take = [&](const Frame* f, std::size_t at) {
    if (!f) return;
    r.frames.push_back({f->stats, std::vector<Point>(f->points.begin(), f->points.end()), at});
    REQUIRE(f->points.size() == f->stats.points);
  };
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const FeedResult fr = sweep.feed(ByteSpan(ps[i].data(), ps[i].size()));
    ++r.feeds;
    if (!fr.status) ++r.rejected;
    take(fr.frame, i);
  }
  take(sweep.flush(), ps.size());
  r.counters = sweep.counters();
  r.events = sweep.events();
  r.model = sweep.model_status();
  r.id_model = sweep.identifier().model();
  r.rpm = sweep.stream_rpm();
  r.mode = sweep.last_mode();
  return r;
}

SweepConfig full_circle() {
  SweepConfig c;
  c.fov = FovWindow::full();
  c.crop = CropBox::everything();
  return c;
}

// Compares sweep frames with reference frames point by point.
void compare(const Run& got, const std::vector<RefFrame>& ref, double tol_mm = 0.51) {
  REQUIRE(got.frames.size() == ref.size());
  double worst = 0;
  std::size_t mismatched = 0;
  for (std::size_t f = 0; f < ref.size(); ++f) {
    const auto& g = got.frames[f].points;
    const auto& e = ref[f].points;
    INFO("frame " << f);
    REQUIRE(g.size() == e.size());
    for (std::size_t i = 0; i < g.size(); ++i) {
      const Point& p = g[i];
      const RefPoint& q = e[i];
      if (p.laser != q.laser || p.azimuth_cdeg != q.azimuth_cdeg || p.distance_mm != q.distance_mm ||
          p.reflectivity != q.reflectivity || p.return_kind != q.kind)
        ++mismatched;
      worst = std::max({worst, std::fabs(p.x_mm - q.x), std::fabs(p.y_mm - q.y), std::fabs(p.z_mm - q.z)});
    }
  }
  INFO("worst coordinate error " << worst << " mm");
  CHECK(mismatched == 0);
  CHECK(worst <= tol_mm);
}

}  // namespace

TEST_CASE("sweep: every real VLP-16 capture: frames, rotations, rpm, model, mode, no rejection") {
  // Expected values worked out from ../shared/data/README.md, not from this code:
  //  - rotations in a capture = packets x packet period / rotation period, where the period is
  //    1327.1 us single / 663.6 us dual and a rotation lasts 60 / rpm s;
  //  - a capture split at every azimuth wrap gives (wraps + 1) frames, the first and last partial.
  //  veloview: 1902 x 1.3271 ms = 2.524 s at 1200 rpm (20 Hz) = 50.5 rotations: 51 wraps, 52 frames,
  //            50 complete in between.
  //  mrpt: 293 x 1.3271 ms = 0.389 s at 600 rpm = 3.9 rotations: 4 wraps, 5 frames, 3 complete.
  //  rust example / rust vlp16: 84 x 1.3271 ms = 0.111 s = 1.1 rotations: 1 wrap, 2 frames, none complete.
  //  nebula (dual): 603 x 0.6636 ms = 0.400 s = 4.0 rotations, starting 0.66 deg past 0: 4 wraps,
  //            5 frames, 3 complete.
  //  vlp16-go: 1000 x 1.3271 ms = 1.327 s = 13.3 rotations: 13 wraps, 14 frames, 12 complete.
  struct Case {
    std::string path;
    std::size_t packets, frames, complete;
    int rpm;
    ReturnMode mode;
  };
  const Case cases[] = {
      {lxgtest::kVeloview, 1902, 52, 50, 1200, ReturnMode::kStrongest},
      {lxgtest::kMrpt, 293, 5, 3, 600, ReturnMode::kStrongest},
      {lxgtest::kRustExample, 84, 2, 0, 600, ReturnMode::kStrongest},
      {lxgtest::kRustVlp16, 84, 2, 0, 600, ReturnMode::kStrongest},
      {lxgtest::kNebula, 603, 5, 3, 600, ReturnMode::kDual},
      {lxgtest::kGoPcap, 1000, 14, 12, 600, ReturnMode::kStrongest},
  };
  for (const auto& c : cases) {
    INFO(c.path);
    const Payloads ps = lxgtest::data_payloads(c.path);
    REQUIRE(ps.size() == c.packets);
    const Run r = run(ps, full_circle());
    CHECK(r.rejected == 0);
    CHECK(r.counters.dropped.total() == 0);
    CHECK(r.counters.data_packets == c.packets);
    CHECK(r.model.is_ok());
    CHECK(r.id_model == Model::kVlp16);
    CHECK(r.mode == c.mode);
    CHECK(std::abs(r.rpm - c.rpm) <= c.rpm / 100);  // within 1 %
    CHECK(r.frames.size() == c.frames);
    std::size_t complete = 0, points = 0;
    for (std::size_t i = 0; i < r.frames.size(); ++i) {
      const FrameStats& s = r.frames[i].stats;
      CHECK(s.index == i);
      CHECK(s.lost_packets == 0);
      CHECK(s.points_dropped == 0);
      CHECK(s.model == Model::kVlp16);
      points += s.points;
      if (s.coverage_pct == 100) {
        ++complete;
        CHECK(std::abs(s.rpm - c.rpm) <= c.rpm / 100);
        CHECK(s.first_azimuth_cdeg == 0);
        CHECK(s.last_azimuth_cdeg == 35999);
      }
    }
    CHECK(complete == c.complete);
    CHECK(r.events[SweepEvent::kFramesDropped] == 0);
    CHECK(r.events[SweepEvent::kDiscontinuities] == 0);
    CHECK(r.events[SweepEvent::kLostPackets] == 0);
    // Every non-zero return is in exactly one frame (no crop): count them straight from the bytes.
    std::size_t returns = 0;
    for (const auto& b : ps) {
      const bool dual = b[1204] == 0x39;
      for (int k = 0; k < 12; k += dual ? 2 : 1)
        for (int ch = 0; ch < 32; ++ch) {
          const std::size_t o = k * 100 + 4 + 3 * ch;
          const bool a = b[o] || b[o + 1];
          if (a) ++returns;
          if (dual && (b[o + 100] || b[o + 101]) && !(b[o] == b[o + 100] && b[o + 1] == b[o + 101] && b[o + 2] == b[o + 102]))
            ++returns;
        }
    }
    CHECK(points == returns);
  }
}

TEST_CASE("sweep: every point of four captures against the double-precision reference") {
  for (const std::string& path : {lxgtest::kRustExample, lxgtest::kRustVlp16, lxgtest::kNebula, lxgtest::kMrpt}) {
    INFO(path);
    const Payloads ps = lxgtest::data_payloads(path);
    REQUIRE(ps.size() > 50);  // the capture is there: an empty one would compare equal
    compare(run(ps, full_circle()), reference(ps, 0, 36000));
  }
}

TEST_CASE("sweep: FoV windows, each frame returned as soon as the azimuth leaves the window") {
  const Payloads ps = lxgtest::data_payloads(lxgtest::kGoPcap);
  for (const FovWindow w : {FovWindow{27000, 9000}, FovWindow{9000, 27000}, FovWindow{35000, 1000}, FovWindow{12345, 12000}}) {
    INFO("window " << w.start_cdeg << ".." << w.end_cdeg);
    SweepConfig cfg = full_circle();
    cfg.fov = w;
    const Run r = run(ps, cfg);
    const auto ref = reference(ps, w.start_cdeg, static_cast<int>(w.width_cdeg()));
    compare(r, ref);
    for (std::size_t f = 0; f < r.frames.size(); ++f) {
      const auto& g = r.frames[f];
      for (const Point& p : g.points) CHECK(w.contains(p.azimuth_cdeg));
      // Returned by the first packet that reaches the end of the window (its last block's end,
      // or a wrap past the window start inside it), never at the end of the rotation; the last
      // frame, cut by the end of the capture, by flush().
      const int width = static_cast<int>(w.width_cdeg());
      auto offset = [&](int az) { return (az % 36000 - w.start_cdeg + 36000) % 36000; };
      const std::size_t front = ref[f].points.front().packet;
      std::size_t j = front;
      for (; j < ps.size(); ++j) {
        const int a0 = offset(rd16(ps[j], 2)), a11 = offset(rd16(ps[j], 1102));
        const int step = (rd16(ps[j], 1102) % 36000 - rd16(ps[j], 1002) % 36000 + 36000) % 36000;
        // The frame's first packet may start before the window and wrap past its start.
        const bool wraps = a11 < a0 || a11 + step >= 36000;
        if (wraps && j != front) break;
        const int end = (a11 + step) % 36000;
        if (end >= width && !(wraps && j == front && end < a0)) break;
      }
      CHECK(g.emitted_at == j);
      CHECK(g.emitted_at >= ref[f].points.back().packet);
      if (f > 0 && f + 1 < r.frames.size()) {
        CHECK(g.stats.coverage_pct == 100);
        CHECK(g.stats.covered_cdeg == w.width_cdeg());
        CHECK(std::abs(g.stats.rpm - 600) <= 6);
        CHECK(g.stats.packets >= w.width_cdeg() / 480);
      }
    }
  }
}

TEST_CASE("sweep: lost packets show in the frame that misses them") {
  const Payloads all = lxgtest::data_payloads(lxgtest::kGoPcap);
  for (std::size_t gap : {1u, 3u, 10u}) {
    INFO("gap " << gap);
    Payloads ps(all.begin(), all.begin() + 200);
    ps.erase(ps.begin() + 120, ps.begin() + 120 + static_cast<std::ptrdiff_t>(gap));
    const Run r = run(ps, full_circle());
    std::uint32_t lost = 0;
    bool short_frame = false;
    for (const auto& f : r.frames) {
      lost += f.stats.lost_packets;
      if (f.stats.lost_packets) {
        CHECK(f.stats.coverage_pct < 100);
        CHECK(f.stats.covered_cdeg <= 36000 - 430 * gap);  // each lost packet hides ~480 cdeg
        short_frame = true;
      }
    }
    CHECK(lost == gap);
    CHECK(short_frame);
    CHECK(r.events[SweepEvent::kLostPackets] == gap);
  }
}

namespace {
// A synthetic single-return stream at 602.8 rpm (40 cdeg per block), timestamps from ts0.
Payloads synthetic_stream(std::size_t n, std::uint32_t ts0, std::uint16_t az0) {
  Payloads ps;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::uint8_t> b(1206, 0);
    for (std::size_t k = 0; k < 12; ++k) {
      const std::uint32_t az = (az0 + (i * 12 + k) * 40) % 36000;
      b[k * 100] = 0xFF, b[k * 100 + 1] = 0xEE;
      b[k * 100 + 2] = static_cast<std::uint8_t>(az), b[k * 100 + 3] = static_cast<std::uint8_t>(az >> 8);
      for (std::size_t ch = 0; ch < 32; ch += 3) b[k * 100 + 4 + 3 * ch] = 200, b[k * 100 + 5 + 3 * ch] = 10;
    }
    const std::uint32_t ts = static_cast<std::uint32_t>((ts0 + static_cast<std::uint64_t>(i) * 1327104 / 1000) % 3600000000u);
    for (int k = 0; k < 4; ++k) b[1200 + k] = static_cast<std::uint8_t>(ts >> (8 * k));
    b[1204] = 0x37, b[1205] = 0x22;
    ps.push_back(b);
  }
  return ps;
}
}  // namespace

TEST_CASE("sweep: the lidar clock's hour wrap and the 0/36000 wrap break nothing") {
  const Payloads ps = synthetic_stream(400, 3600000000u - 150 * 1327, 35000);
  const Run r = run(ps, full_circle());
  CHECK(r.rejected == 0);
  CHECK(r.events[SweepEvent::kDiscontinuities] == 0);
  CHECK(r.events[SweepEvent::kLostPackets] == 0);
  CHECK(std::abs(r.rpm - 603) <= 1);
  REQUIRE(r.frames.size() == 7);  // 400 packets x 480 cdeg from 350 deg: 6 wraps
  bool crossed_hour = false;
  for (std::size_t f = 1; f + 1 < r.frames.size(); ++f) {
    CHECK(r.frames[f].stats.coverage_pct == 100);
    CHECK(std::abs(r.frames[f].stats.rpm - 603) <= 1);
    CHECK(r.frames[f].stats.lost_packets == 0);
    CHECK(r.frames[f].stats.t_us < 3600000000u);
    if (r.frames[f].stats.t_us < r.frames[f - 1].stats.t_us) crossed_hour = true;
  }
  CHECK(crossed_hour);
  compare(r, reference(ps, 0, 36000));
}

TEST_CASE("sweep: a clock step (PPS lock) is a clock jump, not millions of lost packets") {
  Payloads ps = synthetic_stream(300, 1000000, 0);
  const Payloads later = synthetic_stream(300, 2500000000u, 0);
  for (std::size_t i = 150; i < 300; ++i) std::copy(later[i].begin() + 1200, later[i].begin() + 1204, ps[i].begin() + 1200);
  const Run r = run(ps, full_circle());
  CHECK(r.events[SweepEvent::kClockJumps] == 1);
  CHECK(r.events[SweepEvent::kLostPackets] == 0);
  CHECK(r.events[SweepEvent::kDiscontinuities] == 0);
  CHECK(std::abs(r.rpm - 603) <= 1);
  for (const auto& f : r.frames) CHECK(f.stats.lost_packets == 0);
  // A real gap across the step still counts, from the azimuth.
  ps.erase(ps.begin() + 150, ps.begin() + 152);
  CHECK(run(ps, full_circle()).events[SweepEvent::kLostPackets] == 2);
}

TEST_CASE("sweep: CR crop and mounting pose against the reference") {
  const Payloads ps = lxgtest::data_payloads(lxgtest::kGoPcap);
  SweepConfig cfg;  // the paper's FoV 270..90 and CR
  const double rot[3] = {2.5, -1.0, 30.0};
  const std::int32_t tr[3] = {150, -2500, 1200};
  auto pose = make_pose(rot, tr);
  REQUIRE(pose);
  cfg.pose = *pose;
  cfg.crop = CropBox{-8000, 8000, -6000, 4000, -1000, 3000};
  const Run r = run(ps, cfg);
  const double pi = std::acos(-1.0);
  const double a = rot[0] * pi / 180, b = rot[1] * pi / 180, c = rot[2] * pi / 180;
  const double R[3][3] = {{std::cos(c) * std::cos(b), std::cos(c) * std::sin(b) * std::sin(a) - std::sin(c) * std::cos(a),
                           std::cos(c) * std::sin(b) * std::cos(a) + std::sin(c) * std::sin(a)},
                          {std::sin(c) * std::cos(b), std::sin(c) * std::sin(b) * std::sin(a) + std::cos(c) * std::cos(a),
                           std::sin(c) * std::sin(b) * std::cos(a) - std::cos(c) * std::sin(a)},
                          {-std::sin(b), std::cos(b) * std::sin(a), std::cos(b) * std::cos(a)}};
  auto ref = reference(ps, cfg.fov.start_cdeg, static_cast<int>(cfg.fov.width_cdeg()));
  REQUIRE(r.frames.size() == ref.size());
  std::size_t total = 0;
  for (std::size_t f = 0; f < ref.size(); ++f) {
    // Reference: pose in double, then the inclusive box; points within 0.6 mm of a face may go
    // either way (rounding), all others must be decided alike.
    std::vector<RefPoint> inside, maybe;
    for (RefPoint q : ref[f].points) {
      const double x = R[0][0] * q.x + R[0][1] * q.y + R[0][2] * q.z + tr[0];
      const double y = R[1][0] * q.x + R[1][1] * q.y + R[1][2] * q.z + tr[1];
      const double z = R[2][0] * q.x + R[2][1] * q.y + R[2][2] * q.z + tr[2];
      q.x = x, q.y = y, q.z = z;
      auto margin = [](double v, double lo, double hi) { return std::min(v - lo, hi - v); };
      const double m = std::min({margin(x, -8000, 8000), margin(y, -6000, 4000), margin(z, -1000, 3000)});
      if (m > 0.6) inside.push_back(q);
      else if (m > -0.6) maybe.push_back(q);
    }
    const auto& g = r.frames[f].points;
    CHECK(g.size() >= inside.size());
    CHECK(g.size() <= inside.size() + maybe.size());
    total += g.size();
    // Every kept point matches a reference point within 0.52 mm (same return: azimuth, laser,
    // distance), each reference point at most once.
    std::size_t matched = 0;
    std::multimap<std::tuple<int, int, std::uint32_t>, RefPoint> both;
    for (const auto* set : {&inside, &maybe})
      for (const RefPoint& q : *set) both.emplace(std::make_tuple(q.azimuth_cdeg, q.laser, q.distance_mm), q);
    for (const Point& p : g) {
      auto [lo, hi] = both.equal_range(std::make_tuple(int{p.azimuth_cdeg}, int{p.laser}, p.distance_mm));
      for (auto it = lo; it != hi; ++it) {
        const RefPoint& q = it->second;
        if (std::fabs(p.x_mm - q.x) <= 0.52 && std::fabs(p.y_mm - q.y) <= 0.52 && std::fabs(p.z_mm - q.z) <= 0.52) {
          ++matched;
          both.erase(it);
          break;
        }
      }
      CHECK(cfg.crop.contains(p.x_mm, p.y_mm, p.z_mm));
    }
    CHECK(matched == g.size());
  }
  CHECK(total > 10000);
}

TEST_CASE("sweep: the crop (with its raw-distance window) keeps exactly the uncropped points inside the box") {
  // The same stream without a crop, filtered here by the box, must give the very same points:
  // the gate in front of the arithmetic may only skip what the box would drop anyway.
  const Payloads ps = lxgtest::data_payloads(lxgtest::kVeloview);
  const double rot[3] = {0.5, 1.5, -20.0};
  const std::int32_t tr[3] = {-300, 800, 1400};
  for (bool posed : {false, true}) {
    for (CropBox box : {CropBox{}, CropBox{-3000, 3000, -6000, 2000, -1000, 500}, CropBox{-20000, 0, -20000, 20000, -800, 100}}) {
      if (posed) {  // follow the sensor's translation, so the box holds points in both cases
        box.x_min_mm += tr[0], box.x_max_mm += tr[0], box.y_min_mm += tr[1], box.y_max_mm += tr[1];
        box.z_min_mm += tr[2], box.z_max_mm += tr[2];
      }
      SweepConfig open = full_circle();
      open.fov = FovWindow{27000, 9000};
      if (posed) open.pose = *make_pose(rot, tr);
      SweepConfig cropped = open;
      cropped.crop = box;
      const Run all = run(ps, open);
      const Run cut = run(ps, cropped);
      REQUIRE(all.frames.size() == cut.frames.size());
      std::size_t kept = 0;
      for (std::size_t f = 0; f < all.frames.size(); ++f) {
        std::vector<Point> expect;
        for (const Point& p : all.frames[f].points)
          if (box.contains(p.x_mm, p.y_mm, p.z_mm)) expect.push_back(p);
        const auto& got = cut.frames[f].points;
        REQUIRE(got.size() == expect.size());
        for (std::size_t i = 0; i < got.size(); ++i)
          if (std::memcmp(&got[i], &expect[i], sizeof(Point)) != 0) FAIL("frame " << f << " point " << i << " differs");
        CHECK(cut.frames[f].stats.returns <= all.frames[f].stats.returns);
        kept += got.size();
      }
      CHECK(kept > 1000);
    }
  }
}

TEST_CASE("sweep: a full frame buffer drops and counts, never overruns") {
  const Payloads ps = lxgtest::data_payloads(lxgtest::kMrpt);
  const Run r = run(ps, full_circle(), 1000);
  REQUIRE(r.frames.size() == 5);
  for (const auto& f : r.frames) {
    CHECK(f.points.size() == 1000);
    CHECK(f.stats.points == 1000);
    CHECK(f.stats.points_dropped > 0);
    CHECK(f.stats.returns == f.stats.points + f.stats.points_dropped);
  }
}

TEST_CASE("sweep: jumps, reordering, stream changes and refused sensors") {
  const Payloads go = lxgtest::data_payloads(lxgtest::kGoPcap);
  {  // back by 20 packets (~96 deg): a discontinuity; the stream carries on
    Payloads ps(go.begin(), go.begin() + 300);
    ps.insert(ps.end(), go.begin() + 280, go.begin() + 400);
    const Run r = run(ps, full_circle());
    CHECK(r.events[SweepEvent::kDiscontinuities] == 1);
    CHECK(r.rejected == 0);
    std::size_t ended = 0;
    for (const auto& f : r.frames) ended += f.stats.ended_by_discontinuity;
    CHECK(ended == 2);  // the jump and the flush
  }
  {  // two packets swapped: azimuth goes back a little; a discontinuity, nothing lost or crashed
    Payloads ps(go.begin(), go.begin() + 200);
    std::swap(ps[100], ps[101]);
    const Run r = run(ps, full_circle());
    CHECK(r.events[SweepEvent::kDiscontinuities] >= 1);
    CHECK(r.counters.data_packets == 200);
  }
  {  // a VLP-16 stream, then an HDL-32E, then a VLP-16 again
    Payloads ps(go.begin(), go.begin() + 100);
    const Payloads hdl = lxgtest::data_payloads(lxgtest::kHdl32eRust);
    ps.insert(ps.end(), hdl.begin(), hdl.begin() + 50);
    ps.insert(ps.end(), go.begin() + 100, go.begin() + 200);
    const Run r = run(ps, full_circle());
    CHECK(r.events[SweepEvent::kModelChanges] == 2);
    CHECK(r.counters.dropped[Vlp16Drop::kUnsupportedModel] == 50);
    CHECK(r.counters.data_packets == 200);
    CHECK(r.model.is_ok());
  }
  for (const std::string& path : {lxgtest::kHdl32eMrpt, lxgtest::kHdl32eRust, lxgtest::kVlp32c}) {
    INFO(path);
    const Payloads ps = lxgtest::data_payloads(path);
    const Run r = run(ps, full_circle());
    CHECK(r.frames.empty());
    CHECK(r.counters.data_packets == 0);
    CHECK(r.counters.dropped.total() == ps.size());
    // A few VLP-32C packets fail the VLP-16 block checks before the model is even asked.
    CHECK(r.counters.dropped[Vlp16Drop::kUnsupportedModel] + r.counters.dropped[Vlp16Drop::kAzimuthJump] == ps.size());
    CHECK(r.rejected == ps.size() - (path == lxgtest::kVlp32c ? 0 : 1));  // 0x21: the first is held
    if (path == lxgtest::kVlp32c) CHECK(r.counters.dropped[Vlp16Drop::kAzimuthJump] == 5);
    CHECK(r.model.code() == StatusCode::kUnsupported);
    const std::string reason = r.model.reason();
    CHECK(reason.find(path == lxgtest::kVlp32c ? "VLP-32C" : "HDL-32E") != std::string::npos);
  }
}

TEST_CASE("sweep: configuration is validated") {
  Sweep s;
  static Point buf[16];
  SweepConfig c;
  CHECK(s.configure(c, Span<Point>(buf)));
  c.fov = FovWindow{36000, 0};
  CHECK_FALSE(s.configure(c, Span<Point>(buf)));
  c = SweepConfig{};
  c.crop.x_min_mm = 1, c.crop.x_max_mm = 0;
  CHECK_FALSE(s.configure(c, Span<Point>(buf)));
  CHECK_FALSE(s.configure(SweepConfig{}, Span<Point>()));
}

TEST_CASE("sweep: hostile payloads never crash, every payload is counted once") {
  const Payloads go = lxgtest::data_payloads(lxgtest::kGoPcap);
  std::mt19937 rng(2024);
  Payloads ps;
  for (int i = 0; i < 3000; ++i) {
    std::vector<std::uint8_t> b = go[static_cast<std::size_t>(i) % go.size()];
    switch (rng() % 6) {
      case 0: b.resize(rng() % 1300); for (auto& x : b) x = static_cast<std::uint8_t>(rng()); break;
      case 1: b[rng() % 1206] = static_cast<std::uint8_t>(rng()); break;
      case 2: b[(rng() % 12) * 100 + 2 + rng() % 2] = static_cast<std::uint8_t>(rng()); break;  // azimuth
      case 3: b[1200 + rng() % 6] = static_cast<std::uint8_t>(rng()); break;  // time, mode, product
      case 4: b[1205] = (rng() % 2) ? 0x21 : 0x24; break;
      default: break;
    }
    ps.push_back(b);
  }
  for (FovWindow w : {FovWindow::full(), FovWindow{27000, 9000}, FovWindow{100, 50}}) {
    SweepConfig cfg = full_circle();
    cfg.fov = w;
    const Run r = run(ps, cfg, 5000);
    CHECK(r.counters.data_packets + r.counters.dropped.total() == ps.size());
    for (const auto& f : r.frames) {
      CHECK(f.points.size() <= 5000);
      CHECK(f.stats.coverage_pct <= 100);
      for (const Point& p : f.points) {
        if (!w.contains(p.azimuth_cdeg) || p.laser > 15 || p.distance_mm == 0) {
          FAIL("bad point in frame " << f.stats.index);
        }
      }
    }
  }
}

TEST_CASE("sweep: every point is exactly geom's decode of its return, and every return in the box is kept") {
  // The sweep's per-return path (the fast one without a pose, the generic one at window edges
  // and wraps) against the plainest use of the pieces: every return of every packet, geom's
  // spherical_to_mm, the box test. Full circle, so every return belongs to some frame; boxes
  // whose faces cut through the data on every axis (z above all: the fast path folds the z test
  // into its raw-distance window).
  struct Case {
    std::string path;
    CropBox box;
  };
  const Case cases[] = {{lxgtest::kGoPcap, CropBox{-8000, 8000, 300, 6000, -600, 2000}},
                        {lxgtest::kGoPcap, CropBox{-3000, 2500, -4000, 2000, -300, 150}},
                        {lxgtest::kGoPcap, CropBox{-8000, 8000, -8000, 8000, 200, 1500}},
                        {lxgtest::kNebula, CropBox{-8000, 8000, 300, 6000, -600, 2000}},
                        {lxgtest::kNebula, CropBox{-20000, 20000, -20000, 20000, -1200, -100}},
                        {lxgtest::kVeloview, CropBox{}},
                        {lxgtest::kVeloview, CropBox::everything()}};
  for (const Case& c : cases) {
    INFO(c.path << " box x " << c.box.x_min_mm << ".." << c.box.x_max_mm << " z " << c.box.z_min_mm << ".."
                << c.box.z_max_mm);
    const Payloads ps = lxgtest::data_payloads(c.path);
    SweepConfig cfg = full_circle();
    cfg.crop = c.box;
    const Run r = run(ps, cfg);
    std::vector<Point> got;
    for (const auto& f : r.frames) got.insert(got.end(), f.points.begin(), f.points.end());
    const LaserGeometry* geometry = laser_geometry(r.id_model);
    REQUIRE(geometry != nullptr);
    std::vector<Point> expect;
    Vlp16Counters counters;
    for (const auto& payload : ps) {
      DataPacket p;
      REQUIRE(parse_data_packet(ByteSpan(payload.data(), payload.size()), &p, &counters));
      for_each_return(p, [](const BlockInfo&) { return true; }, [&](const Return& ret) {
        Point q;
        spherical_to_mm(*geometry, ret.raw_distance, ret.laser, ret.azimuth_cdeg, &q.x_mm, &q.y_mm, &q.z_mm);
        if (!c.box.contains(q.x_mm, q.y_mm, q.z_mm)) return;
        q.distance_mm = 2u * ret.raw_distance;
        q.azimuth_cdeg = ret.azimuth_cdeg;
        q.laser = ret.laser;
        q.reflectivity = ret.reflectivity;
        q.return_kind = ret.kind;
        expect.push_back(q);
      });
    }
    REQUIRE(got.size() == expect.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const Point& a = got[i];
      const Point& b = expect[i];
      if (a.x_mm != b.x_mm || a.y_mm != b.y_mm || a.z_mm != b.z_mm || a.distance_mm != b.distance_mm ||
          a.azimuth_cdeg != b.azimuth_cdeg || a.laser != b.laser ||
          a.reflectivity != b.reflectivity || a.return_kind != b.return_kind)
        ++differ;
    }
    CHECK(differ == 0);
    CHECK(got.size() > 1000);
  }
}
