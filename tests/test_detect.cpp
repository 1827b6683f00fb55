#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "lxguard/image/detect.h"
#include "lxguard/image/imageops.h"
#include "lxguard/image/raster.h"
#include "tests/kernel_testing.h"

using namespace lxg;
using lxg::testing::count_diff;
using lxg::testing::from_bits;
using lxg::testing::TestImage;

namespace {
DetectScratch g_scratch;
Background g_bg;
GaussianScratch g_gs;

std::vector<golden::Comp> to_golden(const ComponentList& l) {
  std::vector<golden::Comp> v;
  for (const auto& c : l) v.push_back({c.x, c.y, c.w, c.h, c.pixels, c.area_x2});
  return v;
}
}  // namespace

TEST_CASE("detect: golden chain, CR points to components, equal to OpenCV at every stage") {
  const auto cases = lxg::testing::load_golden("chain.gold");
  REQUIRE(cases.size() >= 8);
  std::size_t objects = 0;
  for (const auto& c : cases) {
    INFO(c.name);
    REQUIRE(c.params.size() == 10);
    REQUIRE(c.images.size() == 3);
    const RasterMap map{c.params[0], c.params[1], c.params[2], c.params[3],
                        static_cast<std::uint16_t>(c.params[4]), static_cast<std::uint16_t>(c.params[5])};
    const auto colour = static_cast<std::uint8_t>(c.params[6]);
    DetectParams p;
    p.threshold = static_cast<std::uint8_t>(c.params[7]);
    p.dilate_iterations = static_cast<std::uint16_t>(c.params[8]);
    const std::size_t n_bg = static_cast<std::size_t>(c.params[9]);
    std::vector<Point> pts;
    for (const auto& q : c.points) {
      Point pt;
      pt.x_mm = q.x_mm;
      pt.z_mm = q.z_mm;
      pts.push_back(pt);
    }
    REQUIRE(pts.size() > n_bg);
    TestImage bg_raw(map.width, map.height), raw(map.width, map.height);
    REQUIRE(raster_points(Span<const Point>(pts.data(), n_bg), map, colour, bg_raw.view()).is_ok());
    REQUIRE(raster_points(Span<const Point>(pts.data() + n_bg, pts.size() - n_bg), map, colour, raw.view()).is_ok());
    REQUIRE(background_from_raw(bg_raw.cview(), &g_bg, &g_gs).is_ok());
    TestImage bg_s(map.width, map.height);
    for (int y = 0; y < map.height; ++y)
      for (int x = 0; x < map.width; ++x) bg_s.at(x, y) = g_bg.smoothed[y * map.width + x];
    CHECK(count_diff(bg_s, TestImage(c.images[0])) == 0);
    ComponentList out;
    DetectStats st;
    REQUIRE(detect_components(raw.cview(), &g_bg, p, &g_scratch, &out, &st).is_ok());
    CHECK(count_diff(from_bits(g_scratch.binary), TestImage(c.images[1])) == 0);
    CHECK(count_diff(from_bits(g_scratch.dilated), TestImage(c.images[2])) == 0);
    CHECK(to_golden(out) == c.comps);
    objects += out.size();
  }
  CHECK(objects >= 12);  // not a chain of empty results
}

TEST_CASE("detect: equals the separate kernels on random frames; the background mask is cached") {
  std::mt19937 rng(41);
  static DilateScratch ds;
  static CclScratch cs;
  for (int it = 0; it < 60; ++it) {
    const int w = 1 + static_cast<int>(rng() % 90), h = 1 + static_cast<int>(rng() % 90);
    const TestImage bg_raw = lxg::testing::random_image(rng, w, h, 1);
    const TestImage raw = lxg::testing::random_image(rng, w, h, 1 + it % 3);
    DetectParams p;
    p.threshold = static_cast<std::uint8_t>(rng() % 30);
    p.dilate_iterations = static_cast<std::uint16_t>(rng() % 16);
    REQUIRE(background_from_raw(bg_raw.cview(), &g_bg, &g_gs).is_ok());
    // Separate kernels, as OpenCV would run them.
    TestImage d = lxg::testing::naive_gaussian(raw);
    const TestImage bgs = lxg::testing::naive_gaussian(bg_raw);
    REQUIRE(absdiff_threshold(d.cview(), bgs.cview(), p.threshold, d.view()).is_ok());
    REQUIRE(dilate(d.cview(), d.view(), p.dilate_iterations, &ds).is_ok());
    ComponentList want, got;
    const Status ws = find_external_components(d.cview(), &cs, &want);
    const Status gs = detect_components(raw.cview(), &g_bg, p, &g_scratch, &got);
    CHECK(ws.code() == gs.code());
    CHECK(to_golden(got) == to_golden(want));
    CHECK(g_bg.above_threshold == p.threshold);
    // A second threshold on the same background recomputes the mask.
    DetectParams q = p;
    q.threshold = static_cast<std::uint8_t>(p.threshold + 1);
    REQUIRE(detect_components(raw.cview(), &g_bg, q, &g_scratch, &got).code() != StatusCode::kInvalidArgument);
    CHECK(g_bg.above_threshold == q.threshold);
  }
}

TEST_CASE("detect: background from a smoothed image, and refusals") {
  TestImage bg_raw(20, 10), raw(20, 10), other(21, 10);
  bg_raw.at(5, 5) = 255;
  REQUIRE(background_from_raw(bg_raw.cview(), &g_bg, &g_gs).is_ok());
  static Background copy;  // static: a Background is several planes of the largest image
  REQUIRE(background_from_smoothed(g_bg.view(), &copy).is_ok());
  ComponentList a, b;
  DetectParams p;
  p.threshold = 0;
  p.dilate_iterations = 1;
  REQUIRE(detect_components(raw.cview(), &g_bg, p, &g_scratch, &a).is_ok());
  REQUIRE(detect_components(raw.cview(), &copy, p, &g_scratch, &b).is_ok());
  CHECK(to_golden(a) == to_golden(b));
  REQUIRE(a.size() == 1);  // the empty frame differs from the background around (5, 5)
  CHECK(detect_components(other.cview(), &g_bg, p, &g_scratch, &a).code() == StatusCode::kInvalidArgument);
  static Background unset;
  CHECK(detect_components(raw.cview(), &unset, p, &g_scratch, &a).code() == StatusCode::kFailedPrecondition);
  CHECK(detect_components(raw.cview(), nullptr, p, &g_scratch, &a).code() == StatusCode::kFailedPrecondition);
  CHECK(detect_components(raw.cview(), &g_bg, p, nullptr, &a).code() == StatusCode::kInvalidArgument);
}
