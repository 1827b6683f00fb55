// Segments (segments.h): the angle criterion, segmentation of the range image in firing order,
// and the objects made from the segments under the XZ chain's kept boxes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "lxguard/scene/isolated.h"
#include "lxguard/scene/segments.h"
#include "tests/support/ray_point.h"

using namespace lxg;

namespace {

OwnedSegmenter g_seg;

// A return of laser `laser` at azimuth `az` (cdeg) and `range`; coordinates laid out so that
// 1 cdeg of azimuth is 1.4 mm in x (8 m out) and each elevation rank 280 mm in z.
Point ret(std::uint8_t laser, std::uint16_t az, std::uint32_t range) {
  Point p = lxgtest::ray_point(laser, az, range);
  p.x_mm = static_cast<std::int32_t>(az) * 14 / 10;
  p.y_mm = static_cast<std::int32_t>(range);
  p.z_mm = elevation_rank(laser) * 280 - 2000;
  return p;
}

// The laser id of an elevation rank (the inverse of elevation_rank).
std::uint8_t laser_at_rank(int r) { return static_cast<std::uint8_t>(r < 8 ? 2 * r : 2 * (r - 8) + 1); }

// A surface seen by the lasers of elevation ranks [lo, hi] between azimuths a0 and a1 every 20 cdeg, appended in
// firing order to *frame, which must be sorted afterwards by firing (sort_firing).
void surface(std::vector<Point>* frame, std::uint16_t a0, std::uint16_t a1, std::uint8_t lo, std::uint8_t hi,
             std::uint32_t range) {
  for (std::uint16_t a = a0; a <= a1; a = static_cast<std::uint16_t>(a + 20))
    for (int r = lo; r <= hi; ++r) frame->push_back(ret(laser_at_rank(r), a, range));
}
void sort_firing(std::vector<Point>* f) {
  std::stable_sort(f->begin(), f->end(), [](const Point& a, const Point& b) {
    return a.azimuth_cdeg != b.azimuth_cdeg ? a.azimuth_cdeg < b.azimuth_cdeg : a.laser < b.laser;
  });
}

Span<const Point> span(const std::vector<Point>& v) { return Span<const Point>(v.data(), v.size()); }

}  // namespace

TEST_CASE("segments: the angle beta between neighbouring returns (Bogoslavskyi and Stachniss)") {
  const SegmentParams p;  // theta 10 deg, jump cap 400 mm
  // Along one laser, 0.2 deg apart at 10 m: beta > 10 deg up to a step of ~198 mm.
  CHECK(same_object(10000, 10000, 20, p));
  CHECK(same_object(10000, 10150, 20, p));
  CHECK_FALSE(same_object(10000, 10250, 20, p));
  CHECK_FALSE(same_object(10250, 10000, 20, p));  // symmetric
  // Between lasers 2 deg apart the angle alone allows ~2 m at 10 m; the cap keeps 400 mm.
  CHECK(same_object(10000, 10390, 200, p));
  CHECK_FALSE(same_object(10000, 10500, 200, p));
  SegmentParams loose = p;
  loose.max_jump_mm = 10000;
  CHECK(same_object(10000, 11500, 200, loose));
  CHECK_FALSE(same_object(10000, 12500, 200, loose));
  // A smaller theta links steeper surfaces.
  loose.theta_cdeg = 500;
  CHECK(same_object(10000, 10350, 20, loose));
  // Bad settings are named.
  SegmentParams bad;
  bad.theta_cdeg = 0;
  CHECK(validate(bad).reason() == std::string("segments.theta_cdeg: must be 1..8900"));
  bad = SegmentParams{};
  bad.max_gap_cdeg = 500;
  CHECK_FALSE(validate(bad).is_ok());
  CHECK(validate(SegmentParams{}).is_ok());
}

TEST_CASE("segments: side by side apart in azimuth, in line apart in range, one body one segment") {
  const SegmentParams p;
  std::vector<Point> f;
  surface(&f, 1000, 1100, 0, 15, 8000);  // a body at 8 m
  surface(&f, 1300, 1400, 0, 15, 8000);  // another, 2 deg further (the rays between were gated)
  surface(&f, 2000, 2100, 0, 9, 7000);   // in line: one at 7 m on the lower lasers ...
  surface(&f, 2000, 2100, 10, 15, 7800); // ... the one behind it seen above its head, 0.8 m back
  f.push_back(ret(3, 3000, 5000));       // a lone return: too few for a segment
  sort_firing(&f);
  g_seg.run(span(f), p);
  CHECK_FALSE(g_seg.overflow());
  REQUIRE(g_seg.segments().size() == 4);
  const Segment& a = g_seg.segments()[0];
  CHECK(a.points == 6 * 16);
  CHECK(a.bbox_mm[0] == 1400);
  CHECK(a.bbox_mm[3] == 1540);
  CHECK(a.centroid_mm[1] == 8000);
  CHECK(g_seg.segments()[1].bbox_mm[0] == 1820);
  CHECK(g_seg.segments()[2].points == 6 * 10);
  CHECK(g_seg.segments()[2].centroid_mm[1] == 7000);
  CHECK(g_seg.segments()[3].points == 6 * 6);
  CHECK(g_seg.segments()[3].centroid_mm[1] == 7800);
  // A gap of one missing firing does not cut a body; a wider one does.
  std::vector<Point> g;
  surface(&g, 1000, 1100, 0, 15, 8000);
  surface(&g, 1140, 1200, 0, 15, 8000);  // 1120 missing: 40 cdeg <= max_gap 60
  surface(&g, 1300, 1400, 0, 15, 8000);  // 1220..1280 missing: 100 cdeg
  sort_firing(&g);
  g_seg.run(span(g), p);
  CHECK(g_seg.segments().size() == 2);
}

TEST_CASE("segments: objects are the segments under the chain's kept boxes") {
  const RasterMap map;  // the paper's CR and 160 x 160 image
  const SegmentParams p;
  std::vector<Point> f;
  surface(&f, 1000, 1100, 0, 15, 8000);
  surface(&f, 1300, 1400, 0, 15, 8000);
  surface(&f, 1560, 1600, 0, 1, 8000);   // 1.6 deg on from the second one's edge: 224 mm in x, low (a leg)
  surface(&f, 5000, 5100, 0, 15, 8000);  // under no kept box
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 4);
  // One kept box over the first three (as 13 dilations would weld them), one over nothing.
  Object welded;
  welded.box_x = 0;
  welded.box_y = 0;
  welded.box_w = 100;
  welded.box_h = 160;
  welded.component = 3;
  welded.points = 999;
  Pixel px;
  REQUIRE(map_point(map, 5000 * 14 / 10, 0, &px));
  REQUIRE(px.col >= 100);  // the fourth segment lies outside it
  Object shadow;
  shadow.box_x = 150;
  shadow.box_y = 0;
  shadow.box_w = 5;
  shadow.box_h = 5;
  shadow.component = 4;
  const Object kept[] = {welded, shadow};
  ObjectList out;
  REQUIRE(g_seg.make_objects(Span<const Object>(kept, 2), map, p, &out).is_ok());
  // The first stands alone; the second and third are 224 mm apart, within merge_gap 250: one.
  REQUIRE(out.size() == 3);
  CHECK(out[0].points == 6 * 16);
  CHECK(out[0].component == 3);
  CHECK(out[0].bbox_mm[0] == 1400);
  CHECK(out[1].points == 6 * 16 + 3 * 2);
  CHECK(out[1].bbox_mm[0] == 1820);
  CHECK(out[1].bbox_mm[3] == 2240);
  CHECK(out[1].centroid_mm[1] == 8000);
  // The box with no segment stays as the chain measured it.
  CHECK(out[2].component == 4);
  CHECK(out[2].box_x == 150);
  // A smaller merge gap keeps them apart; a second box over the same segments reports none twice.
  SegmentParams apart = p;
  apart.merge_gap_mm = 100;
  const Object twice[] = {welded, welded};
  REQUIRE(g_seg.make_objects(Span<const Object>(twice, 2), map, apart, &out).is_ok());
  CHECK(out.size() == 3);
}

TEST_CASE("segments: residual returns under a kept box join its nearest object") {
  const RasterMap map;
  const SegmentParams p;  // min_points 3
  std::vector<Point> f;
  surface(&f, 1000, 1100, 0, 15, 8000);  // a segment, x 1400..1540
  surface(&f, 1300, 1300, 0, 1, 8000);   // 2 returns 280 mm beside it
  surface(&f, 2000, 2000, 0, 1, 8000);   // 2 returns 1.26 m on
  surface(&f, 2100, 2100, 5, 5, 8000);   // a single return (no link: 1 deg back)
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 1);
  Pixel lo{}, hi{}, near{}, far{};
  REQUIRE(map_point(map, 1400, 0, &lo));
  REQUIRE(map_point(map, 1540, 0, &hi));
  REQUIRE(map_point(map, 1820, 0, &near));
  REQUIRE(map_point(map, 2940, 0, &far));
  REQUIRE(near.col > hi.col);
  REQUIRE(far.col < 100);  // all of them under the wide box
  Object box;
  box.box_x = 0;
  box.box_y = 0;
  box.box_w = 100;
  box.box_h = 160;
  box.component = 2;
  ObjectList out;
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  REQUIRE(out.size() == 1);  // no object of clutter, no return lost
  CHECK(out[0].points == 6 * 16 + 5);
  CHECK(out[0].bbox_mm[0] == 1400);
  CHECK(out[0].bbox_mm[3] == 2940);
  CHECK(out[0].component == 2);
  // A box whose segment an earlier box took: its residual returns together are its object.
  Object narrow = box;
  narrow.box_x = static_cast<std::uint16_t>(lo.col);
  narrow.box_w = static_cast<std::uint16_t>(hi.col - lo.col + 1);
  narrow.component = 1;
  const Object both[] = {narrow, box};
  REQUIRE(g_seg.make_objects(Span<const Object>(both, 2), map, p, &out).is_ok());
  REQUIRE(out.size() == 2);
  CHECK(out[0].points == 6 * 16);
  CHECK(out[0].component == 1);
  CHECK(out[1].points == 5);
  CHECK(out[1].bbox_mm[0] == 1820);
  CHECK(out[1].bbox_mm[3] == 2940);
  CHECK(out[1].component == 2);
  // More residual groups than the list holds: the chain's own objects, unchanged.
  f.clear();
  for (std::uint16_t i = 0; i < kMaxSegments + 10; ++i) f.push_back(ret(0, static_cast<std::uint16_t>(i * 100), 8000));
  g_seg.run(span(f), p);
  CHECK_FALSE(g_seg.overflow());
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  REQUIRE(out.size() == 1);
  CHECK(out[0].component == 2);
  CHECK(out[0].box_w == 100);
  CHECK(out[0].points == box.points);
}

TEST_CASE("segments: a frame beyond the capacity is counted, not segmented") {
  std::vector<Point> f;
  for (std::size_t i = 0; i < kMaxSegmentPoints + 5; ++i)
    f.push_back(ret(static_cast<std::uint8_t>(i % 16), static_cast<std::uint16_t>(i / 16 * 20 % 36000), 6000));
  g_seg.run(span(f), SegmentParams{});
  CHECK(g_seg.overflow());
  CHECK(g_seg.segmented_points() == kMaxSegmentPoints);
}

TEST_CASE("segments: a static occluder's shadow is bridged, background between two bodies is not") {
  // Two parts of one body at 8 m, 1.2 deg apart in azimuth (more than max_gap_cdeg): the rays
  // between them hit a post at 6 m, a static surface the gate removed.
  std::vector<Point> f;
  surface(&f, 1000, 1100, 0, 15, 8000);
  surface(&f, 1220, 1320, 0, 15, 8000);
  sort_firing(&f);
  std::vector<std::uint16_t> table(kRangeGateCells, 0);
  for (std::size_t laser = 0; laser < kLasers; ++laser)
    for (std::uint32_t az = 1120; az < 1220; az += kRangeGateBinCdeg)
      table[laser * kRangeGateBins + az / kRangeGateBinCdeg] = range_gate_units(6000);
  RangeGate post;
  REQUIRE(post.set(Span<const std::uint16_t>(table.data(), table.size()), 300).is_ok());
  const SegmentParams p;
  g_seg.run(span(f), p, &post);
  CHECK(g_seg.segments().size() == 1);
  // The same gap with the wall at 20 m behind: two bodies side by side.
  for (std::size_t laser = 0; laser < kLasers; ++laser)
    for (std::uint32_t az = 1120; az < 1220; az += kRangeGateBinCdeg)
      table[laser * kRangeGateBins + az / kRangeGateBinCdeg] = range_gate_units(20000);
  RangeGate wall;
  REQUIRE(wall.set(Span<const std::uint16_t>(table.data(), table.size()), 300).is_ok());
  g_seg.run(span(f), p, &wall);
  CHECK(g_seg.segments().size() == 2);
  // No gate, or the rule off: not bridged either.
  g_seg.run(span(f), p);
  CHECK(g_seg.segments().size() == 2);
  SegmentParams off = p;
  off.occluded_gap_cdeg = 0;
  g_seg.run(span(f), off, &post);
  CHECK(g_seg.segments().size() == 2);
  // A shadow wider than occluded_gap_cdeg stays a cut.
  SegmentParams narrow = p;
  narrow.occluded_gap_cdeg = 100;
  g_seg.run(span(f), narrow, &post);
  CHECK(g_seg.segments().size() == 2);
  off.occluded_gap_cdeg = 201;
  CHECK(validate(off).reason() == std::string("segments.occluded_gap_cdeg: must be 0..200"));
}

namespace {

// As ret(), with 3 mm of x per cdeg (a firing every 20 cdeg is 60 mm across: a body 0.4 m wide
// is 7 firings, as at 3.4 m).
Point wide_ret(std::uint8_t laser, std::uint16_t az, std::uint32_t range) {
  Point p = ret(laser, az, range);
  p.x_mm = static_cast<std::int32_t>(az) * 3;
  return p;
}
void wide_surface(std::vector<Point>* frame, std::uint16_t a0, std::uint16_t a1, std::uint8_t lo, std::uint8_t hi,
                  std::uint32_t range) {
  for (std::uint16_t a = a0; a <= a1; a = static_cast<std::uint16_t>(a + 20))
    for (int r = lo; r <= hi; ++r) frame->push_back(wide_ret(laser_at_rank(r), a, range));
}

Object whole_image_box() {
  Object box;
  box.box_x = 0;
  box.box_y = 0;
  box.box_w = 160;
  box.box_h = 160;
  box.component = 1;
  return box;
}

}  // namespace

TEST_CASE("segments: two bodies abreast linked in the range image are split at the empty valley between them") {
  const RasterMap map;
  const SegmentParams p;  // max_gap 60 cdeg: the two below are linked by the range image
  std::vector<Point> f;
  wide_surface(&f, 1000, 1140, 0, 5, 8000);  // x 3000..3420, 1.4 m tall
  wide_surface(&f, 1200, 1340, 0, 5, 8000);  // x 3600..4020: 180 mm of no return between
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 2);
  CHECK(g_seg.segments()[0].points == 8 * 6);
  CHECK(g_seg.segments()[0].bbox_mm[3] == 3420);
  CHECK(g_seg.segments()[1].bbox_mm[0] == 3600);
  CHECK(g_seg.segments()[1].points == 8 * 6);
  // The halves of a split are never merged again (180 mm is within merge_gap 250).
  const Object box = whole_image_box();
  ObjectList out;
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  CHECK(out.size() == 2);
  // The same gap in something as low as a car's body below its windows (560 mm): one segment.
  f.clear();
  wide_surface(&f, 1000, 1140, 0, 2, 8000);
  wide_surface(&f, 1200, 1340, 0, 2, 8000);
  sort_firing(&f);
  g_seg.run(span(f), p);
  CHECK(g_seg.segments().size() == 1);
  // A continuous surface as wide: no valley, one segment.
  f.clear();
  wide_surface(&f, 1000, 1340, 0, 5, 8000);
  sort_firing(&f);
  g_seg.run(span(f), p);
  CHECK(g_seg.segments().size() == 1);
  // One side too narrow for a body (kSplitMinPieceMm): an arm held out, not a second person.
  f.clear();
  wide_surface(&f, 1000, 1340, 0, 5, 8000);
  wide_surface(&f, 1400, 1440, 0, 5, 8000);  // 120 mm wide, 180 mm on
  sort_firing(&f);
  g_seg.run(span(f), p);
  CHECK(g_seg.segments().size() == 1);
}

TEST_CASE("segments: a body joined across a static occluder's shadow on several lasers is not split again") {
  std::vector<Point> f;
  wide_surface(&f, 1000, 1140, 0, 5, 8000);
  wide_surface(&f, 1260, 1400, 0, 5, 8000);  // 120 cdeg on: beyond max_gap, a post at 6 m between
  sort_firing(&f);
  std::vector<std::uint16_t> table(kRangeGateCells, 0);
  for (std::size_t laser = 0; laser < kLasers; ++laser)
    for (std::uint32_t az = 1160; az < 1260; az += kRangeGateBinCdeg)
      table[laser * kRangeGateBins + az / kRangeGateBinCdeg] = range_gate_units(6000);
  RangeGate post;
  REQUIRE(post.set(Span<const std::uint16_t>(table.data(), table.size()), 300).is_ok());
  g_seg.run(span(f), SegmentParams{}, &post);
  CHECK(g_seg.segments().size() == 1);  // 6 lasers bridged: the post's shadow, one person
  g_seg.run(span(f), SegmentParams{});
  CHECK(g_seg.segments().size() == 2);  // (no gate: no bridge)
}

TEST_CASE("segments: two standing bodies are never merged; a vehicle's low pieces are, up to 800 mm apart") {
  const RasterMap map;
  const SegmentParams p;  // merge_gap 250
  const Object box = whole_image_box();
  ObjectList out;
  // Two bodies 1.4 m tall, 240 mm apart (max_gap cuts the range image at 80 cdeg): two objects.
  std::vector<Point> f;
  wide_surface(&f, 1000, 1140, 0, 5, 8000);
  wide_surface(&f, 1220, 1360, 0, 5, 8000);
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 2);
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  CHECK(out.size() == 2);
  // A body and a leg-high piece (560 mm) as close: one object.
  f.clear();
  wide_surface(&f, 1000, 1140, 0, 5, 8000);
  wide_surface(&f, 1220, 1260, 0, 2, 8000);
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 2);
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  CHECK(out.size() == 1);
  // A car's side 1.5 m long below its windows and a piece behind its dark wheel 600 mm on: one;
  // 900 mm on: two.
  for (const std::uint16_t gap_cdeg : {200, 300}) {
    f.clear();
    wide_surface(&f, 1000, 1500, 0, 2, 8000);  // x 3000..4500
    const auto b0 = static_cast<std::uint16_t>(1500 + gap_cdeg);
    wide_surface(&f, b0, static_cast<std::uint16_t>(b0 + 60), 0, 2, 8000);
    sort_firing(&f);
    g_seg.run(span(f), p);
    REQUIRE(g_seg.segments().size() == 2);
    REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
    CHECK(out.size() == (gap_cdeg == 200 ? 1u : 2u));
  }
}

namespace {

// A patch of returns linked in the range image (lasers of elevation ranks [lo, hi], azimuths a0..a1
// every 20 cdeg, all at 8 m), laid out in the ground plane over x0..x1, y0..y1 (x and y grow with
// the azimuth: a diagonal, whose box is that rectangle) and in z over z0..z1 (with the rank).
void patch(std::vector<Point>* frame, std::uint16_t a0, std::uint16_t a1, std::uint8_t lo, std::uint8_t hi, std::int32_t x0,
           std::int32_t x1, std::int32_t y0, std::int32_t y1, std::int32_t z0, std::int32_t z1) {
  for (std::uint16_t a = a0; a <= a1; a = static_cast<std::uint16_t>(a + 20))
    for (int r = lo; r <= hi; ++r) {
      Point p = ret(laser_at_rank(r), a, 8000);
      p.x_mm = x0 + (x1 - x0) * (a - a0) / (a1 - a0);
      p.y_mm = y0 + (y1 - y0) * (a - a0) / (a1 - a0);
      p.z_mm = hi == lo ? z0 : z0 + (z1 - z0) * (r - lo) / (hi - lo);
      frame->push_back(p);
    }
}

}  // namespace

TEST_CASE("segments: a low piece beside a cyclist joins the nearest object, and never carries it into its neighbour") {
  const RasterMap map;
  const SegmentParams p;  // merge_gap 250
  const Object box = whole_image_box();
  ObjectList out;
  // Two cyclists riding abreast (cyclists-100, frame 275): A 1.3 m long and tall; the wheel of B,
  // 520 mm beside A and touching B; then B, 330 mm beside A. The wheel is B's: two objects, one of
  // them A as it was. (Taking the wheel into A first, within a vehicle's 800 mm, widened A onto B
  // and made one object of the two riders.)
  std::vector<Point> f;
  patch(&f, 1000, 1400, 0, 5, 8200, 8650, 4400, 5700, -1600, -170);  // A
  patch(&f, 1500, 1540, 0, 1, 7660, 7700, 3900, 4220, -1700, -1360);  // B's wheel, low
  patch(&f, 1700, 2100, 0, 5, 7430, 7870, 3020, 4190, -1680, -150);  // B
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 3);
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  REQUIRE(out.size() == 2);
  CHECK(out[0].bbox_mm[0] == 8200);  // A, unwidened
  CHECK(out[0].points == 21 * 6);
  CHECK(out[1].bbox_mm[0] == 7430);  // B with its wheel
  CHECK(out[1].bbox_mm[1] == 3020);
  CHECK(out[1].points == 21 * 6 + 3 * 2);
  // A car's body 1.7 m long and a strip of its roof 390 mm across from it (stalled-car, seed 1):
  // still one object.
  f.clear();
  patch(&f, 1000, 1200, 0, 5, 6330, 7390, 3000, 4690, -1700, -620);
  patch(&f, 1300, 1340, 0, 0, 7780, 7950, 3030, 3380, -447, -447);
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 2);
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  CHECK(out.size() == 1);
  // A low piece between two long vehicle pieces joins the nearer: 300 mm from the second, 700 mm
  // from the first.
  f.clear();
  patch(&f, 1000, 1200, 0, 5, 3000, 3400, 3000, 5000, -1700, -300);  // car 1 (x 3000..3400)
  patch(&f, 1300, 1340, 0, 1, 4100, 4200, 4000, 4300, -1700, -1400);  // the piece
  patch(&f, 1500, 1700, 0, 5, 4500, 4900, 3000, 5000, -1700, -300);  // car 2 (x 4500..4900)
  sort_firing(&f);
  g_seg.run(span(f), p);
  REQUIRE(g_seg.segments().size() == 3);
  REQUIRE(g_seg.make_objects(Span<const Object>(&box, 1), map, p, &out).is_ok());
  REQUIRE(out.size() == 2);
  CHECK(out[0].bbox_mm[3] == 3400);
  CHECK(out[1].bbox_mm[0] == 4100);
}
