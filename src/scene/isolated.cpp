#include "lxguard/scene/isolated.h"

namespace lxg {

Status validate(const IsolatedParams& p) {
  if (p.max_gap_cdeg < 1 || p.max_gap_cdeg > 1000)
    return Status(StatusCode::kInvalidArgument, "background.isolated_gap_cdeg: must be 1..1000");
  if (p.range_tolerance_mm > 10000)
    return Status(StatusCode::kInvalidArgument, "background.isolated_range_mm: must be 0..10000");
  if (p.range_tolerance_pct > 50)
    return Status(StatusCode::kInvalidArgument, "background.isolated_range_pct: must be 0..50");
  return Status::ok();
}

// Symmetric: the tolerance is the farther point's (it grows with range), so p backs up q
// exactly when q backs up p, and a point found by a neighbour's search need not search again.
bool backs_up(const Point& p, const Point& q, const IsolatedParams& prm) {
  const int dr = static_cast<int>(elevation_rank(p.laser)) - static_cast<int>(elevation_rank(q.laser));
  if (dr < -1 || dr > 1) return false;
  const std::uint32_t d = p.distance_mm > q.distance_mm ? p.distance_mm - q.distance_mm
                                                        : q.distance_mm - p.distance_mm;
  const std::uint32_t far_mm = p.distance_mm > q.distance_mm ? p.distance_mm : q.distance_mm;
  const std::uint32_t pct_mm = far_mm / 100u * prm.range_tolerance_pct;
  return d <= (pct_mm > prm.range_tolerance_mm ? pct_mm : prm.range_tolerance_mm);
}

// The scratch's bit of point i (isolated.h isolated_mark_words).
static inline bool marked(const std::uint32_t* marks, std::size_t i) { return (marks[i >> 5] >> (i & 31u)) & 1u; }
static inline void mark(std::uint32_t* marks, std::size_t i) { marks[i >> 5] |= 1u << (i & 31u); }

std::size_t drop_isolated(Point* points, std::size_t count, const IsolatedParams& params,
                          std::uint32_t* marks) {
  if (!params.enabled) return count;
  const std::size_t words = isolated_mark_words(count);
  for (std::size_t w = 0; w < words; ++w) marks[w] = 0;
  const std::uint32_t gap = params.max_gap_cdeg;
  for (std::size_t i = 0; i < count; ++i) {
    if (marked(marks, i)) continue;  // already backed up by an earlier point (the relation is symmetric)
    const Point& p = points[i];
    // Points are in firing order, so azimuth only moves forward along the array (modulo the
    // turn): walk each way until the window is left. A forward distance of more than half a
    // turn means "behind" (the array holds one FoV window, less than a turn).
    bool found = false;
    for (std::size_t j = i + 1; j < count && !found; ++j) {
      const std::uint32_t ahead = forward_cdeg(p.azimuth_cdeg, points[j].azimuth_cdeg);
      if (ahead > gap && ahead < 18000u) break;
      if (ahead <= gap && backs_up(p, points[j], params)) {
        mark(marks, j);  // j is backed up by p too
        found = true;
      }
    }
    for (std::size_t j = i; j-- > 0 && !found;) {
      const std::uint32_t behind = forward_cdeg(points[j].azimuth_cdeg, p.azimuth_cdeg);
      if (behind > gap && behind < 18000u) break;
      if (behind <= gap && backs_up(p, points[j], params)) found = true;
    }
    if (found) mark(marks, i);
  }
  // Kept points in order, a word of marks at a time (most of a sparse frame's words are 0).
  std::size_t kept = 0;
  for (std::size_t w = 0; w < words; ++w)
    for (std::uint32_t bits = marks[w]; bits != 0; bits &= bits - 1u)
      points[kept++] = points[w * 32u + static_cast<std::size_t>(__builtin_ctz(bits))];
  return kept;
}

}  // namespace lxg
