#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/scene/objects.h"

using namespace lxg;

namespace {

Component comp(std::uint16_t x, std::uint16_t y, std::uint16_t w, std::uint16_t h,
               std::uint32_t area_x2 = 1'000'000, std::uint32_t pixels = 1'000'000) {
  Component c;
  c.x = x;
  c.y = y;
  c.w = w;
  c.h = h;
  c.area_x2 = area_x2;
  c.pixels = pixels;
  return c;
}

Point pt(std::int32_t x, std::int32_t y, std::int32_t z) {
  Point p;
  p.x_mm = x;
  p.y_mm = y;
  p.z_mm = z;
  return p;
}

// Keeps everything with a positive area (tests about measurement, not about the filter).
// The paper's area rule alone (the small-object rule off): what the area tests are about.
ObjectParams area_rule(std::uint32_t min_area, AreaMeasure measure = AreaMeasure::kContour) {
  ObjectParams p;
  p.min_area = min_area;
  p.area_measure = measure;
  p.small_size_mm = 0;
  return p;
}
ObjectParams keep_all() { return area_rule(0, AreaMeasure::kContour); }

// Centre of pixel (col, row) in mm under map m: a point that certainly maps there.
Point pixel_centre(const RasterMap& m, int col, int row, std::int32_t y) {
  const double sx = double(m.x_max_mm - m.x_min_mm) / m.width;
  const double sz = double(m.z_max_mm - m.z_min_mm) / m.height;
  return pt(static_cast<std::int32_t>(std::floor(m.x_min_mm + (col + 0.5) * sx)), y,
            static_cast<std::int32_t>(std::ceil(m.z_max_mm - (row + 0.5) * sz)));
}

std::uint32_t lcg(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return s >> 8;
}

}  // namespace

TEST_CASE("objects: area measure names round-trip") {
  for (AreaMeasure m : {AreaMeasure::kContour, AreaMeasure::kPixels, AreaMeasure::kBox}) {
    AreaMeasure parsed = AreaMeasure::kBox;
    REQUIRE(parse_area_measure(area_measure_name(m), &parsed));
    CHECK(parsed == m);
  }
  AreaMeasure keep = AreaMeasure::kPixels;
  CHECK_FALSE(parse_area_measure("Contour", &keep));
  CHECK_FALSE(parse_area_measure("", &keep));
  CHECK_FALSE(parse_area_measure(nullptr, &keep));
  CHECK(keep == AreaMeasure::kPixels);
}

TEST_CASE("objects: each area measure keeps only areas above the limit") {
  const ObjectParams contour = area_rule(1100, AreaMeasure::kContour);
  CHECK_FALSE(component_kept(comp(0, 0, 200, 200, 2200, 40000), contour));  // area 1100.0
  CHECK(component_kept(comp(0, 0, 200, 200, 2201, 0), contour));            // area 1100.5
  CHECK(component_kept(comp(0, 0, 200, 200, 2202, 0), contour));            // area 1101
  CHECK_FALSE(component_kept(comp(0, 0, 1, 1, 0, 1), area_rule(0, AreaMeasure::kContour)));

  const ObjectParams pixels = area_rule(1100, AreaMeasure::kPixels);
  CHECK_FALSE(component_kept(comp(0, 0, 200, 200, 1'000'000, 1100), pixels));
  CHECK(component_kept(comp(0, 0, 200, 200, 0, 1101), pixels));

  const ObjectParams box = area_rule(1100, AreaMeasure::kBox);
  CHECK_FALSE(component_kept(comp(0, 0, 44, 25, 1'000'000, 1'000'000), box));  // 1100
  CHECK(component_kept(comp(0, 0, 3, 367, 0, 0), box));                        // 1101

  // A huge limit must not overflow the doubled contour comparison.
  CHECK_FALSE(component_kept(comp(0, 0, 1, 1, 0xFFFFFFFFu, 0), area_rule(0xFFFFFFFFu)));
}

TEST_CASE("objects: measure_objects applies each measure at the boundary") {
  const RasterMap map;  // 160 x 160
  const Point points[] = {pixel_centre(map, 5, 5, 4000)};
  // Limit 1199: box 11 x 109 = 1199 is not kept, 30 x 40 = 1200 is.
  const Component cs[] = {
      comp(0, 0, 11, 109, 2398, 1199),   // contour 1199, pixels 1199, box 1199: never kept
      comp(20, 0, 30, 40, 2400, 1200),   // 1200 by every measure: always kept
      comp(60, 0, 30, 40, 2398, 1200),   // kept by pixels and box only
      comp(100, 0, 30, 40, 2400, 1199),  // kept by contour and box only
      comp(0, 120, 11, 109 - 80, 2400, 1200),  // box 319: kept by contour and pixels only
  };
  ObjectList out;
  auto kept = [&](AreaMeasure m) {
    REQUIRE(measure_objects(cs, points, map, area_rule(1199, m), &out).is_ok());
    std::vector<int> idx;
    for (const Object& o : out) idx.push_back(o.component);
    return idx;
  };
  CHECK(kept(AreaMeasure::kContour) == std::vector<int>{1, 3, 4});
  CHECK(kept(AreaMeasure::kPixels) == std::vector<int>{1, 2, 4});
  CHECK(kept(AreaMeasure::kBox) == std::vector<int>{1, 2, 3});
}

TEST_CASE("objects: extents, size, centroid and count of the points in a box") {
  const RasterMap map;  // 156.25 mm per column, 25 mm per row
  const Component cs[] = {comp(10, 20, 5, 4)};
  std::vector<Point> pts = {
      pixel_centre(map, 10, 20, 5000), pixel_centre(map, 14, 23, 6100),
      pixel_centre(map, 12, 21, 5800),
      pixel_centre(map, 9, 21, 5000),   // one column left of the box: outside
      pixel_centre(map, 12, 24, 5000),  // one row below: outside
      pt(20000, 5000, 0),               // outside the map altogether
  };
  ObjectList out;
  REQUIRE(measure_objects(cs, {pts.data(), pts.size()}, map, keep_all(), &out).is_ok());
  REQUIRE(out.size() == 1);
  const Object& o = out[0];
  CHECK(o.points == 3);
  CHECK(o.box_x == 10);
  CHECK(o.box_y == 20);
  CHECK(o.box_w == 5);
  CHECK(o.box_h == 4);
  const std::int32_t xs[] = {pts[0].x_mm, pts[1].x_mm, pts[2].x_mm};
  const std::int32_t zs[] = {pts[0].z_mm, pts[1].z_mm, pts[2].z_mm};
  CHECK(o.bbox_mm[0] == xs[0]);
  CHECK(o.bbox_mm[3] == xs[1]);
  CHECK(o.bbox_mm[1] == 5000);
  CHECK(o.bbox_mm[4] == 6100);
  CHECK(o.bbox_mm[2] == zs[1]);  // lowest row index is highest z
  CHECK(o.bbox_mm[5] == zs[0]);
  CHECK(o.size_mm[0] == xs[1] - xs[0]);
  CHECK(o.size_mm[1] == 1100);
  CHECK(o.size_mm[2] == zs[0] - zs[1]);
  CHECK(o.centroid_mm[1] == 5633);  // 16900 / 3 = 5633.33
  CHECK(o.centroid_mm[0] == std::lround((xs[0] + xs[1] + xs[2]) / 3.0));
}

TEST_CASE("objects: centroids round half away from zero on both signs") {
  const RasterMap map{-10000, 10000, -10000, 10000, 1, 1};  // one pixel: every point inside
  const Component cs[] = {comp(0, 0, 1, 1)};
  const Point neg[] = {pt(-1, -3, -5), pt(-2, -4, -6)};
  const Point pos[] = {pt(1, 3, 5), pt(2, 4, 6)};
  ObjectList out;
  REQUIRE(measure_objects(cs, neg, map, keep_all(), &out).is_ok());
  CHECK(out[0].centroid_mm == std::array<std::int32_t, 3>{-2, -4, -6});
  REQUIRE(measure_objects(cs, pos, map, keep_all(), &out).is_ok());
  CHECK(out[0].centroid_mm == std::array<std::int32_t, 3>{2, 4, 6});
}

TEST_CASE("objects: a point inside overlapping boxes counts for each") {
  const RasterMap map;
  const Component cs[] = {comp(10, 10, 20, 20), comp(20, 20, 20, 20), comp(0, 0, 160, 160)};
  const Point pts[] = {pixel_centre(map, 25, 25, 1000),   // in all three
                       pixel_centre(map, 12, 12, 2000),   // first and third
                       pixel_centre(map, 35, 35, 3000),   // second and third
                       pixel_centre(map, 100, 100, 4000)};  // third only
  ObjectList out;
  REQUIRE(measure_objects(cs, pts, map, keep_all(), &out).is_ok());
  REQUIRE(out.size() == 3);
  CHECK(out[0].points == 2);
  CHECK(out[1].points == 2);
  CHECK(out[2].points == 4);
  CHECK(out[0].bbox_mm[1] == 1000);
  CHECK(out[0].bbox_mm[4] == 2000);
  CHECK(out[1].bbox_mm[1] == 1000);
  CHECK(out[1].bbox_mm[4] == 3000);
  CHECK(out[2].centroid_mm[1] == 2500);
}

TEST_CASE("objects: a kept box without points is reported with its pixel extent in mm") {
  const RasterMap maps[] = {RasterMap{}, RasterMap{-12500, 12500, -1700, 2300, 173, 151},
                            RasterMap{-3, 4, -5, 6, 7, 11}};
  for (const RasterMap& m : maps) {
    const std::uint16_t bx = static_cast<std::uint16_t>(m.width / 3);
    const std::uint16_t by = static_cast<std::uint16_t>(m.height / 4);
    const Component cs[] = {comp(bx, by, 2, 3), comp(0, 0, m.width, m.height)};
    const Point far_point[] = {pixel_centre(m, m.width - 1, m.height - 1, 7)};
    ObjectList out;
    REQUIRE(measure_objects(cs, far_point, m, keep_all(), &out).is_ok());
    REQUIRE(out.size() == 2);
    const Object& o = out[0];
    CHECK(o.points == 0);
    CHECK(o.bbox_mm[1] == 0);
    CHECK(o.bbox_mm[4] == 0);
    CHECK(o.size_mm[1] == 0);
    // The x and z ranges are exactly the mm values that map into the box's pixels.
    Pixel p{};
    for (std::int32_t x : {o.bbox_mm[0], o.bbox_mm[3]}) {
      for (std::int32_t z : {o.bbox_mm[2], o.bbox_mm[5]}) {
        REQUIRE(map_point(m, x, z, &p));
        CHECK(p.col >= bx);
        CHECK(p.col < bx + 2);
        CHECK(p.row >= by);
        CHECK(p.row < by + 3);
      }
    }
    REQUIRE(map_point(m, o.bbox_mm[0] - 1, o.bbox_mm[2], &p));
    CHECK(p.col == bx - 1);
    REQUIRE(map_point(m, o.bbox_mm[3] + 1, o.bbox_mm[2], &p));
    CHECK(p.col == bx + 2);
    REQUIRE(map_point(m, o.bbox_mm[0], o.bbox_mm[5] + 1, &p));
    CHECK(p.row == by - 1);
    REQUIRE(map_point(m, o.bbox_mm[0], o.bbox_mm[2] - 1, &p));
    CHECK(p.row == by + 3);
    CHECK(o.centroid_mm[0] == std::lround((o.bbox_mm[0] + o.bbox_mm[3]) / 2.0));
    // The whole-image box spans the whole map and holds the point.
    CHECK(out[1].points == 1);
  }
  // A whole-image box without points spans the map's full x and z extent.
  const RasterMap m;
  const Component all[] = {comp(0, 0, 160, 160)};
  ObjectList out;
  REQUIRE(measure_objects(all, Span<const Point>(), m, keep_all(), &out).is_ok());
  CHECK(out[0].bbox_mm == std::array<std::int32_t, 6>{-12500, 0, -1700, 12500, 0, 2300});
  CHECK(out[0].size_mm == std::array<std::int32_t, 3>{25000, 0, 4000});
  CHECK(out[0].centroid_mm == std::array<std::int32_t, 3>{0, 0, 300});
}

TEST_CASE("objects: more kept components than capacity are counted, in input order") {
  const RasterMap map;
  std::vector<Component> cs;
  for (int i = 0; i < 60; ++i) {
    // Every third one is too small to keep.
    cs.push_back(comp(static_cast<std::uint16_t>(i * 2), static_cast<std::uint16_t>(i), 3, 3,
                      i % 3 == 2 ? 0 : 8));
  }
  ObjectList out;
  const Status s = measure_objects({cs.data(), cs.size()}, Span<const Point>(), map,
                                   area_rule(3, AreaMeasure::kContour), &out);
  CHECK(s.code() == StatusCode::kResourceExhausted);
  REQUIRE(out.size() == kMaxObjects);
  CHECK(out.dropped() == 40 - kMaxObjects);  // 40 of the 60 are kept
  int expected = 0;
  for (const Object& o : out) {
    if (expected % 3 == 2) ++expected;
    CHECK(o.component == expected);
    ++expected;
  }
  // The next call starts afresh.
  REQUIRE(measure_objects(Span<const Component>(cs.data(), 2), Span<const Point>(), map,
                          area_rule(3, AreaMeasure::kContour), &out)
              .is_ok());
  CHECK(out.size() == 2);
  CHECK(out.dropped() == 0);
}

TEST_CASE("objects: bad boxes and maps are refused with nothing measured") {
  const RasterMap map;
  ObjectList out;
  const Point pts[] = {pt(0, 0, 0)};
  const Component ok_box = comp(0, 0, 160, 160);
  const Component bad[] = {comp(150, 0, 11, 1), comp(0, 159, 1, 2), comp(3, 3, 0, 4),
                           comp(3, 3, 4, 0), comp(160, 0, 1, 1)};
  for (const Component& b : bad) {
    const Component cs[] = {ok_box, b};
    const Status s = measure_objects(cs, pts, map, keep_all(), &out);
    CHECK(s.code() == StatusCode::kInvalidArgument);
    CHECK(out.empty());
  }
  RasterMap inverted = map;
  inverted.x_max_mm = inverted.x_min_mm;
  const Component cs[] = {ok_box};
  CHECK(measure_objects(cs, pts, inverted, keep_all(), &out).code() == StatusCode::kInvalidArgument);
  RasterMap too_wide = map;
  too_wide.width = static_cast<std::uint16_t>(kMaxImageWidth + 1);
  CHECK(measure_objects(cs, pts, too_wide, keep_all(), &out).code() == StatusCode::kInvalidArgument);
  // The largest allowed image works, with boxes touching the far edges.
  RasterMap biggest = map;
  biggest.width = kMaxImageWidth;
  biggest.height = kMaxImageHeight;
  const Component edge[] = {comp(kMaxImageWidth - 1, kMaxImageHeight - 1, 1, 1)};
  const Point corner[] = {pt(map.x_max_mm, 1, map.z_min_mm)};
  REQUIRE(measure_objects(edge, corner, biggest, keep_all(), &out).is_ok());
  CHECK(out[0].points == 1);
}

TEST_CASE("objects: agrees with a naive per-box reference on random scenes") {
  std::uint32_t seed = 12345;
  const RasterMap maps[] = {RasterMap{}, RasterMap{-12500, 12500, -1700, 2300, 173, 151},
                            RasterMap{-2000, 3001, 100, 907, 17, 255},
                            // span x width over 2^32: measure_objects falls back to map_point
                            RasterMap{-8'000'000, 8'500'000, -1700, 2300, 256, 160}};
  for (const RasterMap& m : maps) {
    for (int trial = 0; trial < 40; ++trial) {
      std::vector<Component> cs;
      const int nc = static_cast<int>(lcg(seed) % 40);
      for (int i = 0; i < nc; ++i) {
        const std::uint16_t x = static_cast<std::uint16_t>(lcg(seed) % m.width);
        const std::uint16_t y = static_cast<std::uint16_t>(lcg(seed) % m.height);
        const std::uint16_t w = static_cast<std::uint16_t>(1 + lcg(seed) % (m.width - x));
        const std::uint16_t h = static_cast<std::uint16_t>(1 + lcg(seed) % (m.height - y));
        const std::uint32_t area_x2 = lcg(seed) % 3000;  // separate statements: a fixed order
        const std::uint32_t pixels = lcg(seed) % 3000;
        cs.push_back(comp(x, y, w, h, area_x2, pixels));
      }
      std::vector<Point> pts;
      const int np = static_cast<int>(lcg(seed) % 2000);
      for (int i = 0; i < np; ++i) {
        // Mostly inside the map, a few outside in x or z.
        const std::int32_t x = m.x_min_mm - 50 + static_cast<std::int32_t>(lcg(seed) % (m.x_max_mm - m.x_min_mm + 101));
        const std::int32_t z = m.z_min_mm - 50 + static_cast<std::int32_t>(lcg(seed) % (m.z_max_mm - m.z_min_mm + 101));
        const std::int32_t y = -20000 + static_cast<std::int32_t>(lcg(seed) % 40001);
        pts.push_back(pt(x, y, z));
      }
      const ObjectParams params = area_rule(1000, static_cast<AreaMeasure>(trial % 3));
      ObjectList out;
      const Status s = measure_objects({cs.data(), cs.size()}, {pts.data(), pts.size()}, m, params, &out);
      REQUIRE((s.is_ok() || s.code() == StatusCode::kResourceExhausted));

      // Reference: filter, then for each box scan all points with the real-valued mapping.
      std::size_t k = 0;
      std::uint32_t dropped = 0;
      for (std::size_t i = 0; i < cs.size(); ++i) {
        const Component& c = cs[i];
        const double area = params.area_measure == AreaMeasure::kContour ? c.area_x2 / 2.0
                            : params.area_measure == AreaMeasure::kPixels ? double(c.pixels)
                                                                          : double(c.w) * c.h;
        if (!(area > params.min_area)) continue;
        if (k == kMaxObjects) {
          ++dropped;
          continue;
        }
        const Object& o = out[k++];
        REQUIRE(o.component == i);
        std::uint32_t n = 0;
        double sum[3] = {0, 0, 0};
        std::int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX};
        std::int32_t hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
        for (const Point& p : pts) {
          if (p.x_mm < m.x_min_mm || p.x_mm > m.x_max_mm || p.z_mm < m.z_min_mm || p.z_mm > m.z_max_mm) continue;
          const double col = std::min(std::floor((p.x_mm - m.x_min_mm) * double(m.width) / (m.x_max_mm - m.x_min_mm)), m.width - 1.0);
          const double row = std::min(std::floor((m.z_max_mm - p.z_mm) * double(m.height) / (m.z_max_mm - m.z_min_mm)), m.height - 1.0);
          if (col < c.x || col >= c.x + c.w || row < c.y || row >= c.y + c.h) continue;
          ++n;
          const std::int32_t v[3] = {p.x_mm, p.y_mm, p.z_mm};
          for (int a = 0; a < 3; ++a) {
            sum[a] += v[a];
            lo[a] = std::min(lo[a], v[a]);
            hi[a] = std::max(hi[a], v[a]);
          }
        }
        REQUIRE(o.points == n);
        if (n == 0) continue;
        for (int a = 0; a < 3; ++a) {
          CHECK(o.bbox_mm[a] == lo[a]);
          CHECK(o.bbox_mm[a + 3] == hi[a]);
          CHECK(o.size_mm[a] == hi[a] - lo[a]);
          CHECK(o.centroid_mm[a] == std::lround(sum[a] / n));  // lround: half away from zero
        }
      }
      REQUIRE(out.size() == k);
      CHECK(out.dropped() == dropped);
    }
  }
}

namespace {

// The small-object rule's scene: a default map (the paper's CR, 160 x 160), component 0 big
// (kept by area), 1 and 2 small (area 600 px^2, under the 1100 limit) with 3 points each.
ObjectParams small_rule() {
  ObjectParams p;  // min_area 1100, contour
  p.small_size_mm = 100;
  p.small_points = 3;
  return p;
}

}  // namespace

TEST_CASE("objects: a component under the min area is kept when its evidence backs it") {
  const RasterMap map;
  const std::vector<Component> cs = {comp(10, 10, 40, 40, 2 * 1500), comp(80, 80, 20, 20, 2 * 600),
                                     comp(120, 20, 20, 20, 2 * 600)};
  // Three points 0.3 m apart in x inside component 1's box (pixels 85..95 are 1.72 m wide);
  // three points within 20 mm inside component 2's.
  std::vector<Point> pts;
  for (int i = 0; i < 3; ++i) pts.push_back(pixel_centre(map, 88, 90, 8000 + 10 * i));
  pts[1].x_mm += 150;
  pts[2].x_mm += 300;
  for (int i = 0; i < 3; ++i) {
    Point p = pixel_centre(map, 130, 30, 6000);
    p.x_mm += 10 * i;
    pts.push_back(p);
  }
  const Span<const Point> all(pts.data(), pts.size());
  ObjectList out;

  // The paper's rule alone (small_size_mm 0): component 0 only.
  ObjectParams paper;
  paper.small_size_mm = 0;
  REQUIRE(measure_objects({cs.data(), cs.size()}, all, map, paper, &out, all).is_ok());
  REQUIRE(out.size() == 1);
  CHECK(out[0].component == 0);

  // With the rule: 1 is backed (3 points spanning 300 mm), 2 is not (20 mm).
  REQUIRE(measure_objects({cs.data(), cs.size()}, all, map, small_rule(), &out, all).is_ok());
  REQUIRE(out.size() == 2);
  CHECK(out[0].component == 0);
  CHECK(out[1].component == 1);
  CHECK(out[1].points == 3);
  CHECK(out[1].size_mm[0] == 300);
  CHECK(out[0].points == 0);  // (component 0's box holds none of the points)

  // The span may be in z instead of x.
  std::vector<Point> tall = pts;
  tall[1].x_mm -= 150;
  tall[2].x_mm -= 300;
  tall[2].z_mm -= 100;
  REQUIRE(measure_objects({cs.data(), cs.size()}, {tall.data(), tall.size()}, map, small_rule(), &out,
                          {tall.data(), tall.size()})
              .is_ok());
  REQUIRE(out.size() == 2);
  CHECK(out[1].size_mm[2] == 100);
  tall[2].z_mm += 1;  // 99 mm: not enough
  REQUIRE(measure_objects({cs.data(), cs.size()}, {tall.data(), tall.size()}, map, small_rule(), &out,
                          {tall.data(), tall.size()})
              .is_ok());
  CHECK(out.size() == 1);

  // Or in depth (y) only: a cyclist seen end-on.
  std::vector<Point> deep = pts;
  for (int i = 0; i < 3; ++i) {
    deep[static_cast<std::size_t>(i)] = pixel_centre(map, 88, 90, 8000 + 150 * i);
  }
  REQUIRE(measure_objects({cs.data(), cs.size()}, {deep.data(), deep.size()}, map, small_rule(), &out,
                          {deep.data(), deep.size()})
              .is_ok());
  REQUIRE(out.size() == 2);
  CHECK(out[1].size_mm[0] == 0);
  CHECK(out[1].size_mm[1] == 300);

  // Two points are not enough, however far apart.
  ObjectParams four = small_rule();
  four.small_points = 4;
  REQUIRE(measure_objects({cs.data(), cs.size()}, all, map, four, &out, all).is_ok());
  CHECK(out.size() == 1);

  // Only the evidence speaks: the same points measured, but none of them evidence.
  REQUIRE(measure_objects({cs.data(), cs.size()}, all, map, small_rule(), &out, Span<const Point>()).is_ok());
  CHECK(out.size() == 1);
  // Evidence of two of the three points: not backed; the object, when kept, is measured from all.
  REQUIRE(measure_objects({cs.data(), cs.size()}, all, map, small_rule(), &out, Span<const Point>(pts.data(), 2))
              .is_ok());
  CHECK(out.size() == 1);
  ObjectParams two = small_rule();
  two.small_points = 2;
  REQUIRE(measure_objects({cs.data(), cs.size()}, all, map, two, &out, Span<const Point>(pts.data(), 2)).is_ok());
  REQUIRE(out.size() == 2);
  CHECK(out[1].points == 3);          // measured from every point in the box
  CHECK(out[1].size_mm[0] == 300);
}

TEST_CASE("objects: small objects keep input order among the kept; overflow is counted, not hidden") {
  const RasterMap map;
  // 40 components along the diagonal, 4 x 4 px each; even ones kept by area, odd ones small
  // with 3 points 120 mm apart (evidence).
  std::vector<Component> cs;
  std::vector<Point> pts;
  for (int i = 0; i < 40; ++i) {
    const auto at = static_cast<std::uint16_t>(i * 4);
    cs.push_back(comp(at, at, 4, 4, i % 2 == 0 ? 2 * 2000 : 2 * 9));
    if (i % 2 == 1)
      for (int k = 0; k < 3; ++k) {
        Point p = pixel_centre(map, at + 1, at + 1, 5000);
        p.x_mm += 60 * k;
        pts.push_back(p);
      }
  }
  ObjectList out;
  const Span<const Point> all(pts.data(), pts.size());
  // 20 kept by area + 20 small = 40 > 32: the first 32 in input order, 8 dropped.
  const Status s = measure_objects({cs.data(), cs.size()}, all, map, small_rule(), &out, all);
  CHECK(s.code() == StatusCode::kResourceExhausted);
  REQUIRE(out.size() == kMaxObjects);
  CHECK(out.dropped() == 8);
  for (std::size_t k = 0; k < out.size(); ++k) CHECK(out[k].component == k);
  // A few components only: the small ones between the big ones, in order.
  REQUIRE(measure_objects(Span<const Component>(cs.data(), 5), all, map, small_rule(), &out, all).is_ok());
  REQUIRE(out.size() == 5);
  for (std::size_t k = 0; k < 5; ++k) CHECK(out[k].component == k);

  // More small candidates than can be judged: the unjudged ones count as dropped objects (the
  // frame is not reported clear on their account).
  std::vector<Component> many;
  for (int i = 0; i < 40; ++i)
    many.push_back(comp(static_cast<std::uint16_t>(i * 4), static_cast<std::uint16_t>(i * 4), 4, 4, 2 * 9));
  REQUIRE(measure_objects({many.data(), many.size()}, Span<const Point>(), map, small_rule(), &out,
                          Span<const Point>())
              .code() == StatusCode::kResourceExhausted);
  CHECK(out.size() == 0);
  CHECK(out.dropped() == 40 - kMaxObjects);
}

TEST_CASE("objects: the small-object rule's settings are validated with their names") {
  ObjectParams p;
  CHECK(validate(p).is_ok());
  p.small_size_mm = kMaxSmallSizeMm + 1;
  CHECK(std::string(validate(p).reason()) == "detect.small_size_mm: must be 0..5000");
  p.small_size_mm = 100;
  p.small_points = 0;
  CHECK(std::string(validate(p).reason()) == "detect.small_points: must be 1..255");
}
