#include <catch2/catch.hpp>

#include <random>
#include <vector>

#include "lxguard/image/raster.h"
#include "tests/kernel_testing.h"

using namespace lxg;
using lxg::testing::TestImage;

namespace {

// A map whose pixels are exactly 100 mm: col = (x - 0) / 100, row = (h*100 - z) / 100.
RasterMap unit_map(std::uint16_t w, std::uint16_t h) {
  return RasterMap{0, 100 * w, 0, 100 * h, w, h};
}
Point at(std::int32_t x_mm, std::int32_t z_mm) {
  Point p;
  p.x_mm = x_mm;
  p.z_mm = z_mm;
  return p;
}
Status draw(const std::vector<Point>& pts, const RasterMap& m, std::uint8_t colour, TestImage& img,
            RasterStats* st = nullptr) {
  return raster_points(Span<const Point>(pts.data(), pts.size()), m, colour, img.view(), st);
}

}  // namespace

TEST_CASE("raster: one point draws a 5-pixel cross of the colour") {
  TestImage img(5, 5, 99);  // stale contents must be cleared
  const std::vector<Point> pts = {at(250, 250)};  // col 2, row (500 - 250) / 100 = 2
  RasterStats st;
  REQUIRE(draw(pts, unit_map(5, 5), 34, img, &st).is_ok());
  CHECK(st.drawn == 1);
  CHECK(st.outside == 0);
  const char* want[5] = {".....", "..#..", ".###.", "..#..", "....."};
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) CHECK(img.at(x, y) == (want[y][x] == '#' ? 34 : 0));
}

TEST_CASE("raster: crosses at corners and edges keep only their inside pixels") {
  TestImage img(4, 3);
  // Top-left corner pixel (x 0, z at the top) and bottom-right (x max, z min).
  const std::vector<Point> pts = {at(0, 300), at(400, 0)};
  REQUIRE(draw(pts, unit_map(4, 3), 10, img).is_ok());
  const int want[3][4] = {{10, 10, 0, 0}, {10, 0, 0, 10}, {0, 0, 10, 10}};
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) CHECK(img.at(x, y) == want[y][x]);
}

TEST_CASE("raster: overlaps add and saturate at 255") {
  TestImage img(3, 3);
  std::vector<Point> pts(7, at(150, 150));  // centre pixel, 7 x 34 = 238
  REQUIRE(draw(pts, unit_map(3, 3), 34, img).is_ok());
  CHECK(img.at(1, 1) == 238);
  CHECK(img.at(0, 1) == 238);
  pts.push_back(at(150, 150));  // 8 x 34 = 272 -> 255
  REQUIRE(draw(pts, unit_map(3, 3), 34, img).is_ok());
  CHECK(img.at(1, 1) == 255);
  CHECK(img.at(0, 0) == 0);
  // A neighbour's cross adds to the edge of this one.
  pts = {at(50, 150), at(150, 150)};
  REQUIRE(draw(pts, unit_map(3, 3), 100, img).is_ok());
  CHECK(img.at(0, 1) == 200);
  CHECK(img.at(1, 1) == 200);
  CHECK(img.at(2, 1) == 100);
  CHECK(img.at(0, 0) == 100);
  CHECK(img.at(1, 0) == 100);
}

TEST_CASE("raster: 1x1 image, points outside, colour 0") {
  TestImage one(1, 1, 7);
  RasterStats st;
  const std::vector<Point> pts = {at(50, 50), at(-1, 50), at(50, 101), at(100, 100), at(0, 0)};
  REQUIRE(draw(pts, unit_map(1, 1), 60, one, &st).is_ok());
  CHECK(one.at(0, 0) == 180);  // three inside points (both ends of the CR included)
  CHECK(st.drawn == 3);
  CHECK(st.outside == 2);
  REQUIRE(draw(pts, unit_map(1, 1), 0, one, &st).is_ok());
  CHECK(one.at(0, 0) == 0);
}

TEST_CASE("raster: bad arguments are refused and leave the image alone") {
  TestImage img(4, 4, 9);
  const std::vector<Point> pts = {at(10, 10)};
  CHECK(draw(pts, unit_map(5, 4), 34, img).code() == StatusCode::kInvalidArgument);  // size differs
  RasterMap bad = unit_map(4, 4);
  bad.x_max_mm = bad.x_min_mm;
  CHECK(draw(pts, bad, 34, img).code() == StatusCode::kInvalidArgument);
  ImageView none{};
  CHECK_FALSE(raster_points(Span<const Point>(pts.data(), 1), unit_map(4, 4), 34, none).is_ok());
  CHECK(img.at(0, 0) == 9);
  // Empty point list: a cleared image.
  REQUIRE(raster_points(Span<const Point>(), unit_map(4, 4), 34, img.view()).is_ok());
  CHECK(img.at(3, 3) == 0);
}

TEST_CASE("raster: the largest image the limits allow") {
  TestImage img(static_cast<int>(kMaxImageWidth), static_cast<int>(kMaxImageHeight));
  const RasterMap m{-12500, 12500, -1700, 2300, static_cast<std::uint16_t>(kMaxImageWidth),
                    static_cast<std::uint16_t>(kMaxImageHeight)};
  const std::vector<Point> pts = {at(12500, -1700), at(-12500, 2300)};
  REQUIRE(draw(pts, m, 34, img).is_ok());
  CHECK(img.at(static_cast<int>(kMaxImageWidth) - 1, static_cast<int>(kMaxImageHeight) - 1) == 34);
  CHECK(img.at(0, 0) == 34);
}

TEST_CASE("raster: agrees with a per-pixel hit count at odd sizes") {
  std::mt19937 rng(5);
  for (int it = 0; it < 40; ++it) {
    const std::uint16_t w = static_cast<std::uint16_t>(1 + rng() % 60), h = static_cast<std::uint16_t>(1 + rng() % 60);
    const RasterMap m{-3000 - static_cast<int>(rng() % 500), 2000 + static_cast<int>(rng() % 5000), -1700, 2300 + static_cast<int>(rng() % 999), w, h};
    const std::uint8_t colour = static_cast<std::uint8_t>(rng() % 256);
    std::vector<Point> pts;
    for (int i = 0; i < 200; ++i) pts.push_back(at(-4000 + static_cast<int>(rng() % 12000), -2000 + static_cast<int>(rng() % 5000)));
    // The extent's edges and one mm past them (the far edges map onto the last pixel).
    for (int dx : {-1, 0, 1})
      for (int dz : {-1, 0, 1}) {
        pts.push_back(at(m.x_max_mm + dx, m.z_max_mm + dz));
        pts.push_back(at(m.x_min_mm + dx, m.z_min_mm + dz));
        pts.push_back(at(m.x_max_mm + dx, m.z_min_mm + dz));
        pts.push_back(at(m.x_min_mm + dx, (m.z_min_mm + m.z_max_mm) / 2 + dz));
      }
    TestImage img(w, h);
    REQUIRE(draw(pts, m, colour, img).is_ok());
    std::vector<int> hits(static_cast<std::size_t>(w) * h, 0);
    for (const auto& p : pts) {
      Pixel px{};
      if (!map_point(m, p.x_mm, p.z_mm, &px)) continue;
      const int dc[5] = {0, -1, 1, 0, 0}, dr[5] = {0, 0, 0, -1, 1};
      for (int k = 0; k < 5; ++k) {
        const int c = px.col + dc[k], r = px.row + dr[k];
        if (c >= 0 && r >= 0 && c < w && r < h) ++hits[static_cast<std::size_t>(r) * w + c];
      }
    }
    int bad = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) bad += img.at(x, y) != std::min(255, hits[static_cast<std::size_t>(y) * w + x] * colour);
    CHECK(bad == 0);
  }
}

TEST_CASE("raster: golden images (an independent double-precision mapping)") {
  const auto cases = lxg::testing::load_golden("raster.gold");
  REQUIRE(cases.size() >= 10);
  for (const auto& c : cases) {
    INFO(c.name);
    REQUIRE(c.params.size() == 7);
    const RasterMap m{c.params[0], c.params[1], c.params[2], c.params[3],
                      static_cast<std::uint16_t>(c.params[4]), static_cast<std::uint16_t>(c.params[5])};
    std::vector<Point> pts;
    for (const auto& p : c.points) pts.push_back(at(p.x_mm, p.z_mm));
    TestImage img(m.width, m.height);
    REQUIRE(draw(pts, m, static_cast<std::uint8_t>(c.params[6]), img).is_ok());
    CHECK(lxg::testing::count_diff(img, TestImage(c.images.at(0))) == 0);
  }
}
