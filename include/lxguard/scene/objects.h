// Objects: the 3D measurements of each kept component (REFERENCE.md section 4).
//
// A component is kept when its area, by the selected measure, EXCEEDS params.min_area (strictly
// greater, as the paper's "area exceeds the min box limit"):
//   kContour  contourArea (OpenCV-compatible, default): area_x2 > 2 * min_area
//   kPixels   foreground pixel count:                  pixels  > min_area
//   kBox      bounding-box area:                       w * h   > min_area
// For each kept component, the CR points whose pixel (map_point, the rasteriser's own mapping)
// lies inside its box give bbox_mm, size_mm, centroid_mm and the count. Boxes may overlap: a
// point inside two boxes counts for both.
//
// A kept box with no point inside (the difference image also lights up where background points
// have vanished, e.g. the shadow of something that blocks the view) is still an object, since
// something changed there: points == 0, x and z extents are the whole mm range the box's pixels
// cover (inverse of map_point), y is unknown and reported as 0 (bbox y 0..0, length 0,
// centroid y 0). Consumers tell the two cases apart by `points`.
//
// Small objects (params.small_size_mm > 0): the paper's area limit is what loses a 0.3 m object
// or a person lying end-on (a blob dilated 13 times is at least 676 px^2, and such a target's is
// hardly more). Behind the range gate (range_gate.h) the points can speak for a component: one
// whose area does not exceed min_area is still kept when at least small_points `evidence`
// points lie inside its box and span at least small_size_mm in x, y or z (a cyclist seen
// end-on spans decimetres in depth only). The Pipeline's evidence is the foreground points
// that lie at least detect.small_depth_mm in front of their ray's static surface
// (RangeGate::deep): what leaks through the gate from static clutter (a dark or grazing
// surface whose range wanders between sweeps) lies just in front of it, while a 0.3 m object
// on the ground stands metres in front of the ground its rays would otherwise reach. Where the
// points are not foreground points (golden mode: every CR point) the caller turns the rule
// off (0). Components of area 0 from clusters.h (3D groups the image missed) come this way.
// At most kMaxObjects candidates are judged; one more counts in out->dropped() unjudged (it
// may be an obstacle). Objects are then measured from `points`, as the area-kept ones.
//
// Order: kept components in the order of the input span (ccl's documented order), so the
// output is deterministic. At most kMaxObjects are kept; later kept components are counted in
// out->dropped() and the call returns kResourceExhausted with the first kMaxObjects measured.
//
// Cost: one pass over the components, one over the image width and height (per-column and
// per-row bitmasks of the boxes covering them, built with a toggle-and-prefix-XOR), and one
// pass over the points with map_point's exact pixels (through PixelMapper, pixel_mapper.h):
// a point in no box's columns costs its column and one load (~25 ARM instructions), a point
// inside boxes its row too and the sums. Measured under qemu-arm: 5000 points with 3 boxes
// over half the columns, ~235k instructions.
#pragma once

#include <array>
#include <cstdint>

#include "lxguard/image/component.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/point.h"
#include "lxguard/image/raster_map.h"
#include "lxguard/base/span.h"
#include "lxguard/base/static_vector.h"
#include "lxguard/base/status.h"

namespace lxg {

enum class AreaMeasure : std::uint8_t { kContour = 0, kPixels = 1, kBox = 2 };

// "contour", "pixels", "box" (the config file's detect.area_measure values).
const char* area_measure_name(AreaMeasure measure);
// Parses one of the names above (exact, lower case); false leaves *out unchanged.
bool parse_area_measure(const char* name, AreaMeasure* out);

struct ObjectParams {
  std::uint32_t min_area = 1100;                 // px^2 (paper: 1100); kept when area > this
  AreaMeasure area_measure = AreaMeasure::kContour;
  // The small-object rule (above), the one home of its settings and defaults (config.h and the
  // front end, foreground.h, take them from here). Not the paper's: its min area alone loses a
  // 0.3 m object. It needs foreground points as evidence, so it acts behind a range gate only
  // (small_object_rule_behind()).
  std::uint16_t small_size_mm = 60;   // the least x, y or z span; 0 turns the rule off
  std::uint8_t small_points = 3;      // the least number of evidence points, 1..255
  std::uint16_t small_depth_mm = 500; // evidence: at least this far in front of the static scene
};
inline constexpr std::uint16_t kMaxSmallSizeMm = 5000;
// Names the field as the config spells it ("detect.small_size_mm: ...").
Status validate(const ObjectParams& params);

struct Object {
  // Box in pixels (the component's bounding rectangle): top-left column, row, width, height.
  std::uint16_t box_x = 0;
  std::uint16_t box_y = 0;
  std::uint16_t box_w = 0;
  std::uint16_t box_h = 0;
  std::uint16_t component = 0;  // index of the component in the input span
  std::uint32_t points = 0;     // CR points inside the box (0: see the header comment)
  std::array<std::int32_t, 6> bbox_mm{};      // x_min, y_min, z_min, x_max, y_max, z_max
  std::array<std::int32_t, 3> size_mm{};      // width (x), length (y), height (z) extents
  std::array<std::int32_t, 3> centroid_mm{};  // mean of the points, rounded half away from 0
};

using ObjectList = StaticVector<Object, kMaxObjects>;

// Whether p lies in o's 3D box (bounds included): an object's returns among the foreground.
inline bool in_object_box(const Point& p, const Object& o) {
  return p.x_mm >= o.bbox_mm[0] && p.x_mm <= o.bbox_mm[3] && p.y_mm >= o.bbox_mm[1] && p.y_mm <= o.bbox_mm[4] &&
         p.z_mm >= o.bbox_mm[2] && p.z_mm <= o.bbox_mm[5];
}

// True when the component's area by params.area_measure exceeds params.min_area (the small-object
// rule needs the points: measure_objects applies it).
bool component_kept(const Component& c, const ObjectParams& params);
// Twice the component's area by `measure` (contour areas are half-integers): what
// component_kept compares with 2 x min_area, and what calibration reports as the largest.
std::uint64_t area_x2(const Component& c, AreaMeasure measure);

// Measures the kept components into *out (cleared first).
// Returns kInvalidArgument for an invalid map, a map larger than kMaxImageWidth x
// kMaxImageHeight, or a component box that is empty or leaves the map's image (nothing is
// measured then); kResourceExhausted when more than kMaxObjects components were kept (the
// first kMaxObjects are measured, out->dropped() counts the rest); ok otherwise.
// `evidence` is what the small-object rule asks (empty: it keeps nothing); the Pipeline passes
// the foreground points that lie deep in front of the static scene (RangeGate::partition_deep).
Status measure_objects(Span<const Component> components, Span<const Point> points,
                       const RasterMap& map, const ObjectParams& params, ObjectList* out,
                       Span<const Point> evidence = {});
// The same over XyzPoints (a frame packed to x, y, z, which has no gate and so no evidence:
// pipeline.h).
Status measure_objects(Span<const Component> components, Span<const XyzPoint> points,
                       const RasterMap& map, const ObjectParams& params, ObjectList* out);

}  // namespace lxg
