// How much of the stored model's static scene one sweep still shows: the node's check of a
// stored model against its first sweeps (node.h), so that a sensor knocked out of aim, or a
// model made at another site, is a FAULT and never a silent false clear.
//
// Two measures, after the Pipeline has processed the sweep with the model:
//   range gate (learned mode with a gate): of the CR points whose ray has a static range (in its
//     own azimuth bin or a neighbour, where the firing phase moves a surface between sweeps),
//     those within the gate's margin of it. A car in front of the static scene only adds points
//     that are nearer; a sensor that moved sees other ranges along nearly every ray.
//   image (no gate): of the pixels the background lights above the threshold, those the sweep
//     left inside their band. A moved sensor shifts the whole image.
// The sweep must also show enough of the scene at all: at least kSceneMinPoints points with a
// static range (gate), or kSceneMinPixels lit background pixels (image); a sensor looking at the
// sky, or a model that holds almost nothing, fails.
#pragma once

#include <cstdint>

#include "lxguard/app/pipeline.h"

namespace lxg {

inline constexpr std::uint32_t kSceneMinPoints = 200;
inline constexpr std::uint32_t kSceneMinPixels = 50;

struct SceneMatch {
  bool by_range = false;      // the range-gate measure (else the image's)
  std::uint32_t expected = 0; // points with a static range / lit background pixels
  std::uint32_t matched = 0;  // of those, the ones where the scene is as the model has it
  // Two parts of one sweep (its points seen in parts): one measure.
  SceneMatch& operator+=(const SceneMatch& o) {
    by_range = by_range || o.by_range;
    expected += o.expected;
    matched += o.matched;
    return *this;
  }
  std::uint32_t pct() const { return expected ? static_cast<std::uint32_t>(std::uint64_t{matched} * 100u / expected) : 0; }
  // The sweep shows the model's scene: enough of it, and at least min_pct of it.
  bool matches(std::uint32_t min_pct) const {
    return expected >= (by_range ? kSceneMinPoints : kSceneMinPixels) && pct() >= min_pct;
  }
};

// The range-gate measure of one sweep's CR points, every one: the Pipeline filters a gated
// frame's in place, so the caller measures them as they pass (Pipeline::set_cr_points_observer).
SceneMatch scene_match_range(const RangeGate& gate, Span<const Point> cr_points);
// The measure of the Pipeline's last processed frame (it must have had a model: has_background()):
// with a range gate `range_measure` (scene_match_range of that frame's CR points), else the image's.
SceneMatch scene_match(const Pipeline& pipeline, const SceneMatch& range_measure);

}  // namespace lxg
