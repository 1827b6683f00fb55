#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>

#include "lxguard/image/pixel_mapper.h"

using namespace lxg;

namespace {

// Compares one point; reports the first few mismatches in detail and counts them all.
int g_mismatches = 0;
int g_compared = 0;
int g_inside = 0;
void check_same(const PixelMapper& fast, const RasterMap& m, std::int32_t x, std::int32_t z) {
  Pixel a{0xFFFF, 0xFFFF};
  Pixel b{0xFFFF, 0xFFFF};
  const bool ra = fast.map(x, z, &a);
  const bool rb = map_point(m, x, z, &b);
  ++g_compared;
  if (rb) ++g_inside;
  if (ra != rb || (ra && (a.col != b.col || a.row != b.row))) {
    if (++g_mismatches > 5) return;
    INFO("x " << x << " z " << z << " map " << m.x_min_mm << ".." << m.x_max_mm << " x "
              << m.z_min_mm << ".." << m.z_max_mm << " " << m.width << "x" << m.height);
    CHECK(ra == rb);
    CHECK(a.col == b.col);
    CHECK(a.row == b.row);
  }
}

std::uint32_t lcg(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return s;
}

}  // namespace

TEST_CASE("pixel_mapper: equals map_point for every mm of small and paper-sized maps") {
  g_mismatches = g_compared = g_inside = 0;
  const RasterMap maps[] = {
      RasterMap{},                                          // the paper's CR, 160 x 160
      RasterMap{-12500, 12500, -1700, 2300, 173, 151},      // odd sizes
      RasterMap{-3, 4, -5, 6, 7, 11},                       // fewer mm than pixels in z
      RasterMap{10, 11, -1, 0, 256, 1},                     // span 1
      RasterMap{-20000, 5001, 300, 4907, 256, 256},         // largest image
  };
  for (const RasterMap& m : maps) {
    const PixelMapper fast(m);
    std::int32_t count = 0;
    for (std::int32_t x = m.x_min_mm - 3; x <= m.x_max_mm + 3; ++x) {
      check_same(fast, m, x, m.z_min_mm + (count++ % (m.z_max_mm - m.z_min_mm + 1)));
      check_same(fast, m, x, m.z_max_mm + 1);
    }
    for (std::int32_t z = m.z_min_mm - 3; z <= m.z_max_mm + 3; ++z) {
      check_same(fast, m, m.x_min_mm + (count++ % (m.x_max_mm - m.x_min_mm + 1)), z);
      check_same(fast, m, m.x_min_mm - 1, z);
    }
  }
  CHECK(g_mismatches == 0);
  CHECK(g_compared > 70'000);
  CHECK(g_inside > 35'000);
}

TEST_CASE("pixel_mapper: equals map_point on huge maps, extreme coordinates and bad maps") {
  g_mismatches = g_compared = g_inside = 0;
  constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();
  constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
  const RasterMap maps[] = {
      RasterMap{-8'000'000, 8'000'000, -8'000'000, 8'000'000, 256, 256},  // fast, near 2^32
      RasterMap{-8'400'000, 8'400'000, 0, 100, 256, 3},                   // x falls back
      RasterMap{kMin, kMax, kMin, kMax, 256, 256},                        // both fall back
      RasterMap{kMax - 10, kMax, kMin, kMin + 10, 5, 5},                  // at the int32 edges
      RasterMap{0, 0, 0, 10, 10, 10},                                     // invalid: empty x
      RasterMap{0, 10, 0, 10, 0, 10},                                     // invalid: no columns
  };
  std::uint32_t seed = 4242;
  for (const RasterMap& m : maps) {
    const PixelMapper fast(m);
    for (int i = 0; i < 20000; ++i) {
      const std::int32_t rx = static_cast<std::int32_t>(lcg(seed));
      const std::int32_t rz = static_cast<std::int32_t>(lcg(seed));
      check_same(fast, m, rx, rz);
      // Near the map: offsets from the edges, where rounding and range checks matter.
      const std::int64_t sx = std::int64_t{m.x_max_mm} - m.x_min_mm + 1;
      const std::int64_t sz = std::int64_t{m.z_max_mm} - m.z_min_mm + 1;
      const std::int64_t x = m.x_min_mm + std::int64_t(lcg(seed) % std::uint64_t(sx > 0 ? sx : 1));
      const std::int64_t z = m.z_min_mm + std::int64_t(lcg(seed) % std::uint64_t(sz > 0 ? sz : 1));
      check_same(fast, m, static_cast<std::int32_t>(x), static_cast<std::int32_t>(z));
    }
    for (std::int32_t x : {kMin, kMin + 1, kMax - 1, kMax, m.x_min_mm, m.x_max_mm}) {
      for (std::int32_t z : {kMin, kMin + 1, kMax - 1, kMax, m.z_min_mm, m.z_max_mm}) check_same(fast, m, x, z);
    }
  }
  CHECK(g_mismatches == 0);
  CHECK(g_inside > 80'000);
}
