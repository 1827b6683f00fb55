// geom: the constexpr tables against <cmath>, the worst-case Cartesian error against double
// precision over every azimuth and laser up to the largest range, the pose, the crop box and
// the field-of-view window.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "lxguard/ingest/geom.h"

using namespace lxg;

namespace {
const double kPi = std::acos(-1.0);
double rad(double cdeg) { return cdeg / 100.0 * kPi / 180.0; }

// The exact sensor-frame point (mm) for a raw distance (2 mm units) at integer cdeg angles.
void exact(std::uint16_t raw, double elev_cdeg, double az_cdeg, double* x, double* y, double* z) {
  const double r = 2.0 * raw;
  *x = r * std::cos(rad(elev_cdeg)) * std::sin(rad(az_cdeg));
  *y = r * std::cos(rad(elev_cdeg)) * std::cos(rad(az_cdeg));
  *z = r * std::sin(rad(elev_cdeg));
}
}  // namespace

TEST_CASE("geom: the sin table equals round(sin * 2^30) everywhere") {
  std::int64_t worst = 0;
  for (std::size_t i = 0; i < kSinTableEntries; ++i) {
    const double v = std::sin(rad(static_cast<double>(i))) * 1073741824.0;
    const std::int64_t d = std::llabs(kSinQ30[i] - std::llround(v));
    worst = std::max(worst, d);
  }
  CHECK(worst == 0);
  CHECK(kSinQ30[9000] == kOneQ30);
  CHECK(kSinQ30[9000 + 9000] == 0);  // cos(90 deg)
  CHECK(kSinQ30[35999 + 9000] == std::llround(std::cos(rad(35999)) * 1073741824.0));  // last cos entry
}

TEST_CASE("geom: sin_deg and cos_deg (no libm) agree with <cmath>") {
  double worst = 0;
  for (double d = -720; d <= 720; d += 0.37) {
    worst = std::max(worst, std::fabs(sin_deg(d) - std::sin(d * kPi / 180)));
    worst = std::max(worst, std::fabs(cos_deg(d) - std::cos(d * kPi / 180)));
  }
  CHECK(worst < 1e-14);
}

TEST_CASE("geom: elevation tables per model") {
  const std::int16_t vlp[16] = {-1500, 100, -1300, 300, -1100, 500, -900, 700, -700, 900, -500, 1100, -300, 1300, -100, 1500};
  const std::int16_t hires[16] = {-1000, 67, -867, 200, -733, 333, -600, 467, -467, 600, -333, 733, -200, 867, -67, 1000};
  REQUIRE(laser_geometry(Model::kVlp16) == &kVlp16Geometry);
  REQUIRE(laser_geometry(Model::kPuckHiRes) == &kPuckHiResGeometry);
  CHECK(laser_geometry(Model::kHdl32e) == nullptr);
  CHECK(laser_geometry(Model::kVlp32c) == nullptr);
  for (std::size_t i = 0; i < 16; ++i) {
    CHECK(kVlp16Geometry.elevation_cdeg[i] == vlp[i]);
    CHECK(kPuckHiResGeometry.elevation_cdeg[i] == hires[i]);
    CHECK(kVlp16Geometry.cos2_q24[i] == std::llround(2 * std::cos(rad(vlp[i])) * 16777216.0));
    CHECK(kVlp16Geometry.sin2_q24[i] == std::llround(2 * std::sin(rad(vlp[i])) * 16777216.0));
    CHECK(kPuckHiResGeometry.sin2_q24[i] == std::llround(2 * std::sin(rad(hires[i])) * 16777216.0));
    CHECK(kVlp16Geometry.vertical_offset_mm_q8[i] == 0);
  }
}

TEST_CASE("geom: worst-case Cartesian error is 0.51 mm over every azimuth, laser and range") {
  // Every integer azimuth x every laser of both models, at the largest encodable range
  // (65535 x 2 mm = 131.07 m), at 100 m and at a pseudo-random range.
  double worst = 0;
  std::mt19937 rng(5);
  for (const LaserGeometry* g : {&kVlp16Geometry, &kPuckHiResGeometry}) {
    for (std::uint32_t az = 0; az < 36000; ++az) {
      for (std::size_t l = 0; l < 16; ++l) {
        for (std::uint16_t raw : {std::uint16_t{65535}, std::uint16_t{50000}, static_cast<std::uint16_t>(1 + rng() % 65535)}) {
          std::int32_t x, y, z;
          spherical_to_mm(*g, raw, l, az, &x, &y, &z);
          double ex, ey, ez;
          exact(raw, g->elevation_cdeg[l], az, &ex, &ey, &ez);
          worst = std::max({worst, std::fabs(x - ex), std::fabs(y - ey), std::fabs(z - ez)});
        }
      }
    }
  }
  INFO("worst error " << worst << " mm");
  CHECK(worst <= 0.51);
}

TEST_CASE("geom: the 32-bit forms of r_xy and of the x, y rounding equal the 64-bit formulas") {
  // rxy_q8 (split multiplier) against (raw cos2 + 2^15) >> 16 for every distance and laser of
  // both models; round_shift_38 against round_shift(v, 38) at the edges and on random products.
  for (const LaserGeometry* g : {&kVlp16Geometry, &kPuckHiResGeometry}) {
    for (std::size_t l = 0; l < 16; ++l) {
      const auto c = static_cast<std::uint64_t>(static_cast<std::uint32_t>(g->cos2_q24[l]));
      std::uint32_t bad = 0;
      for (std::uint32_t raw = 0; raw <= 65535; ++raw)
        bad += rxy_q8(raw, g->cos2_q24[l]) != static_cast<std::int32_t>((raw * c + (1u << 15)) >> 16);
      CHECK(bad == 0);
    }
  }
  std::mt19937_64 rng(38);
  std::vector<std::int64_t> vs;
  // (|v| < 2^62 here: round_shift's own v + 2^37 must not overflow.)
  for (std::int64_t hi : {-(1ll << 29), -65ll, -64ll, -33ll, -32ll, -31ll, -1ll, 0ll, 31ll, 32ll, 33ll, 63ll, 64ll, (1ll << 29) - 1})
    for (std::uint64_t lo : {0ull, 1ull, (1ull << 31), (1ull << 32) - 1})
      vs.push_back(static_cast<std::int64_t>(static_cast<std::uint64_t>(hi) << 32 | lo));
  for (int i = 0; i < 200000; ++i) {  // the products the decode forms: |r_xy| < 2^26, |sin| <= 2^30
    const std::int64_t a = static_cast<std::int64_t>(rng() % (1u << 26)) - (1 << 25);
    const std::int64_t b = static_cast<std::int64_t>(rng() % ((1u << 31) + 1)) - (1 << 30);
    vs.push_back(a * b);
  }
  for (const std::int64_t v : vs) {
    INFO(v);
    REQUIRE(round_shift_38(v) == round_shift(v, 38));
  }
}

TEST_CASE("geom: the Q8 path agrees with the direct path; vertical offsets add to z") {
  std::mt19937 rng(11);
  std::int16_t off[16];
  for (int i = 0; i < 16; ++i) off[i] = static_cast<std::int16_t>(i * 3 - 20);
  const LaserGeometry g = with_vertical_offsets(kVlp16Geometry, off);
  for (int i = 0; i < 20000; ++i) {
    const std::uint16_t raw = static_cast<std::uint16_t>(rng());
    const std::size_t l = rng() % 16;
    const std::uint32_t az = rng() % 36000;
    std::int32_t x, y, z, x0, y0, z0;
    spherical_to_mm(g, raw, l, az, &x, &y, &z);
    spherical_to_mm(kVlp16Geometry, raw, l, az, &x0, &y0, &z0);
    CHECK(z - z0 == off[l]);
    CHECK(x == x0);
    const Q8Xyz q = spherical_to_q8(g, raw, l, az);
    CHECK(std::abs(q.x - x * 256) <= 128);
    CHECK(std::abs(q.y - y * 256) <= 128);
    CHECK(std::abs(q.z - z * 256) <= 128);
  }
}

TEST_CASE("geom: pose rotation and translation against double precision") {
  const double none[3] = {0, 0, 0};
  const std::int32_t zero[3] = {0, 0, 0};
  auto id = make_pose(none, zero);
  REQUIRE(id);
  CHECK(id->identity);
  // 90 deg about z: (x, y) -> (-y, x); exact in Q30.
  const double rz[3] = {0, 0, 90};
  auto p = make_pose(rz, zero);
  REQUIRE(p);
  CHECK_FALSE(p->identity);
  std::int32_t x, y, z;
  apply_pose(*p, Q8Xyz{1000 * 256, 2000 * 256, 300 * 256}, &x, &y, &z);
  CHECK(x == -2000);
  CHECK(y == 1000);
  CHECK(z == 300);
  const std::int32_t t[3] = {100, -200, 1500};
  auto tr = make_pose(none, t);
  REQUIRE(tr);
  CHECK_FALSE(tr->identity);
  apply_pose(*tr, Q8Xyz{1000 * 256, 2000 * 256, 300 * 256}, &x, &y, &z);
  CHECK(x == 1100);
  CHECK(y == 1800);
  CHECK(z == 1800);

  // Random poses and points: R = Rz Ry Rx in double, fixed result within 0.52 mm.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(-180, 180);
  double worst = 0;
  for (int k = 0; k < 50; ++k) {
    const double r[3] = {ang(rng), ang(rng), ang(rng)};
    const std::int32_t tt[3] = {static_cast<std::int32_t>(rng() % 20000) - 10000, static_cast<std::int32_t>(rng() % 20000) - 10000,
                                static_cast<std::int32_t>(rng() % 4000) - 2000};
    auto pose = make_pose(r, tt);
    REQUIRE(pose);
    const double a = r[0] * kPi / 180, b = r[1] * kPi / 180, c = r[2] * kPi / 180;
    const double R[3][3] = {
        {std::cos(c) * std::cos(b), std::cos(c) * std::sin(b) * std::sin(a) - std::sin(c) * std::cos(a),
         std::cos(c) * std::sin(b) * std::cos(a) + std::sin(c) * std::sin(a)},
        {std::sin(c) * std::cos(b), std::sin(c) * std::sin(b) * std::sin(a) + std::cos(c) * std::cos(a),
         std::sin(c) * std::sin(b) * std::cos(a) - std::cos(c) * std::sin(a)},
        {-std::sin(b), std::cos(b) * std::sin(a), std::cos(b) * std::cos(a)}};
    for (int i = 0; i < 2000; ++i) {
      const std::uint16_t raw = static_cast<std::uint16_t>(rng());
      const std::size_t l = rng() % 16;
      const std::uint32_t az = rng() % 36000;
      double ex, ey, ez;
      exact(raw, kVlp16Geometry.elevation_cdeg[l], az, &ex, &ey, &ez);
      apply_pose(*pose, spherical_to_q8(kVlp16Geometry, raw, l, az), &x, &y, &z);
      const double px = R[0][0] * ex + R[0][1] * ey + R[0][2] * ez + tt[0];
      const double py = R[1][0] * ex + R[1][1] * ey + R[1][2] * ez + tt[1];
      const double pz = R[2][0] * ex + R[2][1] * ey + R[2][2] * ez + tt[2];
      worst = std::max({worst, std::fabs(x - px), std::fabs(y - py), std::fabs(z - pz)});
    }
  }
  INFO("worst pose error " << worst << " mm");
  CHECK(worst <= 0.52);
}

TEST_CASE("geom: make_pose refuses impossible settings") {
  const std::int32_t zero[3] = {0, 0, 0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double bad1[3] = {nan, 0, 0};
  const double bad2[3] = {0, 361, 0};
  const double inf[3] = {0, 0, std::numeric_limits<double>::infinity()};
  CHECK_FALSE(make_pose(bad1, zero));
  CHECK_FALSE(make_pose(bad2, zero));
  CHECK_FALSE(make_pose(inf, zero));
  const double ok[3] = {0, 0, 0};
  const std::int32_t far[3] = {0, 1000001, 0};
  auto r = make_pose(ok, far);
  CHECK_FALSE(r);
  CHECK(std::string(r.status().reason()).find("translation_mm") != std::string::npos);
}

TEST_CASE("geom: crop box is inclusive on both ends, and 'everything' takes all") {
  const CropBox cr;  // the paper's CR
  CHECK(cr.valid());
  CHECK(cr.contains(-12500, 3000, -1700));
  CHECK(cr.contains(12500, 14000, 2300));
  CHECK_FALSE(cr.contains(-12501, 3000, 0));
  CHECK_FALSE(cr.contains(0, 14001, 0));
  CHECK_FALSE(cr.contains(0, 5000, 2301));
  CHECK_FALSE(cr.contains(0, 2999, 0));
  CHECK_FALSE(cr.contains(INT32_MIN, 5000, 0));
  CHECK_FALSE(cr.contains(INT32_MAX, 5000, 0));
  const CropBox all = CropBox::everything();
  CHECK(all.contains(INT32_MIN, INT32_MAX, 0));
  CHECK(all.contains(0, 0, INT32_MAX));
  CropBox bad = cr;
  bad.z_min_mm = 5000;
  CHECK_FALSE(bad.valid());
  const CropBox point{5, 5, 6, 6, 7, 7};
  CHECK(point.contains(5, 6, 7));
  CHECK_FALSE(point.contains(5, 6, 8));
}

TEST_CASE("geom: field-of-view window [start, end), crossing 0 when start > end") {
  const FovWindow paper;  // 270 .. 90 deg through 0
  CHECK(paper.width_cdeg() == 18000);
  CHECK(paper.contains(27000));
  CHECK(paper.contains(35999));
  CHECK(paper.contains(0));
  CHECK(paper.contains(8999));
  CHECK_FALSE(paper.contains(9000));
  CHECK_FALSE(paper.contains(26999));
  CHECK(paper.offset_cdeg(0) == 9000);
  const FovWindow front{9000, 27000};
  CHECK(front.width_cdeg() == 18000);
  CHECK(front.contains(9000));
  CHECK_FALSE(front.contains(27000));
  CHECK_FALSE(front.contains(0));
  const FovWindow full = FovWindow::full();
  CHECK(full.width_cdeg() == 36000);
  for (std::uint32_t a = 0; a < 36000; a += 7) CHECK(full.contains(a));
  const FovWindow narrow{35999, 1};
  CHECK(narrow.width_cdeg() == 2);
  CHECK(narrow.contains(35999));
  CHECK(narrow.contains(0));
  CHECK_FALSE(narrow.contains(1));
  CHECK_FALSE((FovWindow{36000, 0}.valid()));
  // Against a naive definition for every azimuth and a few windows.
  for (auto w : {FovWindow{27000, 9000}, FovWindow{100, 200}, FovWindow{35000, 100}, FovWindow{0, 35999}}) {
    for (std::uint32_t a = 0; a < 36000; ++a) {
      const bool naive = w.start_cdeg < w.end_cdeg ? (a >= w.start_cdeg && a < w.end_cdeg)
                                                   : (a >= w.start_cdeg || a < w.end_cdeg);
      if (naive != w.contains(a)) FAIL("window " << w.start_cdeg << ".." << w.end_cdeg << " at " << a);
    }
  }
}

TEST_CASE("geom: the raw-distance window never drops a return the crop would keep") {
  // Near each gate edge (where a wrong bound would show) over azimuths and lasers: any return
  // that lands in the box must pass the gate; and the gate must really narrow the range.
  std::mt19937 rng(17);
  const double none[3] = {0, 0, 0};
  const std::int32_t zero[3] = {0, 0, 0};
  const double rot[3] = {3, -4, 25};
  const std::int32_t tr[3] = {500, -3000, 1800};
  const CropBox boxes[] = {CropBox{}, CropBox{-500, 500, -20000, 20000, -300, 300}, CropBox{2000, 9000, -1000, 1000, -2000, -1000},
                           CropBox{0, 0, 5000, 5000, 0, 0}, CropBox{-3000, 3000, -3000, 3000, -3000, 3000}};
  std::int16_t off[16];
  for (int i = 0; i < 16; ++i) off[i] = static_cast<std::int16_t>((i % 5) * 7 - 14);
  const LaserGeometry with_off = with_vertical_offsets(kVlp16Geometry, off);
  for (const LaserGeometry* g : {&kVlp16Geometry, &kPuckHiResGeometry, &with_off}) {
    for (bool posed : {false, true}) {
      const Pose pose = posed ? *make_pose(rot, tr) : *make_pose(none, zero);
      for (const CropBox& box : boxes) {
        const DistanceWindow gate = make_distance_window(*g, box, pose);
        std::size_t kept = 0, missed = 0, narrowed = 0;
        for (std::size_t l = 0; l < 16; ++l) {
          if (gate.span[l] < 65534) ++narrowed;
          for (std::uint32_t az = rng() % 5; az < 36000; az += 5) {
            for (std::int32_t e : {std::int32_t{gate.lo[l]}, std::int32_t{gate.lo[l]} + gate.span[l]}) {
              for (std::int32_t d = -3; d <= 3; ++d) {
                const std::int32_t raw = e + d;
                if (raw < 1 || raw > 65535) continue;
                std::int32_t x, y, z;
                if (posed) apply_pose(pose, spherical_to_q8(*g, static_cast<std::uint16_t>(raw), l, az), &x, &y, &z);
                else spherical_to_mm(*g, static_cast<std::uint16_t>(raw), l, az, &x, &y, &z);
                if (!box.contains(x, y, z)) continue;
                ++kept;
                if (!in_distance_window(gate, static_cast<std::uint32_t>(raw), l)) ++missed;
              }
            }
          }
        }
        INFO("geometry " << (g == &kVlp16Geometry ? "vlp16" : g == &kPuckHiResGeometry ? "hires" : "offsets") << " posed "
             << posed << " box x " << box.x_min_mm << ".." << box.x_max_mm << " lo0 " << gate.lo[0] << " span0 " << gate.span[0]);
        CHECK(missed == 0);
        CHECK(narrowed == 16);
        (void)kept;
      }
    }
  }
  const DistanceWindow open = make_distance_window(kVlp16Geometry, CropBox::everything(), Pose{});
  for (std::size_t l = 0; l < 16; ++l) {
    CHECK(in_distance_window(open, 1, l));
    CHECK(in_distance_window(open, 65535, l));
    CHECK_FALSE(in_distance_window(open, 0, l));
  }
}
