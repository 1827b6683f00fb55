// Clusters: see include/lxguard/scene/clusters.h for the contract.

#include "lxguard/scene/clusters.h"

#include <limits>

#include "lxguard/base/union_find.h"

namespace lxg {

// The pixel box of an mm box (clamped to the map: every point of a CR lies in it).
Component pixel_box_of(const RasterMap& m, std::int32_t x0, std::int32_t x1, std::int32_t z0, std::int32_t z1) {
  const auto clamp = [](std::int32_t v, std::int32_t lo, std::int32_t hi) { return v < lo ? lo : v > hi ? hi : v; };
  Pixel a{0, 0}, b{0, 0};  // (clamped into the map: map_point sets both)
  map_point(m, clamp(x0, m.x_min_mm, m.x_max_mm), clamp(z1, m.z_min_mm, m.z_max_mm), &a);  // top-left
  map_point(m, clamp(x1, m.x_min_mm, m.x_max_mm), clamp(z0, m.z_min_mm, m.z_max_mm), &b);  // bottom-right
  Component c;
  c.x = a.col;
  c.y = a.row;
  c.w = static_cast<std::uint16_t>(b.col - a.col + 1);
  c.h = static_cast<std::uint16_t>(b.row - a.row + 1);
  return c;  // pixels and area 0: under any min area
}

bool boxes_meet(const Component& a, const Component& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

namespace {

// Grows a to the bounding box of a and b.
void unite(Component* a, const Component& b) {
  const std::uint16_t x1 = static_cast<std::uint16_t>(a->x + a->w > b.x + b.w ? a->x + a->w : b.x + b.w);
  const std::uint16_t y1 = static_cast<std::uint16_t>(a->y + a->h > b.y + b.h ? a->y + a->h : b.y + b.h);
  a->x = a->x < b.x ? a->x : b.x;
  a->y = a->y < b.y ? a->y : b.y;
  a->w = static_cast<std::uint16_t>(x1 - a->x);
  a->h = static_cast<std::uint16_t>(y1 - a->y);
}

}  // namespace

std::uint16_t ClusterFinder::root(std::uint16_t i) { return union_find_root(parent_, i); }

void ClusterFinder::find(Span<const Point> points, const RangeGate& gate, const ClusterParams& params,
                         const RasterMap& map) {
  static_assert(kMaxClusterPoints <= 65536, "parent_ holds 16-bit indices");
  static_assert(kMaxFramePoints - 1 <= std::numeric_limits<ClusterPointIndex>::max(), "index_ holds any frame point");
  clustered_ = skipped_ = 0;
  boxes_.clear();
  if (params.rule.small_size_mm == 0 || !map.valid()) return;
  std::size_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!gate.deep(points[i], params.rule.small_depth_mm)) continue;
    // (A frame's points are at most kMaxFramePoints, which index_ holds; a longer span's tail is skipped.)
    if (n == kMaxClusterPoints || i > std::numeric_limits<ClusterPointIndex>::max()) {
      ++skipped_;
      continue;
    }
    index_[n] = static_cast<ClusterPointIndex>(i);
    parent_[n] = static_cast<std::uint16_t>(n);
    ++n;
  }
  clustered_ = static_cast<std::uint32_t>(n);
  // Link each deep point to the deep ones ahead of it in the azimuth window (firing order).
  const std::uint32_t gap = params.link.max_gap_cdeg;
  for (std::size_t i = 0; i < n; ++i) {
    const Point& p = points[index_[i]];
    for (std::size_t j = i + 1; j < n; ++j) {
      const Point& q = points[index_[j]];
      const std::uint32_t ahead = forward_cdeg(p.azimuth_cdeg, q.azimuth_cdeg);
      if (ahead > gap && ahead < 18000u) break;
      if (ahead > gap || !backs_up(p, q, params.link)) continue;
      const std::uint16_t a = root(static_cast<std::uint16_t>(i)), b = root(static_cast<std::uint16_t>(j));
      if (a != b) parent_[a > b ? a : b] = a < b ? a : b;  // the root is the earliest point
    }
  }
  for (std::size_t i = 0; i < n; ++i) count_[i] = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t r = root(static_cast<std::uint16_t>(i));
    const Point& p = points[index_[i]];
    if (count_[r] == 0) {
      x_min_[r] = x_max_[r] = p.x_mm;
      y_min_[r] = y_max_[r] = p.y_mm;
      z_min_[r] = z_max_[r] = p.z_mm;
    } else {
      if (p.x_mm < x_min_[r]) x_min_[r] = p.x_mm;
      if (p.x_mm > x_max_[r]) x_max_[r] = p.x_mm;
      if (p.y_mm < y_min_[r]) y_min_[r] = p.y_mm;
      if (p.y_mm > y_max_[r]) y_max_[r] = p.y_mm;
      if (p.z_mm < z_min_[r]) z_min_[r] = p.z_mm;
      if (p.z_mm > z_max_[r]) z_max_[r] = p.z_mm;
    }
    ++count_[r];
  }
  for (std::size_t r = 0; r < n; ++r) {
    if (parent_[r] != r || count_[r] < params.rule.small_points) continue;
    const bool wide = std::int64_t{x_max_[r]} - x_min_[r] >= params.rule.small_size_mm ||
                      std::int64_t{y_max_[r]} - y_min_[r] >= params.rule.small_size_mm ||
                      std::int64_t{z_max_[r]} - z_min_[r] >= params.rule.small_size_mm;
    if (!wide) continue;
    boxes_.push_back(pixel_box_of(map, x_min_[r], x_max_[r], z_min_[r], z_max_[r])).ignore();  // (counted)
  }
}

std::size_t append_clusters(const ComponentList& clusters, ComponentList* components) {
  const std::size_t image = components->size();
  std::size_t appended = 0;
  for (const Component& c : clusters) {
    bool seen = false;
    for (std::size_t k = 0; k < image && !seen; ++k) seen = boxes_meet(c, (*components)[k]);
    if (seen) continue;  // the image chain has it: its component is judged instead
    // Objects are measured from the points inside their pixel box (objects.h), so two clusters
    // whose boxes meet (one target split in 3D by a gap in azimuth, or two targets one pixel
    // apart) would be measured from the same points and reported twice with one box: they are
    // one box, the first one's, grown; the union may meet later ones, which fold into it too.
    std::size_t into = components->size();
    for (std::size_t k = image; k < components->size() && into == components->size(); ++k)
      if (boxes_meet(c, (*components)[k])) into = k;
    if (into == components->size()) {
      if (components->push_back(c).is_ok()) ++appended;
      continue;
    }
    unite(&(*components)[into], c);
    for (std::size_t k = image; k < components->size();) {
      if (k == into || !boxes_meet((*components)[into], (*components)[k])) {
        ++k;
        continue;
      }
      unite(&(*components)[into], (*components)[k]);
      for (std::size_t m = k + 1; m < components->size(); ++m) (*components)[m - 1] = (*components)[m];
      components->pop_back();
      --appended;
      if (k < into) --into;  // (it moved down one)
      k = image;             // the grown box may meet one already passed
    }
  }
  components->add_dropped(clusters.dropped());
  return appended;
}

}  // namespace lxg
