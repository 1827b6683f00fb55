// Objects: see include/lxguard/scene/objects.h for the contract.
#include "lxguard/scene/objects.h"

#include <bit>
#include <cstring>
#include <limits>
#include <type_traits>

#include "lxguard/base/fixed.h"
#include "lxguard/image/pixel_mapper.h"

namespace lxg {
namespace {

// One bit per kept object: which boxes cover a given column (or row).
static_assert(kMaxObjects <= 64, "objects: box masks hold at most 64 objects");
using BoxMask = std::conditional_t<(kMaxObjects <= 32), std::uint32_t, std::uint64_t>;

// ceil(a / b) for a >= 0, b > 0.
constexpr std::int64_t div_ceil(std::int64_t a, std::int64_t b) { return (a + b - 1) / b; }

// The mm range whose points map_point sends into pixel columns [c0, c0 + n) (or rows): the
// exact inverse of map_point's floor, with the last pixel also holding the far edge.
struct Range {
  std::int32_t lo;
  std::int32_t hi;
};
Range columns_mm(const RasterMap& m, std::uint32_t c0, std::uint32_t n) {
  const std::int64_t span = std::int64_t{m.x_max_mm} - m.x_min_mm;
  const std::int64_t lo = m.x_min_mm + div_ceil(std::int64_t{c0} * span, m.width);
  std::int64_t hi = c0 + n >= m.width ? m.x_max_mm
                                      : m.x_min_mm + div_ceil(std::int64_t{c0 + n} * span, m.width) - 1;
  if (hi < lo) hi = lo;  // only when the map has more pixels than mm
  return {static_cast<std::int32_t>(lo), static_cast<std::int32_t>(hi)};
}
Range rows_mm(const RasterMap& m, std::uint32_t r0, std::uint32_t n) {
  const std::int64_t span = std::int64_t{m.z_max_mm} - m.z_min_mm;
  const std::int64_t hi = m.z_max_mm - div_ceil(std::int64_t{r0} * span, m.height);
  std::int64_t lo = r0 + n >= m.height ? m.z_min_mm
                                       : m.z_max_mm - div_ceil(std::int64_t{r0 + n} * span, m.height) + 1;
  if (lo > hi) lo = hi;
  return {static_cast<std::int32_t>(lo), static_cast<std::int32_t>(hi)};
}

// Per-box running sums while the points are scanned.
struct Accumulator {
  std::int32_t min[3];
  std::int32_t max[3];
  std::int64_t sum[3];  // 131072 points x 2^31 mm fits easily
  std::uint32_t points;
  void reset() {
    for (int a = 0; a < 3; ++a) {
      min[a] = std::numeric_limits<std::int32_t>::max();
      max[a] = std::numeric_limits<std::int32_t>::min();
      sum[a] = 0;
    }
    points = 0;
  }
  template <typename P>
  void add(const P& p) {
    const std::int32_t v[3] = {p.x_mm, p.y_mm, p.z_mm};
    for (int j = 0; j < 3; ++j) {
      if (v[j] < min[j]) min[j] = v[j];
      if (v[j] > max[j]) max[j] = v[j];
      sum[j] += v[j];
    }
    ++points;
  }
};

// Which boxes cover each column and row: toggle a box's bit where it starts and one past where
// it ends, then a running XOR leaves the bit set exactly over the box.
struct BoxMasks {
  BoxMask col[kMaxImageWidth + 1];
  BoxMask row[kMaxImageHeight + 1];
  template <typename BoxOf>
  BoxMasks(const RasterMap& map, std::size_t n, const BoxOf& box_of) : col{}, row{} {
    for (std::size_t k = 0; k < n; ++k) {
      const Object& o = box_of(k);
      const BoxMask bit = BoxMask{1} << k;
      col[o.box_x] ^= bit;
      col[o.box_x + o.box_w] ^= bit;
      row[o.box_y] ^= bit;
      row[o.box_y + o.box_h] ^= bit;
    }
    for (std::size_t c = 1; c < map.width; ++c) col[c] ^= col[c - 1];
    for (std::size_t r = 1; r < map.height; ++r) row[r] ^= row[r - 1];
  }
};

// The one pass over the points: each point's pixel (map_point's) goes to the boxes holding it,
// acc[k] for box k. The mapping is a template parameter so that the hot loop holds no fallback.
template <typename P, typename MaskOf>
void scan_with(Span<const P> points, Accumulator* acc, const MaskOf& mask_of) {
  for (const P& p : points) {
    BoxMask mask = mask_of(p);
    if (mask == 0) continue;  // the common case: a point in no box
    do {
      const int k = std::countr_zero(mask);
      mask &= mask - 1;
      acc[k].add(p);
    } while (mask != 0);
  }
}
template <typename P>
void scan_points(Span<const P> points, const RasterMap& map, const BoxMasks& m, Accumulator* acc) {
  const PixelMapper mapper(map);  // map_point's results without its 64-bit divisions
  if (mapper.fast()) {
    // Column first: most points lie in no box's columns and skip the row entirely.
    scan_with(points, acc, [&](const P& p) -> BoxMask {
      const std::int32_t col = mapper.col_fast(p.x_mm);
      if (col < 0) return 0;
      const BoxMask c = m.col[col];
      if (c == 0) return 0;
      const std::int32_t row = mapper.row_fast(p.z_mm);
      return row < 0 ? 0 : c & m.row[row];
    });
  } else {
    scan_with(points, acc, [&](const P& p) -> BoxMask {
      Pixel px;
      return map_point(map, p.x_mm, p.z_mm, &px) ? m.col[px.col] & m.row[px.row] : 0;
    });
  }
}

Object object_of(const Component& c, std::size_t i) {
  Object o;
  o.box_x = c.x;
  o.box_y = c.y;
  o.box_w = c.w;
  o.box_h = c.h;
  o.component = static_cast<std::uint16_t>(i < 0xFFFF ? i : 0xFFFF);
  return o;
}

// The small candidates (components the area rule does not keep) that the evidence backs, in
// input order, into *out; at most kMaxObjects are judged, the rest count as dropped objects.
void small_objects(Span<const Component> components, Span<const Point> evidence, const RasterMap& map,
                   const ObjectParams& params, ObjectList* out) {
  Object cand[kMaxObjects];
  std::size_t n = 0;
  for (std::size_t i = 0; i < components.size(); ++i) {
    if (component_kept(components[i], params)) continue;
    if (n == kMaxObjects) {
      out->add_dropped(1);  // unjudged: it may be an obstacle, so the frame is not reported clear
      continue;
    }
    cand[n++] = object_of(components[i], i);
  }
  if (n == 0) return;
  const BoxMasks masks(map, n, [&](std::size_t k) -> const Object& { return cand[k]; });
  Accumulator acc[kMaxObjects];
  for (std::size_t k = 0; k < n; ++k) acc[k].reset();
  scan_points(evidence, map, masks, acc);
  for (std::size_t k = 0; k < n; ++k) {
    const Accumulator& a = acc[k];
    bool wide = false;  // in x, y or z
    for (int j = 0; j < 3; ++j) wide = wide || std::int64_t{a.max[j]} - a.min[j] >= params.small_size_mm;
    const bool backed = a.points >= params.small_points && wide;
    if (backed) out->push_back(cand[k]).ignore();
  }
}

}  // namespace

const char* area_measure_name(AreaMeasure measure) {
  switch (measure) {
    case AreaMeasure::kContour: return "contour";
    case AreaMeasure::kPixels: return "pixels";
    case AreaMeasure::kBox: return "box";
  }
  return "unknown";
}

bool parse_area_measure(const char* name, AreaMeasure* out) {
  if (name == nullptr) return false;
  for (AreaMeasure m : {AreaMeasure::kContour, AreaMeasure::kPixels, AreaMeasure::kBox}) {
    if (std::strcmp(name, area_measure_name(m)) == 0) {
      *out = m;
      return true;
    }
  }
  return false;
}

Status validate(const ObjectParams& p) {
  if (p.small_size_mm > kMaxSmallSizeMm)
    return Status(StatusCode::kInvalidArgument, "detect.small_size_mm: must be 0..5000");
  if (p.small_points == 0)
    return Status(StatusCode::kInvalidArgument, "detect.small_points: must be 1..255");
  if (p.small_depth_mm > kMaxSmallSizeMm)
    return Status(StatusCode::kInvalidArgument, "detect.small_depth_mm: must be 0..5000");
  static_assert(kMaxSmallSizeMm == 5000, "update the message above");
  return Status::ok();
}

std::uint64_t area_x2(const Component& c, AreaMeasure measure) {
  switch (measure) {
    case AreaMeasure::kContour: return c.area_x2;
    case AreaMeasure::kPixels: return 2 * std::uint64_t{c.pixels};
    case AreaMeasure::kBox: return 2 * std::uint64_t{c.w} * c.h;
  }
  return UINT64_MAX;  // an unknown measure keeps everything rather than hiding an obstacle
}

bool component_kept(const Component& c, const ObjectParams& params) {
  return area_x2(c, params.area_measure) > 2 * std::uint64_t{params.min_area};
}

namespace {

// One body for both point forms (the boxes read x, y and z alike).
template <typename P>
Status measure_objects_of(Span<const Component> components, Span<const P> points, const RasterMap& map,
                          const ObjectParams& params, ObjectList* out, Span<const Point> evidence) {
  out->clear();
  if (!map.valid()) return Status(StatusCode::kInvalidArgument, "objects: invalid raster map");
  if (map.width > kMaxImageWidth || map.height > kMaxImageHeight)
    return Status(StatusCode::kInvalidArgument, "objects: raster map larger than kMaxImage*");
  for (const Component& c : components) {
    if (c.w == 0 || c.h == 0 || std::uint32_t{c.x} + c.w > map.width ||
        std::uint32_t{c.y} + c.h > map.height)
      return Status(StatusCode::kInvalidArgument, "objects: component box outside the image");
  }

  // The small objects first (into *out, to be merged): the evidence backs them or not.
  ObjectList small;
  if (params.small_size_mm > 0) small_objects(components, evidence, map, params, &small);
  // Area-kept and small objects, in input order; whatever does not fit counts as dropped.
  out->add_dropped(small.dropped());
  std::size_t si = 0;
  for (std::size_t i = 0; i < components.size(); ++i) {
    if (si < small.size() && small[si].component == i) {
      out->push_back(small[si++]).ignore();  // a refusal is counted in out->dropped()
    } else if (component_kept(components[i], params)) {
      out->push_back(object_of(components[i], i)).ignore();
    }
  }
  const std::size_t n = out->size();

  Accumulator acc[kMaxObjects];
  for (std::size_t k = 0; k < n; ++k) acc[k].reset();
  if (n > 0) {
    const BoxMasks masks(map, n, [&](std::size_t k) -> const Object& { return (*out)[k]; });
    scan_points(points, map, masks, acc);
  }

  for (std::size_t k = 0; k < n; ++k) {
    Object& o = (*out)[k];
    const Accumulator& a = acc[k];
    o.points = a.points;
    if (o.points > 0) {
      for (int j = 0; j < 3; ++j) {
        o.bbox_mm[static_cast<std::size_t>(j)] = a.min[j];
        o.bbox_mm[static_cast<std::size_t>(j + 3)] = a.max[j];
        o.centroid_mm[static_cast<std::size_t>(j)] =
            static_cast<std::int32_t>(div_round(a.sum[j], o.points));
      }
    } else {
      const Range x = columns_mm(map, o.box_x, o.box_w);
      const Range z = rows_mm(map, o.box_y, o.box_h);
      o.bbox_mm = {x.lo, 0, z.lo, x.hi, 0, z.hi};
      o.centroid_mm = {static_cast<std::int32_t>(div_round(std::int64_t{x.lo} + x.hi, 2)), 0,
                       static_cast<std::int32_t>(div_round(std::int64_t{z.lo} + z.hi, 2))};
    }
    for (std::size_t j = 0; j < 3; ++j) {
      // Extents of int32 coordinates can exceed int32; saturate rather than wrap.
      const std::int64_t e = std::int64_t{o.bbox_mm[j + 3]} - o.bbox_mm[j];
      o.size_mm[j] = e > std::numeric_limits<std::int32_t>::max()
                         ? std::numeric_limits<std::int32_t>::max()
                         : static_cast<std::int32_t>(e);
    }
  }

  if (out->dropped() > 0)
    return Status(StatusCode::kResourceExhausted, "objects: more kept components than kMaxObjects");
  return Status::ok();
}

}  // namespace

Status measure_objects(Span<const Component> components, Span<const Point> points,
                       const RasterMap& map, const ObjectParams& params, ObjectList* out,
                       Span<const Point> evidence) {
  return measure_objects_of(components, points, map, params, out, evidence);
}
Status measure_objects(Span<const Component> components, Span<const XyzPoint> points,
                       const RasterMap& map, const ObjectParams& params, ObjectList* out) {
  return measure_objects_of(components, points, map, params, out, Span<const Point>{});
}

}  // namespace lxg
