// Foreground: see include/lxguard/scene/foreground.h for the contract.
#include "lxguard/scene/foreground.h"

namespace lxg {

const Foreground& ForegroundStage::run(Span<const Point> cr_points, const RangeGate* gate,
                                       const ForegroundParams& params, const RasterMap& map) {
  Foreground& r = result_;
  r = Foreground{};
  r.gated = gate != nullptr && gate->valid();
  r.objects = small_object_rule_behind(params.objects, r.gated);
  if (!r.gated) {
    r.points = cr_points;
    return r;
  }
  const Span<const Point> in = cr_points.first(kMaxFramePoints);
  r.overflow_points = static_cast<std::uint32_t>(cr_points.size() - in.size());
  const std::size_t n = gate->filter(in, points_);
  const std::size_t kept = drop_isolated(points_, n, params.isolated, isolated_marks_);
  r.gated_points = static_cast<std::uint32_t>(in.size() - n);
  r.isolated_points = static_cast<std::uint32_t>(n - kept);
  r.points = Span<const Point>(points_, kept);
  if (r.objects.small_size_mm > 0) {
    // The clusters need firing order (neighbours near in the array): before the partition.
    clusters_.find(r.points, *gate, ClusterParams{r.objects, params.isolated}, map);
    r.clusters = &clusters_.boxes();
    r.evidence = Span<const Point>(points_, gate->partition_deep(points_, kept, r.objects.small_depth_mm));
  }
  return r;
}

}  // namespace lxg
