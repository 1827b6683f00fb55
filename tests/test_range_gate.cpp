// The per-ray range gate (range_gate.h): learning from hand-made sweeps (the supported-by-N
// rule against one spurious near return, widening over neighbouring bins, empty cells, the
// 0/360 deg wrap, every laser), the decision at the margin's edges, capacity, and the learned
// table against a naive reference on random sweeps.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "lxguard/scene/range_gate.h"
#include "tests/support/ray_point.h"

using namespace lxg;

namespace {

OwnedRangeGateLearner g_learner;
RangeGate g_gate;

Point ray(std::uint8_t laser, std::uint16_t azimuth_cdeg, std::uint32_t distance_mm) {
  return lxgtest::ray_point(laser, azimuth_cdeg, distance_mm);
}

using Sweep = std::vector<Point>;

// Learns the gate from the sweeps with these params; returns the static range (mm) per point
// asked for afterwards through static_mm().
void learn(const std::vector<Sweep>& sweeps, RangeGateParams params = {}) {
  REQUIRE(g_learner.begin(params, static_cast<std::uint16_t>(sweeps.size())).is_ok());
  std::uint32_t frame = 10;
  for (const Sweep& s : sweeps) REQUIRE(g_learner.add_sweep(Span<const Point>(s.data(), s.size()), frame++).is_ok());
  REQUIRE(g_learner.complete());
  REQUIRE(g_learner.finish(&g_gate).is_ok());
  REQUIRE(g_gate.valid());
}

std::uint32_t static_mm(std::uint8_t laser, std::uint16_t azimuth_cdeg) {
  const std::int32_t c = range_gate_cell(ray(laser, azimuth_cdeg, 0));
  REQUIRE(c >= 0);
  return std::uint32_t{g_gate.table()[static_cast<std::size_t>(c)]} * kRangeGateUnitMm;
}

bool fg(std::uint8_t laser, std::uint16_t azimuth_cdeg, std::uint32_t distance_mm) {
  return g_gate.foreground(ray(laser, azimuth_cdeg, distance_mm));
}

}  // namespace

TEST_CASE("range gate: cells are laser x 0.2 deg bins; points without a cell") {
  CHECK(kRangeGateCells == 16 * 1800);
  CHECK(range_gate_cell(ray(0, 0, 1)) == 0);
  CHECK(range_gate_cell(ray(0, 19, 1)) == 0);
  CHECK(range_gate_cell(ray(0, 20, 1)) == 1);
  CHECK(range_gate_cell(ray(0, 35999, 1)) == 1799);
  CHECK(range_gate_cell(ray(1, 0, 1)) == 1800);
  CHECK(range_gate_cell(ray(15, 35999, 1)) == 28799);
  CHECK(range_gate_cell(ray(16, 0, 1)) == -1);
  CHECK(range_gate_cell(ray(3, 36000, 1)) == -1);
  CHECK(range_gate_units(0) == 0);
  CHECK(range_gate_units(3) == 1);
  CHECK(range_gate_units(200000) == 65535);
}

TEST_CASE("range gate: a static range needs min_sweeps sweeps; one spurious near return is not one") {
  // A wall at 10 m on laser 5 around 45 deg in all 5 sweeps; in sweep 2 a raindrop at 2 m in
  // front of it, on the same ray.
  std::vector<Sweep> sweeps(5);
  for (int k = 0; k < 5; ++k) {
    sweeps[k].push_back(ray(5, 4500, static_cast<std::uint32_t>(10000 + 10 * k)));
    if (k == 2) sweeps[k].push_back(ray(5, 4505, 2000));
  }
  learn(sweeps);
  CHECK(static_mm(5, 4500) == 10000);  // the nearest supported range, not the raindrop's
  CHECK(fg(5, 4500, 2000));            // a target at the raindrop's place is seen
  CHECK(fg(5, 4500, 9799));
  CHECK_FALSE(fg(5, 4500, 9800));      // 10 m - 200 mm: background from here on
  CHECK_FALSE(fg(5, 4500, 10030));
  CHECK_FALSE(fg(5, 4500, 30000));     // (behind the wall: background too)

  // Two raindrops on the same ray, at 2.0 m and 2.15 m in two sweeps: they support each other
  // (within the margin) and make the cell static at 2 m (the dangerous direction): that is
  // what min_sweeps = 3 is for.
  sweeps[3].push_back(ray(5, 4510, 2150));
  learn(sweeps);
  CHECK(static_mm(5, 4500) == 2000);
  RangeGateParams three;
  three.min_sweeps = 3;
  learn(sweeps, three);
  CHECK(static_mm(5, 4500) == 10000);
  // Two raindrops far apart in range support nothing.
  sweeps[3].back().distance_mm = 3000;
  learn(sweeps);
  CHECK(static_mm(5, 4500) == 10000);
}

TEST_CASE("range gate: a surface seen in alternate bins from sweep to sweep is static in all of them") {
  // Firings every 0.4 deg that shift by 0.2 deg between sweeps (1200 rpm): each bin is hit in
  // every other sweep only, so only the widening over neighbouring bins gives it support.
  std::vector<Sweep> sweeps(4);
  for (int k = 0; k < 4; ++k)
    for (int a = (k % 2) * 20; a < 2000; a += 40) sweeps[k].push_back(ray(9, static_cast<std::uint16_t>(a + 5), 7000));
  learn(sweeps);
  for (std::uint16_t a = 0; a < 2000; a += 20) {
    INFO(a);
    CHECK(static_mm(9, a) == 7000);
  }
  CHECK(static_mm(9, 2000) == 7000);   // next to the last bin hit (odd sweeps only: 2 of 4)
  CHECK(static_mm(9, 2020) == 0);      // two bins away: nothing
  CHECK(static_mm(9, 35980) == 7000);  // next to bin 0, across the wrap (even sweeps)
  CHECK(static_mm(8, 1000) == 0);     // another laser: nothing

  // Widening takes the nearest: a pole at 4 m in bin 50 makes bins 49..51 static at 4 m, the
  // wall behind it stays at 7 m two bins away.
  for (Sweep& s : sweeps) s.push_back(ray(9, 1005, 4000));
  learn(sweeps);
  CHECK(static_mm(9, 980) == 4000);
  CHECK(static_mm(9, 1000) == 4000);
  CHECK(static_mm(9, 1020) == 4000);
  CHECK(static_mm(9, 960) == 7000);
  CHECK(static_mm(9, 1040) == 7000);
}

TEST_CASE("range gate: a weak cell of a steady surface takes its range; a cell with no return never") {
  // A dark wall at 4.5 m on laser 12, 10 bins wide (bins 900..909), returns in every sweep
  // except in bin 905, which returns in sweep 0 only (as the real vlp16-go wall did): too weak
  // to be static by itself.
  std::vector<Sweep> sweeps(5);
  for (int k = 0; k < 5; ++k)
    for (int b = 900; b < 910; ++b) {
      if (b >= 904 && b <= 906 && k > 0) continue;  // (904 and 906 too: else widening fills 905)
      sweeps[k].push_back(ray(12, static_cast<std::uint16_t>(b * 20 + 5), static_cast<std::uint32_t>(4500 + 4 * k)));
    }
  learn(sweeps);
  // Bins 903 and 907 are supported (widened from 902/904 and 906/908... in all sweeps).
  CHECK(static_mm(12, 903 * 20) == 4500);
  CHECK(static_mm(12, 907 * 20) == 4500);
  // 904..906 saw the wall in sweep 0 only: weak, and within the margin of the steady
  // neighbours: static (the farther of the two values, both 4500 here).
  CHECK(static_mm(12, 905 * 20) == 4500);
  CHECK(g_learner.report().filled_cells >= 1);
  CHECK_FALSE(fg(12, 905 * 20 + 7, 4480));  // the wall's own later returns are background
  CHECK(fg(12, 905 * 20 + 7, 4000));        // a target 0.5 m in front of it is not

  // Next to a thin pole against the sky: bins without any return stay open, so a pedestrian
  // walking behind the pole's edge is not hidden by the pole's range.
  std::vector<Sweep> pole(5);
  for (Sweep& sw : pole) sw.push_back(ray(3, 20005, 6500));  // bin 1000 only
  learn(pole);
  CHECK(static_mm(3, 19980) == 6500);  // 999..1001 by widening
  CHECK(static_mm(3, 20040) == 0);     // 1002: no return ever: never filled
  CHECK(static_mm(3, 19960) == 0);
  CHECK(fg(3, 20045, 12000));          // a pedestrian at 12 m just past the pole's edge

  // A weak value that disagrees with the steady neighbours (a raindrop at 2 m in one sweep
  // where the wall gave nothing) does not fill the cell: the margin decides.
  std::vector<Sweep> rain = sweeps;
  for (Sweep& sw : rain)
    sw.erase(std::remove_if(sw.begin(), sw.end(), [](const Point& q) { return q.azimuth_cdeg / 20 >= 904 && q.azimuth_cdeg / 20 <= 906; }),
             sw.end());
  rain[2].push_back(ray(12, 905 * 20 + 5, 2000));
  learn(rain);
  CHECK(static_mm(12, 905 * 20) == 0);
  CHECK(fg(12, 905 * 20, 4400));
}

TEST_CASE("range gate: deep points and their partition") {
  std::vector<Sweep> sweeps(3);
  for (Sweep& sw : sweeps) sw.push_back(ray(4, 9000, 8000));
  learn(sweeps);
  CHECK(g_gate.deep(ray(4, 9000, 7500), 500));
  CHECK_FALSE(g_gate.deep(ray(4, 9000, 7501), 500));
  CHECK(g_gate.deep(ray(5, 9000, 7999), 500));  // no static range: deep
  CHECK(g_gate.deep(ray(4, 9000, 0), 0));
  CHECK(g_gate.deep(ray(4, 9000, 8000), 0));
  CHECK_FALSE(g_gate.deep(ray(4, 9000, 8001), 0));
  std::vector<Point> pts = {ray(4, 9000, 7700), ray(4, 9000, 3000), ray(4, 9000, 7600), ray(6, 9000, 7900),
                            ray(4, 9000, 7400)};
  const std::size_t n = g_gate.partition_deep(pts.data(), pts.size(), 500);
  REQUIRE(n == 3);
  std::vector<std::uint32_t> front, back;
  for (std::size_t i = 0; i < pts.size(); ++i) (i < n ? front : back).push_back(pts[i].distance_mm * 10 + pts[i].laser);
  std::sort(front.begin(), front.end());
  std::sort(back.begin(), back.end());
  CHECK(front == std::vector<std::uint32_t>{30004, 74004, 79006});
  CHECK(back == std::vector<std::uint32_t>{76004, 77004});
  RangeGate none;  // an invalid gate: every point is deep
  CHECK(none.partition_deep(pts.data(), pts.size(), 500) == pts.size());
}

TEST_CASE("range gate: cells that never saw a return let everything through") {
  std::vector<Sweep> sweeps(3);
  for (Sweep& s : sweeps) s.push_back(ray(0, 18000, 5000));
  learn(sweeps);
  CHECK(g_gate.static_cells() == 3);  // bins 899..901 of laser 0
  CHECK(g_learner.report().seen_cells == 1);
  CHECK(g_learner.report().static_cells == 3);
  CHECK(g_learner.report().nearest_static_mm == 5000);
  CHECK(fg(0, 17000, 2));  // the nearest distance the decoder gives (2 mm units, raw >= 1)
  CHECK(fg(0, 17000, 131070));
  CHECK(fg(1, 18000, 5000));
  CHECK_FALSE(fg(0, 18000, 5000));
  // A point with no cell (laser 16, an azimuth off the turn) is foreground.
  CHECK(g_gate.foreground(ray(16, 18000, 5000)));
  CHECK(g_gate.foreground(ray(0, 36000, 5000)));
  // An invalid gate passes every point.
  RangeGate none;
  CHECK(none.foreground(ray(0, 18000, 5000)));
}

TEST_CASE("range gate: the margin's edges, a zero margin, a static range inside the margin") {
  std::vector<Sweep> sweeps(2, Sweep{ray(7, 100, 3000)});
  RangeGateParams p;
  p.margin_mm = 0;
  learn(sweeps, p);
  CHECK(fg(7, 100, 2999));
  CHECK_FALSE(fg(7, 100, 3000));
  p.margin_mm = 200;
  learn(sweeps, p);
  CHECK(g_gate.margin_mm() == 200);
  CHECK(fg(7, 100, 2799));
  CHECK_FALSE(fg(7, 100, 2800));
  // Odd distances round down to the 2 mm unit.
  sweeps.assign(2, Sweep{ray(7, 100, 3001)});
  learn(sweeps, p);
  CHECK(static_mm(7, 100) == 3000);
  // A static range closer than the margin gates every point of the cell.
  sweeps.assign(2, Sweep{ray(7, 100, 150)});
  learn(sweeps, p);
  CHECK_FALSE(fg(7, 100, 0));
  CHECK_FALSE(fg(7, 100, 100));
  // Support is within the margin: 3.0 m and 3.25 m do not support each other at 200 mm.
  sweeps = {Sweep{ray(7, 100, 3000)}, Sweep{ray(7, 100, 3250)}};
  learn(sweeps, p);
  CHECK(static_mm(7, 100) == 0);
  sweeps = {Sweep{ray(7, 100, 3000)}, Sweep{ray(7, 100, 3200)}};
  learn(sweeps, p);
  CHECK(static_mm(7, 100) == 3000);
}

TEST_CASE("range gate: every laser, and the neighbours across 0/360 deg") {
  std::vector<Sweep> sweeps(2);
  for (Sweep& s : sweeps)
    for (std::uint8_t l = 0; l < 16; ++l) {
      s.push_back(ray(l, 35995, 1000u + 100u * l));  // last bin of the turn
      s.push_back(ray(l, 9000, 20000u + l));
    }
  learn(sweeps);
  for (std::uint8_t l = 0; l < 16; ++l) {
    INFO(int(l));
    CHECK(static_mm(l, 35990) == 1000u + 100u * l);
    CHECK(static_mm(l, 0) == 1000u + 100u * l);      // the next bin, across the wrap
    CHECK(static_mm(l, 35970) == 1000u + 100u * l);  // the previous one
    CHECK(static_mm(l, 20) == 0);
    CHECK(static_mm(l, 9000) == (20000u + l) / 2 * 2);
  }
  CHECK(g_gate.static_cells() == 16 * 6);
}

TEST_CASE("range gate: capacity and misuse") {
  RangeGateParams p;
  CHECK(g_learner.begin(p, 0).code() == StatusCode::kInvalidArgument);
  CHECK(g_learner.begin(p, kMaxCalibrationFrames + 1).code() == StatusCode::kInvalidArgument);
  p.min_sweeps = 3;
  CHECK(g_learner.begin(p, 2).reason() ==
        std::string("background.range_min_sweeps: must be at most background.calibration_frames"));
  p.min_sweeps = 0;
  CHECK(g_learner.begin(p, 2).reason() == std::string("background.range_min_sweeps: must be 1..16"));
  p = RangeGateParams{};
  p.margin_mm = kMaxRangeMarginMm + 1;
  CHECK(g_learner.begin(p, 2).reason() == std::string("background.range_margin_mm: must be 0..5000"));
  CHECK_FALSE(g_learner.started());
  CHECK(g_learner.add_sweep({}, 0).code() == StatusCode::kFailedPrecondition);

  // The most sweeps, each with many returns in the same cell: the nearest of each counts.
  std::vector<Sweep> sweeps(kMaxCalibrationFrames);
  for (std::size_t k = 0; k < sweeps.size(); ++k)
    for (int i = 0; i < 50; ++i) sweeps[k].push_back(ray(2, 500, static_cast<std::uint32_t>(9000 + 100 * i + k)));
  learn(sweeps);
  CHECK(static_mm(2, 500) == 9000);
  CHECK(g_learner.report().sweeps == kMaxCalibrationFrames);
  CHECK(g_learner.report().sweep[3].points == 50);
  CHECK(g_learner.report().sweep[3].cells == 1);
  CHECK(g_learner.report().sweep[3].frame == 13);
  CHECK(g_learner.add_sweep({}, 0).code() == StatusCode::kFailedPrecondition);  // already complete
  REQUIRE(g_learner.begin(RangeGateParams{}, 2).is_ok());
  CHECK(g_learner.finish(&g_gate).code() == StatusCode::kFailedPrecondition);  // not complete
  // The table's size is checked when it is set from outside.
  std::vector<std::uint16_t> short_table(kRangeGateCells - 1);
  CHECK(g_gate.set(Span<const std::uint16_t>(short_table.data(), short_table.size()), 200).code() ==
        StatusCode::kInvalidArgument);
  CHECK_FALSE(g_gate.valid());
}

TEST_CASE("range gate: filter keeps the foreground points in order") {
  std::vector<Sweep> sweeps(2, Sweep{ray(4, 1000, 8000), ray(4, 2000, 8000)});
  learn(sweeps);
  const std::vector<Point> in = {ray(4, 1000, 8000), ray(4, 1000, 5000), ray(4, 2000, 7900),
                                 ray(4, 3000, 8000), ray(4, 2000, 100),  ray(4, 1000, 7801)};
  std::vector<Point> out(in.size());
  const std::size_t n = g_gate.filter(Span<const Point>(in.data(), in.size()), out.data());
  REQUIRE(n == 3);
  CHECK(out[0].distance_mm == 5000);
  CHECK(out[1].azimuth_cdeg == 3000);
  CHECK(out[2].distance_mm == 100);
  RangeGate none;
  CHECK(none.filter(Span<const Point>(in.data(), in.size()), out.data()) == in.size());
}

TEST_CASE("range gate: learned table equals a naive reference on random sweeps") {
  std::mt19937 rng(42);
  std::size_t total_filled = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 2 + trial * 3;
    RangeGateParams p;
    p.min_sweeps = static_cast<std::uint8_t>(1 + trial % 3);
    p.margin_mm = static_cast<std::uint16_t>(50 + 150 * trial);
    std::vector<Sweep> sweeps(static_cast<std::size_t>(n));
    for (Sweep& s : sweeps)
      for (int i = 0; i < (trial % 3 == 0 ? 3000 : 600); ++i) {
        const auto l = static_cast<std::uint8_t>(rng() % 16);
        const auto a = static_cast<std::uint16_t>(rng() % 400 < 200 ? rng() % 400 : 35600 + rng() % 400);
        s.push_back(ray(l, a, 1000 + rng() % 3000));
      }
    learn(sweeps, p);
    // Reference: per sweep, per (laser, bin) nearest in 2 mm units; per sweep the nearest over
    // bin-1..bin+1; the smallest value with at least min_sweeps values in [v, v + margin].
    std::vector<std::map<std::pair<int, int>, std::uint32_t>> nearest(sweeps.size());
    for (std::size_t k = 0; k < sweeps.size(); ++k)
      for (const Point& q : sweeps[k]) {
        const auto key = std::make_pair(int(q.laser), int(q.azimuth_cdeg / 20));
        const std::uint32_t u = q.distance_mm / 2;
        auto it = nearest[k].find(key);
        if (it == nearest[k].end() || u < it->second) nearest[k][key] = u;
      }
    std::size_t mismatches = 0, statics = 0, filled = 0;
    std::vector<std::uint32_t> want(16 * 1800, 0);
    std::vector<std::vector<std::uint32_t>> own(16 * 1800);  // widened values, in sweep order
    for (int l = 0; l < 16; ++l)
      for (int b = 0; b < 1800; ++b) {
        std::vector<std::uint32_t> v;
        for (const auto& m : nearest) {
          std::uint32_t best = 0;
          for (int d = -1; d <= 1; ++d) {
            auto it = m.find({l, (b + d + 1800) % 1800});
            if (it != m.end() && (best == 0 || it->second < best)) best = it->second;
          }
          if (best) v.push_back(best);
        }
        own[static_cast<std::size_t>(l * 1800 + b)] = v;
        std::sort(v.begin(), v.end());
        std::uint32_t w = 0;
        for (std::size_t i = 0; i < v.size() && !w; ++i) {
          std::size_t c = 0;
          for (std::size_t j = i; j < v.size(); ++j) c += v[j] <= v[i] + p.margin_mm / 2;
          if (c >= p.min_sweeps) w = v[i];
        }
        want[static_cast<std::size_t>(l * 1800 + b)] = w;
        statics += w != 0;
      }
    // Weak cells: no static range, but a value of the cell's own within the margin of a
    // supported cell of the same laser within 2 bins; the first such pair, the farther value.
    std::vector<std::uint32_t> table = want;
    for (int l = 0; l < 16; ++l)
      for (int b = 0; b < 1800; ++b) {
        const std::size_t c = static_cast<std::size_t>(l * 1800 + b);
        if (want[c] != 0) continue;
        std::uint32_t f = 0;
        for (std::size_t k = 0; k < own[c].size() && !f; ++k)
          for (int d = -2; d <= 2 && !f; ++d) {
            const std::uint32_t u = want[static_cast<std::size_t>(l * 1800 + (b + d + 1800) % 1800)];
            const std::uint32_t v = own[c][k];
            if (u != 0 && (v > u ? v - u : u - v) <= p.margin_mm / 2u) f = std::max(u, v);
          }
        table[c] = f;
        filled += f != 0;
      }
    for (std::size_t c = 0; c < table.size(); ++c) mismatches += g_gate.table()[c] != table[c];
    total_filled += filled;
    CHECK(g_learner.report().filled_cells == filled);
    INFO("trial " << trial);
    CHECK(mismatches == 0);
    CHECK(statics > (trial % 3 == 0 ? 300u : 30u));  // (of the 16 x 42 cells near 0 deg)
    CHECK(g_gate.static_cells() == statics + filled);
  }
  CHECK(total_filled > 0);  // the weak-cell rule was exercised
}

TEST_CASE("range gate: a ray that returned on only some calibration sweeps is no evidence when it returns again") {
  // 5 gate sweeps, then 5 band sweeps. Laser 3 at 160.8 deg: a dark wall at 7.6 m seen in 2 of
  // the 10 (once in each phase), as on the real vlp16-go capture; laser 5 at 100 deg: a wall at
  // 6 m in every sweep; laser 7 at 50 deg: nothing ever.
  std::vector<Sweep> gate_sweeps(5), band_sweeps(5);
  for (auto* phase : {&gate_sweeps, &band_sweeps})
    for (Sweep& s : *phase) s.push_back(ray(5, 10000, 6000));
  gate_sweeps[3].push_back(ray(3, 16080, 7600));
  band_sweeps[1].push_back(ray(3, 16090, 7610));
  learn(gate_sweeps);
  REQUIRE(g_learner.counting_band());
  for (const Sweep& s : band_sweeps) g_learner.add_band_sweep(Span<const Point>(s.data(), s.size()));
  REQUIRE(g_learner.finish_unsteady(&g_gate).is_ok());
  CHECK_FALSE(g_learner.counting_band());
  CHECK(g_learner.report().counted_sweeps == 10);
  // The dark wall's cell and its widened neighbours; the steady wall is not unsteady.
  CHECK(g_gate.unsteady_cells() >= 3);
  CHECK(g_gate.unsteady_cells() <= 4);
  CHECK(g_learner.report().unsteady_cells == g_gate.unsteady_cells());
  const std::uint32_t depth = 500;
  // The dark wall again: foreground (no static range), but no evidence; nor just in front of it.
  CHECK(fg(3, 16080, 7600));
  CHECK_FALSE(g_gate.deep(ray(3, 16080, 7600), depth));
  CHECK_FALSE(g_gate.deep(ray(3, 16080, 7000), depth));
  // A target clearly in front of it is evidence.
  CHECK(g_gate.deep(ray(3, 16080, 5500), depth));
  // The steady wall's rule is the static range's, as before; a ray that never returned takes all.
  CHECK(g_gate.deep(ray(5, 10000, 5400), depth));
  CHECK_FALSE(g_gate.deep(ray(5, 10000, 5700), depth));
  CHECK(g_gate.deep(ray(7, 5000, 20000), depth));
  // A restarted band phase forgets its sweeps' counts (the gate's stay): 1 of 5 + 5 sweeps.
  learn(gate_sweeps);
  g_learner.add_band_sweep(Span<const Point>(band_sweeps[1].data(), band_sweeps[1].size()));
  g_learner.restart_band();
  for (const Sweep& s : {band_sweeps[0], band_sweeps[2]}) g_learner.add_band_sweep(Span<const Point>(s.data(), s.size()));
  REQUIRE(g_learner.finish_unsteady(&g_gate).is_ok());
  CHECK(g_learner.report().counted_sweeps == 7);
  CHECK_FALSE(g_gate.deep(ray(3, 16080, 7600), depth));  // still 1 of 7
  // Without the band phase there is nothing to finish.
  CHECK(g_learner.finish_unsteady(&g_gate).code() == StatusCode::kFailedPrecondition);
}

TEST_CASE("range gate: a small tilt of the mast: the cut gives way by the range change toward the nearer neighbour in elevation") {
  // Laser 4 (-11 deg) on the ballast behind a rail's foot at 8.55 m; laser 2 (-13 deg) below it
  // on the ballast's side at 7.3 m. A tilt of kRangeGateTiltCdeg turns laser 4 that fraction of
  // the 2 deg toward laser 2: its cut comes nearer by (8550 - 7300) * tilt / 200.
  std::vector<std::uint16_t> table(kRangeGateCells, 0);
  const std::size_t bin = 2000 / kRangeGateBinCdeg;  // inside any build's window from bin 0
  auto at = [&](std::size_t laser, std::size_t b) -> std::uint16_t& { return table[laser * kRangeGateBins + b]; };
  at(4, bin) = 8550 / kRangeGateUnitMm;
  at(2, bin) = 7300 / kRangeGateUnitMm;
  at(6, bin) = 9600 / kRangeGateUnitMm;  // above: farther (no effect)
  // Another bin: laser 4 with no nearer neighbour keeps the plain margin.
  at(4, bin + 10) = 8550 / kRangeGateUnitMm;
  at(2, bin + 10) = 9000 / kRangeGateUnitMm;
  // A far, grazing ray whose lower neighbour is 12 m nearer: the tolerance stops at its cap.
  at(4, bin + 20) = 30000 / kRangeGateUnitMm;
  at(2, bin + 20) = 18000 / kRangeGateUnitMm;
  // Laser 14 (-1 deg) and laser 1 (+1 deg) are neighbours across the horizon.
  at(1, bin) = 20000 / kRangeGateUnitMm;
  at(14, bin) = 16000 / kRangeGateUnitMm;
  REQUIRE(g_gate.set(Span<const std::uint16_t>(table.data(), table.size()), 200).is_ok());
  const std::uint16_t az = 2000;
  const std::uint32_t tol = (8550 - 7300) * kRangeGateTiltCdeg / 200;
  CHECK(tol > 100);
  // Distances are even (the sensor's 2 mm unit): the last even one before the cut passes.
  const std::uint32_t cut = 8550 - 200 - tol;
  CHECK(fg(4, az, (cut - 1) & ~1u));
  CHECK_FALSE(fg(4, az, (cut + 1) & ~1u));
  CHECK(fg(4, az + 200, 8349));  // no nearer neighbour: static - margin
  CHECK_FALSE(fg(4, az + 200, 8350));
  CHECK(fg(4, az + 400, 30000 - 200 - kRangeGateMaxTiltToleranceMm - 1));
  CHECK_FALSE(fg(4, az + 400, 30000 - 200 - kRangeGateMaxTiltToleranceMm));
  const std::uint32_t tol_horizon = (20000 - 16000) * kRangeGateTiltCdeg / 200;
  CHECK(fg(1, az, 20000 - 200 - tol_horizon - 1));
  CHECK_FALSE(fg(1, az, 20000 - 200 - tol_horizon));
  CHECK(fg(14, az, 15799));  // its neighbour above is farther
  // A 0.3 m object standing on that ballast is metres in front of it, well inside the cut.
  CHECK(fg(4, az, 7000));
  // The table and the deep-evidence test are the static ranges themselves, unchanged.
  CHECK(static_mm(4, az) == 8550);
}

TEST_CASE("range gate: the 16-bit cut at its extremes (top range, margin past the static range, odd cuts)") {
  std::vector<std::uint16_t> table(kRangeGateCells, 0);
  const std::size_t bin = 2000 / kRangeGateBinCdeg;
  auto at = [&](std::size_t laser, std::size_t b) -> std::uint16_t& { return table[laser * kRangeGateBins + b]; };
  at(3, bin) = 0xFFFF;       // the farthest static range the sensor reports, 131,070 mm
  at(3, bin + 10) = 1000;    // 2 m, within a 5 m margin: every point is background
  at(3, bin + 20) = 5000;    // 10 m with an odd margin: an odd cut in mm
  REQUIRE(g_gate.set(Span<const std::uint16_t>(table.data(), table.size()), 0).is_ok());
  const std::uint16_t az = 2000;
  CHECK(fg(5, az, 131070));         // no static range: even the top distance is foreground
  CHECK(fg(5, az, 2));              // and the nearest the decoder gives
  CHECK_FALSE(fg(5, az, 0));        // raw 0 is "no return", never decoded: background everywhere
  CHECK_FALSE(fg(3, az, 131070));   // at the static range with no margin: background
  CHECK(fg(3, az, 131068));
  REQUIRE(g_gate.set(Span<const std::uint16_t>(table.data(), table.size()), 5000).is_ok());
  CHECK_FALSE(fg(3, az + 200, 2));
  CHECK_FALSE(fg(3, az + 200, 0));
  CHECK(fg(3, az, 131070 - 5000 - 2));
  CHECK_FALSE(fg(3, az, 131070 - 5000));
  REQUIRE(g_gate.set(Span<const std::uint16_t>(table.data(), table.size()), 333).is_ok());
  CHECK(fg(3, az + 400, 10000 - 334));  // cut 9,667 mm
  CHECK_FALSE(fg(3, az + 400, 10000 - 332));
  CHECK(static_mm(3, az + 400) == 10000);
}

// The firmware's tables cover a window of the turn (range_gate.h, RangeGateWindow): its
// arithmetic at the firmware's capacity, 1000 bins, checked here in every build.
TEST_CASE("range gate window: the FoV's bins with three empty ones each side, wrapping at 0/360 deg") {
  using W = RangeGateWindowOf<1000>;
  W w;
  REQUIRE(W::for_fov(27000, 18000, &w).is_ok());  // the paper's [270, 90) deg
  CHECK(w.first_bin == 1350 - 3);
  CHECK(w.cell(ray(0, 27000, 1)) == 3);                 // the FoV's first bin
  CHECK(w.cell(ray(0, 26940, 1)) == 0);                 // the window's first, 3 bins before
  CHECK(w.cell(ray(0, 26939, 1)) == -1);                // before the window
  CHECK(w.cell(ray(0, 35999, 1)) == 452);               // across 0/360 deg
  CHECK(w.cell(ray(0, 0, 1)) == 453);
  CHECK(w.cell(ray(2, 8999, 1)) == 2 * 1000 + 902);     // the FoV's last bin (449)
  CHECK(w.cell(ray(2, 9040, 1)) == 2 * 1000 + 905);     // its third empty bin after
  CHECK(w.cell(ray(15, 8999 + 20 * 97, 1)) == 15 * 1000 + 999);  // the window's last
  CHECK(w.cell(ray(15, 8999 + 20 * 98, 1)) == -1);
  CHECK(w.cell(ray(16, 27000, 1)) == -1);
  CHECK(w.cell(ray(0, 36000, 1)) == -1);
  // cell_of_turn is cell() for the turn's cells: each window cell once, the rest outside.
  std::size_t inside = 0;
  for (std::size_t t = 0; t < kRangeGateTurnCells; ++t) {
    const Point p = ray(static_cast<std::uint8_t>(t / 1800), static_cast<std::uint16_t>(t % 1800 * 20), 1);
    REQUIRE(w.cell_of_turn(t) == w.cell(p));
    inside += w.cell(p) >= 0 ? 1 : 0;
  }
  CHECK(inside == 16 * 1000);
}

TEST_CASE("range gate window: a FoV wider than the tables is refused naming fov_cdeg") {
  using W = RangeGateWindowOf<1000>;
  W w;
  CHECK(W::for_fov(100, 19860, &w).is_ok());  // (1000 - 7) bins of 0.2 deg, at any alignment
  CHECK(w.fits());
  CHECK(w.cell(ray(0, 100 + 19859, 1)) >= 0);
  const Status st = W::for_fov(100, 19861, &w);
  REQUIRE(!st.is_ok());
  CHECK(std::string(st.reason()).rfind("fov_cdeg:", 0) == 0);
  CHECK(!w.fits());
  CHECK(w.cell(ray(0, 100, 1)) == -1);  // no window: no cells
  // The whole turn's tables take any FoV, from bin 0 (the calibration file's layout).
  RangeGateWindowOf<1800> turn;
  REQUIRE(RangeGateWindowOf<1800>::for_fov(27000, 36000, &turn).is_ok());
  CHECK(turn.first_bin == 0);
  CHECK(turn.cell(ray(1, 0, 1)) == 1800);
}

TEST_CASE("range gate: step 5's byte counts give the unsteady table of the 2 mm ranges, up to the 127 m cap") {
  // The counts and nearest returns of step 5 are kept as bytes (range_gate.h): the table must be
  // the one the 2 mm ranges give, on random sweeps over the whole reach (past the byte's cap),
  // with a restarted band phase in between.
  CHECK(unsteady_byte(0) == 0);
  CHECK(unsteady_byte(1) == 1);
  CHECK(unsteady_byte(255) == 1);    // 510 mm: the first 0.5 m step
  CHECK(unsteady_byte(256) == 2);    // 512 mm
  CHECK(unsteady_byte(65279) == 255);
  CHECK(unsteady_byte(65535) == 255);  // 131 m: capped
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const int n_gate = 2 + trial, n_band = 3 + trial;
    const auto random_sweep = [&] {
      Sweep s;
      for (int i = 0; i < 800; ++i) {
        const auto l = static_cast<std::uint8_t>(rng() % 16);
        const auto a = static_cast<std::uint16_t>(rng() % 3000);
        // Lasers 0..3 beyond 130.56 m (the byte's cap), the others anywhere in the reach.
        s.push_back(ray(l, a, l < 4 ? 130600 + rng() % 2400 : 1000 + rng() % 132000));
      }
      return s;
    };
    std::vector<Sweep> gate_sweeps, band_sweeps;
    for (int k = 0; k < n_gate; ++k) gate_sweeps.push_back(random_sweep());
    for (int k = 0; k < n_band; ++k) band_sweeps.push_back(random_sweep());
    RangeGateParams p;
    p.min_sweeps = 1;
    learn(gate_sweeps, p);
    const Sweep forgotten = random_sweep();
    g_learner.add_band_sweep(Span<const Point>(forgotten.data(), forgotten.size()));
    g_learner.restart_band();
    for (const Sweep& s : band_sweeps) g_learner.add_band_sweep(Span<const Point>(s.data(), s.size()));
    REQUIRE(g_learner.finish_unsteady(&g_gate).is_ok());
    // Reference: per sweep the widened nearest in 2 mm units; count and nearest over them.
    std::vector<Sweep> all = gate_sweeps;
    all.insert(all.end(), band_sweeps.begin(), band_sweeps.end());
    std::vector<std::uint32_t> count(16 * 1800, 0), nearest(16 * 1800, 0);
    for (const Sweep& s : all) {
      std::vector<std::uint32_t> near(16 * 1800, 0);
      for (const Point& q : s) {
        const std::size_t c = std::size_t{q.laser} * 1800 + q.azimuth_cdeg / 20;
        const std::uint32_t u = std::min<std::uint32_t>(q.distance_mm / 2, 65535);
        if (near[c] == 0 || u < near[c]) near[c] = u;
      }
      for (int l = 0; l < 16; ++l)
        for (int b = 0; b < 1800; ++b) {
          std::uint32_t w = 0;
          for (int d = -1; d <= 1; ++d) {
            const std::uint32_t v = near[static_cast<std::size_t>(l * 1800 + (b + d + 1800) % 1800)];
            if (v != 0 && (w == 0 || v < w)) w = v;
          }
          const std::size_t c = static_cast<std::size_t>(l * 1800 + b);
          if (w == 0) continue;
          ++count[c];
          if (nearest[c] == 0 || w < nearest[c]) nearest[c] = w;
        }
    }
    std::size_t mismatches = 0, unsteady = 0, capped = 0;
    for (std::size_t c = 0; c < count.size(); ++c) {
      std::uint32_t want = 0;
      if (count[c] > 0 && count[c] < all.size()) want = std::min<std::uint32_t>(nearest[c] * 2 / 512 + 1, 255);
      unsteady += want != 0;
      capped += want == 255;
      mismatches += g_gate.unsteady()[c] != want;
    }
    INFO("trial " << trial);
    CHECK(mismatches == 0);
    CHECK(g_gate.unsteady_cells() == unsteady);
    CHECK(unsteady > 100);
    CHECK(g_learner.report().counted_sweeps == all.size());
    CHECK(capped > 0);
  }
}
