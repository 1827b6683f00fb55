// Foreground: see include/lxguard/scene/foreground.h for the contract.
#include "lxguard/scene/foreground.h"

namespace lxg {

const Foreground& ForegroundStage::run(Span<const Point> cr_points, Span<Point> work, const RangeGate* gate,
                                       const ForegroundParams& params, const RasterMap& map) {
  Foreground& r = result_;
  r = Foreground{};
  r.gated = gate != nullptr && gate->valid();
  r.objects = small_object_rule_behind(params.objects, r.gated);
  if (!r.gated) {
    r.points = cr_points;
    return r;
  }
  const std::size_t cap = work.size() < kMaxFramePoints ? work.size() : kMaxFramePoints;
  const Span<const Point> in = cr_points.first(cap);
  r.overflow_points = static_cast<std::uint32_t>(cr_points.size() - in.size());
  Point* const out = work.data();  // (filter() keeps each point at or before its index: in place is fine)
  const std::size_t n = gate->filter(in, out);
  const std::size_t kept = drop_isolated(out, n, params.isolated, isolated_marks_);
  r.gated_points = static_cast<std::uint32_t>(in.size() - n);
  r.isolated_points = static_cast<std::uint32_t>(n - kept);
  r.points = Span<const Point>(out, kept);
  if (params.segments.enabled && params.clusters) {  // firing order: before the partition
    segmenter_.run(r.points, params.segments, gate);
    r.segments = &segmenter_.segments();
    r.segments_overflow = segmenter_.overflow();
  }
  if (r.objects.small_size_mm > 0) {
    // The clusters need firing order (neighbours near in the array): before the partition.
    if (params.clusters) {
      clusters_.find(r.points, *gate, ClusterParams{r.objects, params.isolated}, map);
      r.clusters = &clusters_.boxes();
    }
    r.evidence = Span<const Point>(out, gate->partition_deep(out, kept, r.objects.small_depth_mm));
  }
  return r;
}

}  // namespace lxg
