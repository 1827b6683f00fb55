// isolated: which foreground returns have a neighbour (same or adjacent laser, near in azimuth
// and range), against a brute-force reference on random frames, and the cases that matter.
#include <catch2/catch.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "lxguard/scene/isolated.h"
#include "tests/support/ray_point.h"

namespace {

lxg::Point pt(std::uint8_t laser, std::uint16_t az, std::uint32_t d_mm) {
  return lxgtest::ray_point(laser, az, d_mm);
}

lxg::IsolatedParams on() {
  lxg::IsolatedParams p;
  p.enabled = true;
  return p;
}

std::vector<lxg::Point> run(std::vector<lxg::Point> pts, const lxg::IsolatedParams& prm = on()) {
  // Stale scratch (every bit set) must not matter, and the word past the scratch is not touched.
  std::vector<std::uint32_t> marks(lxg::isolated_mark_words(pts.size()) + 1, ~0u);
  const std::size_t n = lxg::drop_isolated(pts.data(), pts.size(), prm, marks.data());
  CHECK(marks.back() == ~0u);
  pts.resize(n);
  return pts;
}

// The definition, checked pair by pair over the whole frame.
std::vector<lxg::Point> reference(const std::vector<lxg::Point>& pts, const lxg::IsolatedParams& prm) {
  std::vector<lxg::Point> out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    bool keep = false;
    for (std::size_t j = 0; j < pts.size() && !keep; ++j) {
      if (j == i) continue;
      const auto& p = pts[i];
      const auto& q = pts[j];
      const int ra = lxg::elevation_rank(p.laser), rb = lxg::elevation_rank(q.laser);
      if (ra - rb > 1 || rb - ra > 1) continue;
      int da = static_cast<int>(p.azimuth_cdeg) - static_cast<int>(q.azimuth_cdeg);
      da = ((da % 36000) + 36000) % 36000;
      if (da > 18000) da = 36000 - da;
      if (da > prm.max_gap_cdeg) continue;
      // The farther point's tolerance, i.e. either side's (it grows with range).
      auto tol = [&](const lxg::Point& a) {
        const std::uint32_t pct = a.distance_mm / 100u * prm.range_tolerance_pct;
        return pct > prm.range_tolerance_mm ? pct : prm.range_tolerance_mm;
      };
      const std::uint32_t dd = p.distance_mm > q.distance_mm ? p.distance_mm - q.distance_mm : q.distance_mm - p.distance_mm;
      if (dd <= tol(p) || dd <= tol(q)) keep = true;
    }
    if (keep) out.push_back(pts[i]);
  }
  return out;
}

bool same(const std::vector<lxg::Point>& a, const std::vector<lxg::Point>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].laser != b[i].laser || a[i].azimuth_cdeg != b[i].azimuth_cdeg || a[i].distance_mm != b[i].distance_mm) return false;
  return true;
}

}  // namespace

TEST_CASE("isolated: elevation ranks of the interleaved VLP-16 lasers") {
  // ids by elevation, lowest first: 0 (-15), 2, 4, .., 14 (-1), 1 (+1), 3, .., 15 (+15).
  const std::uint8_t by_elevation[16] = {0, 2, 4, 6, 8, 10, 12, 14, 1, 3, 5, 7, 9, 11, 13, 15};
  for (std::uint8_t r = 0; r < 16; ++r) CHECK(lxg::elevation_rank(by_elevation[r]) == r);
}

TEST_CASE("isolated: a lone return goes, a run of returns stays") {
  // A target's ring: five firings of laser 4 at 12 m; a snowflake at 3 m on laser 9.
  std::vector<lxg::Point> f;
  for (int k = 0; k < 5; ++k) f.push_back(pt(4, static_cast<std::uint16_t>(1000 + 20 * k), 12000 + 10 * k));
  f.insert(f.begin() + 2, pt(9, 1045, 3000));
  const auto out = run(f);
  REQUIRE(out.size() == 5);
  for (const auto& p : out) CHECK(p.laser == 4);
}

TEST_CASE("isolated: neighbours above and below count, two lasers apart do not") {
  // Laser 14 (-1 deg) and laser 1 (+1 deg) are neighbours in elevation; 14 and 3 (+3) are not.
  CHECK(run({pt(14, 500, 8000), pt(1, 520, 8050)}).size() == 2);
  CHECK(run({pt(14, 500, 8000), pt(3, 520, 8050)}).empty());
  // Same azimuth, same laser (a dual return pair would be one point; two frames' worth never
  // meet here): still a neighbour.
  CHECK(run({pt(6, 500, 8000), pt(6, 500, 8100)}).size() == 2);
}

TEST_CASE("isolated: the azimuth window and the range tolerance are edges, both ways") {
  lxg::IsolatedParams prm = on();
  prm.max_gap_cdeg = 100;
  prm.range_tolerance_mm = 300;
  prm.range_tolerance_pct = 0;
  CHECK(run({pt(2, 1000, 5000), pt(2, 1100, 5000)}, prm).size() == 2);  // 100 cdeg: in
  CHECK(run({pt(2, 1000, 5000), pt(2, 1101, 5000)}, prm).empty());      // 101: out
  CHECK(run({pt(2, 1000, 5000), pt(2, 1050, 5300)}, prm).size() == 2);  // 300 mm: in
  CHECK(run({pt(2, 1000, 5000), pt(2, 1050, 5301)}, prm).empty());      // 301 mm: out
  prm.range_tolerance_pct = 3;  // 3 % of 20 m = 600 mm beats 300 mm
  CHECK(run({pt(2, 1000, 20000), pt(2, 1050, 20590)}, prm).size() == 2);
  CHECK(run({pt(2, 1000, 20000), pt(2, 1050, 20700)}, prm).empty());
}

TEST_CASE("isolated: the window crosses 0/360 deg (the paper's FoV wraps there)") {
  CHECK(run({pt(0, 35990, 6000), pt(0, 30, 6010)}).size() == 2);
  CHECK(run({pt(0, 35900, 6000), pt(0, 200, 6010)}).empty());
  // The defaults: 60 cdeg, 150 mm or 2 %.
  CHECK(run({pt(0, 100, 6000), pt(0, 160, 6150)}).size() == 2);
  CHECK(run({pt(0, 100, 6000), pt(0, 161, 6000)}).empty());
}

TEST_CASE("isolated: disabled keeps everything; empty input") {
  lxg::IsolatedParams off;
  CHECK_FALSE(off.enabled);  // off by default (isolated.h says why)
  CHECK(run({pt(3, 10, 4000)}, off).size() == 1);
  CHECK(run({}).empty());
  std::uint32_t mark = 0;
  CHECK(lxg::drop_isolated(nullptr, 0, on(), &mark) == 0);
  CHECK(lxg::isolated_mark_words(0) == 0);
  CHECK(lxg::isolated_mark_words(1) == 1);
  CHECK(lxg::isolated_mark_words(32) == 1);
  CHECK(lxg::isolated_mark_words(33) == 2);
}

TEST_CASE("isolated: equals the pairwise definition on random firing-ordered frames") {
  std::mt19937 rng(20261214);
  for (int trial = 0; trial < 300; ++trial) {
    lxg::IsolatedParams prm = on();
    prm.max_gap_cdeg = static_cast<std::uint16_t>(20 + rng() % 200);
    prm.range_tolerance_mm = static_cast<std::uint16_t>(rng() % 600);
    prm.range_tolerance_pct = static_cast<std::uint8_t>(rng() % 6);
    // A window of up to 180 deg starting anywhere (so some trials wrap at 0), firings 20 cdeg
    // apart, each with a few of the 16 lasers returning: clusters (targets) and strays.
    const std::uint32_t start = rng() % 36000;
    const int firings = 50 + static_cast<int>(rng() % 400);
    std::vector<lxg::Point> f;
    for (int k = 0; k < firings; ++k) {
      const auto az = static_cast<std::uint16_t>((start + 20u * static_cast<std::uint32_t>(k)) % 36000u);
      for (std::uint8_t l = 0; l < 16; ++l) {
        if (rng() % 100 < 4) f.push_back(pt(l, az, 1000 + rng() % 30000));
        if (k % 97 < 6 && l % 5 == 0) f.push_back(pt(l, az, 9000 + rng() % 400));  // a target
      }
    }
    INFO("trial " << trial << ", " << f.size() << " points");
    REQUIRE(same(run(f, prm), reference(f, prm)));
  }
}

TEST_CASE("isolated: settings out of range are refused by field name") {
  lxg::IsolatedParams p;
  CHECK(lxg::validate(p).is_ok());
  p.max_gap_cdeg = 0;
  CHECK(std::string(lxg::validate(p).reason()).find("background.isolated_gap_cdeg") == 0);
  p = {};
  p.range_tolerance_mm = 10001;
  CHECK(std::string(lxg::validate(p).reason()).find("background.isolated_range_mm") == 0);
  p = {};
  p.range_tolerance_pct = 51;
  CHECK(std::string(lxg::validate(p).reason()).find("background.isolated_range_pct") == 0);
}
