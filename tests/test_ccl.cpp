#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "lxguard/image/ccl.h"
#include "tests/kernel_testing.h"

using namespace lxg;
using lxg::testing::TestImage;

namespace {
CclScratch g_scratch;

// Rows of '#' (foreground) and '.'.
TestImage picture(const std::vector<std::string>& rows) {
  TestImage im(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()));
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) im.at(x, y) = rows[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)] == '#' ? 255 : 0;
  return im;
}

std::vector<golden::Comp> components(const TestImage& im, Status* status = nullptr, CclStats* stats = nullptr) {
  ComponentList out;
  const Status st = find_external_components(im.cview(), &g_scratch, &out, stats);
  if (status) *status = st;
  else REQUIRE(st.is_ok());
  std::vector<golden::Comp> v;
  for (const auto& c : out) v.push_back({c.x, c.y, c.w, c.h, c.pixels, c.area_x2});
  return v;
}

golden::Comp comp(int x, int y, int w, int h, int pixels, int area_x2) {
  return {static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint16_t>(w),
          static_cast<std::uint16_t>(h), static_cast<std::uint32_t>(pixels), static_cast<std::uint32_t>(area_x2)};
}
}  // namespace

TEST_CASE("ccl: hand-worked areas (2 x contourArea)") {
  using V = std::vector<golden::Comp>;
  CHECK(components(picture({"...", ".#.", "..."})) == V{comp(1, 1, 1, 1, 1, 0)});   // a pixel: 0
  CHECK(components(picture({"###", "###", "###"})) == V{comp(0, 0, 3, 3, 9, 8)});   // (3-1)(3-1) = 4
  CHECK(components(picture({"##.", "#..", "..."})) == V{comp(0, 0, 2, 2, 3, 1)});   // L: 1/2
  CHECK(components(picture({"#...", ".#..", "..#.", "...#"})) == V{comp(0, 0, 4, 4, 4, 0)});  // diagonal line
  CHECK(components(picture({"######"})) == V{comp(0, 0, 6, 1, 6, 0)});            // 1-pixel line
  // A ring: the polygon through the outer pixel centres, hole not subtracted: 4 x 4 = 16.
  CHECK(components(picture({"#####", "#...#", "#...#", "#...#", "#####"})) == V{comp(0, 0, 5, 5, 16, 32)});
  // Plus sign: 4 windows of 3 pixels around the centre = 2.
  CHECK(components(picture({".#.", "###", ".#."})) == V{comp(0, 0, 3, 3, 5, 4)});
  // Two squares joined by a diagonal: the areas add (1 + 1).
  CHECK(components(picture({"##..", "##..", "..##", "..##"})) == V{comp(0, 0, 4, 4, 8, 4)});
}

TEST_CASE("ccl: components in holes are left out, order is reverse raster") {
  using V = std::vector<golden::Comp>;
  const TestImage nested = picture({"#######.#",
                                    "#.....#..",
                                    "#.###.#..",
                                    "#.#.#.#.#",
                                    "#.###.#.#",
                                    "#.....#..",
                                    "#######.."});
  // The big ring (first pixel (0,0)), the dot at (8,0), the bar at (8,3); the ring inside the
  // big ring's hole is not reported. Reverse raster order of first pixels.
  CHECK(components(nested) == V{comp(8, 3, 1, 2, 2, 0), comp(8, 0, 1, 1, 1, 0), comp(0, 0, 7, 7, 24, 72)});
  // 8-connected foreground, 4-connected background: a diagonal gap does not open a hole...
  const TestImage diag_gap = picture({".###.", "#...#", "#.#.#", "#...#", ".###."});
  CHECK(components(diag_gap).size() == 1);  // the dot is inside: the ring is closed diagonally
  // ...but a 4-connected gap does.
  const TestImage open = picture({"##.##", "#...#", "#.#.#", "#...#", "#####"});
  CHECK(components(open).size() == 2);
}

TEST_CASE("ccl: the image border is background; full and empty images") {
  using V = std::vector<golden::Comp>;
  CHECK(components(picture({"....", "...."})).empty());
  CHECK(components(picture({"###", "###"})) == V{comp(0, 0, 3, 2, 6, 4)});
  CHECK(components(picture({"#"})) == V{comp(0, 0, 1, 1, 1, 0)});
  // A frame filling the image has a hole; a blob in it is nested.
  CHECK(components(picture({"#####", "#...#", "#.#.#", "#...#", "#####"})) == V{comp(0, 0, 5, 5, 16, 32)});
  // Nonzero grey values count as foreground.
  TestImage grey(3, 1);
  grey.at(0, 0) = 1;
  grey.at(2, 0) = 34;
  CHECK(components(grey) == V{comp(2, 0, 1, 1, 1, 0), comp(0, 0, 1, 1, 1, 0)});
}

TEST_CASE("ccl: agrees with a flood fill at odd sizes and densities") {
  std::mt19937 rng(31);
  int nested_seen = 0;
  for (int it = 0; it < 400; ++it) {
    const int w = 1 + static_cast<int>(rng() % (it % 20 == 0 ? 120 : 30));
    const int h = 1 + static_cast<int>(rng() % (it % 20 == 1 ? 120 : 30));
    const unsigned density = 1 + rng() % 70;
    TestImage im(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) im.at(x, y) = rng() % 100 < density ? 255 : 0;
    // Every other image also gets nested rectangle outlines, so holes with content are common.
    for (int k = 0; it % 2 == 0 && k < 4; ++k) {
      const int x0 = static_cast<int>(rng() % static_cast<unsigned>(w)), y0 = static_cast<int>(rng() % static_cast<unsigned>(h));
      const int x1 = x0 + static_cast<int>(rng() % static_cast<unsigned>(w - x0)), y1 = y0 + static_cast<int>(rng() % static_cast<unsigned>(h - y0));
      for (int x = x0; x <= x1; ++x) im.at(x, y0) = im.at(x, y1) = 255;
      for (int y = y0; y <= y1; ++y) im.at(x0, y) = im.at(x1, y) = 255;
    }
    INFO(w << "x" << h << " density " << density);
    CclStats st;
    Status status;
    const auto got = components(im, &status, &st);
    const auto want = lxg::testing::naive_components(im);
    if (want.size() > kMaxComponents) continue;
    REQUIRE(status.is_ok());
    CHECK(got == want);
    nested_seen += st.components > st.external;
  }
  CHECK(nested_seen > 20);  // the random images did exercise nesting
}

TEST_CASE("ccl: overflow is reported, never overrun; the first components in raster order kept") {
  TestImage im(64, 64);
  int n = 0;
  for (int y = 0; y < 64; y += 2)
    for (int x = 0; x < 64; x += 2, ++n) im.at(x, y) = 255;  // 1024 isolated pixels
  Status st;
  CclStats stats;
  const auto got = components(im, &st, &stats);
  CHECK(st.code() == StatusCode::kResourceExhausted);
  CHECK(got.size() == kMaxComponents);
  CHECK(stats.external == static_cast<std::uint32_t>(n));
  CHECK(stats.overflow == static_cast<std::uint32_t>(n) - kMaxComponents);
  // Kept: the first kMaxComponents in raster order, listed in reverse (OpenCV's tail).
  for (std::size_t k = 0; k < got.size(); ++k) {
    const std::size_t raster_index = kMaxComponents - 1 - k;
    CHECK(got[k].x == (raster_index % 32) * 2);
    CHECK(got[k].y == (raster_index / 32) * 2);
  }
}

TEST_CASE("ccl: worst cases at the compile-time maximum size (every run one pixel)") {
  const int w = static_cast<int>(kMaxImageWidth), h = static_cast<int>(kMaxImageHeight);
  SECTION("a checkerboard: the most runs and the most labels (every background pixel its own)") {
    TestImage im(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) im.at(x, y) = (x + y) % 2 == 0 ? 255 : 0;
    CclStats st;
    const auto got = components(im, nullptr, &st);
    CHECK(st.runs == static_cast<std::uint32_t>(w * h));  // kMaxRuns - 1: the scratch is full
    CHECK(st.components == 1);                            // diagonals join the foreground
    CHECK(st.external == 1);
    CHECK(got == lxg::testing::naive_components(im));
    REQUIRE(got.size() == 1);
    CHECK(got[0].w == w);
    CHECK(got[0].h == h);
    CHECK(got[0].pixels == static_cast<std::uint32_t>((w * h + 1) / 2));
  }
  SECTION("the inverse checkerboard: the foreground starts on the second pixel") {
    TestImage im(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) im.at(x, y) = (x + y) % 2 == 1 ? 255 : 0;
    CclStats st;
    const auto got = components(im, nullptr, &st);
    CHECK(st.runs == static_cast<std::uint32_t>(w * h));
    CHECK(got == lxg::testing::naive_components(im));
  }
  SECTION("one-pixel stripes: every row has the most runs, each stripe a component") {
    TestImage im(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) im.at(x, y) = x % 2 == 0 ? 255 : 0;
    CclStats st;
    const auto got = components(im, nullptr, &st);
    CHECK(st.runs == static_cast<std::uint32_t>(w * h));
    CHECK(st.external == static_cast<std::uint32_t>((w + 1) / 2));
    if (got.size() <= kMaxComponents) CHECK(got == lxg::testing::naive_components(im));
  }
  SECTION("concentric rings: the deepest nesting, only the outer ring reported") {
    TestImage im(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int d = std::min(std::min(x, y), std::min(w - 1 - x, h - 1 - y));
        im.at(x, y) = d % 2 == 0 ? 255 : 0;
      }
    CclStats st;
    const auto got = components(im, nullptr, &st);
    CHECK(st.external == 1);
    CHECK(st.components == static_cast<std::uint32_t>((std::min(w, h) + 3) / 4));
    CHECK(got == lxg::testing::naive_components(im));
  }
}

TEST_CASE("ccl: bit and byte entry points agree; bad arguments") {
  const TestImage im = picture({"#..#", ".##.", "#..#"});
  BitImage bits;
  REQUIRE(pack_bits(im.cview(), &bits).is_ok());
  ComponentList a, b;
  REQUIRE(find_external_components(bits, &g_scratch, &a).is_ok());
  REQUIRE(find_external_components(im.cview(), &g_scratch, &b).is_ok());
  REQUIRE(a.size() == 1);
  REQUIRE(b.size() == 1);
  CHECK(a[0].pixels == 6);
  CHECK(b[0].pixels == 6);
  CHECK(find_external_components(bits, nullptr, &a).code() == StatusCode::kInvalidArgument);
  CHECK(find_external_components(bits, &g_scratch, nullptr).code() == StatusCode::kInvalidArgument);
  BitImage empty;
  CHECK(find_external_components(empty, &g_scratch, &a).code() == StatusCode::kInvalidArgument);
}

TEST_CASE("ccl: golden OpenCV contours (boxes, pixel counts, areas, order)") {
  const auto cases = lxg::testing::load_golden("contours.gold");
  REQUIRE(cases.size() >= 30);
  int overflow_cases = 0;
  for (const auto& c : cases) {
    INFO(c.name);
    REQUIRE(c.images.size() == 1);
    const TestImage im(c.images[0]);
    Status st;
    const auto got = components(im, &st);
    if (c.comps.size() > kMaxComponents) {
      ++overflow_cases;
      CHECK(st.code() == StatusCode::kResourceExhausted);
      CHECK(got == std::vector<golden::Comp>(c.comps.end() - kMaxComponents, c.comps.end()));
    } else {
      CHECK(st.is_ok());
      CHECK(got == c.comps);
      CHECK(lxg::testing::naive_components(im) == c.comps);  // the reference agrees too
    }
  }
  CHECK(overflow_cases >= 1);
}
