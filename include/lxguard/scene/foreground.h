// foreground: learned mode's front end, the one sequence from a frame's CR points to what the
// image chain rasterises and the object measurer asks. The Pipeline, `lxguard explore` and the
// bench all run it, so a change to it is made once and explore's scores equal the Pipeline's by
// construction.
//
//   CR points -> range gate filter (range_gate.h: points in front of their ray's static surface)
//             -> isolated filter (isolated.h: drop the returns nothing backs up)
//             -> segments in firing order (segments.h: one per physical target)
//             -> small-object rule on: clusters in firing order (clusters.h), then the deep
//                points moved to the front as the rule's evidence (RangeGate::partition_deep)
//
// Without a gate (golden mode, or no model yet) the foreground is every CR point, there is no
// evidence and the small-object rule is off: it needs foreground points (objects.h). That rule
// lives in small_object_rule_behind(), the one place that says it.
//
// Order: the foreground keeps firing order up to the partition, which reorders it; nothing after
// (raster, measure_objects) minds the order.
// Memory: the foreground's points are filtered into the caller's `work` span, which may be the
// CR points' own storage (the Pipeline: its one frame buffer, filtered in place); the stage owns
// the isolated filter's marks and the cluster finder (kMaxFramePoints each): make it a static
// object or a member of one.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/limits.h"
#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/image/component.h"
#include "lxguard/image/raster_map.h"
#include "lxguard/scene/clusters.h"
#include "lxguard/scene/isolated.h"
#include "lxguard/scene/objects.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/scene/segments.h"

namespace lxg {

struct ForegroundParams {
  IsolatedParams isolated;  // the filter (when enabled) and the clusters' neighbour relation
  ObjectParams objects;     // the small-object rule's fields (small_size_mm 0: off)
  // Whether to find the clusters and the segments (their scratch is free); false leaves
  // Foreground::clusters and segments null and everything else as it is (the Pipeline, while a
  // calibration holds the scratch: nothing is detected then, so neither is asked for).
  bool clusters = true;
  SegmentParams segments;   // the 3D segments (segments.h; enabled false: none)
};

// The object settings that apply to a frame: the small-object rule is off unless a range gate
// made its points foreground points.
inline ObjectParams small_object_rule_behind(ObjectParams p, bool gated) {
  if (!gated) p.small_size_mm = 0;
  return p;
}

struct Foreground {
  Span<const Point> points;    // to rasterise and measure
  Span<const Point> evidence;  // the small-object rule's (a prefix of points), empty when it is off
  const ComponentList* clusters = nullptr;  // compact 3D targets (clusters.h); null: rule off
  ObjectParams objects;        // small_object_rule_behind(params.objects, gated)
  const SegmentList* segments = nullptr;  // behind a gate with segments enabled, else null
  bool segments_overflow = false;         // more returns or segments than segments.h holds
  bool gated = false;          // a range gate filtered this frame
  std::uint32_t gated_points = 0;    // CR points the gate called static
  std::uint32_t isolated_points = 0; // foreground points the isolated filter dropped
  std::uint32_t overflow_points = 0; // CR points beyond kMaxFramePoints, not looked at
};

// Appends the frame's clusters to the image chain's components (clusters.h append_clusters:
// only those that meet none of them); returns how many.
inline std::size_t append_clusters(const Foreground& f, ComponentList* components) {
  return f.clusters != nullptr ? append_clusters(*f.clusters, components) : 0;
}

// The scratch of the cluster finder (used during run() only) and the segmenter (from run() to its
// make_objects()), apart from the stage so that the Pipeline can share it (pipeline.h).
struct ForegroundScratch {
  ClusterFinderBuffers clusters;
  SegmenterScratch segments;
};

class ForegroundStage {
 public:
  // The scratch is borrowed for the stage's life.
  explicit ForegroundStage(ForegroundScratch& scratch) : clusters_(scratch.clusters), segmenter_(scratch.segments) {}
  ForegroundStage(const ForegroundStage&) = delete;
  ForegroundStage& operator=(const ForegroundStage&) = delete;

  // One frame's front end. `gate` null (or not valid): no gate, the result refers to
  // `cr_points` (which must stay valid while it is used) and `work` is not touched. Behind a gate
  // the foreground is filtered into `work` (its start may be cr_points' own storage: filtered in
  // place, the CR points are then gone) and the result refers to it; at most
  // min(work.size(), kMaxFramePoints) points are looked at (more are counted in
  // overflow_points). The result stays valid until the next call.
  const Foreground& run(Span<const Point> cr_points, Span<Point> work, const RangeGate* gate,
                        const ForegroundParams& params, const RasterMap& map);
  const Foreground& result() const { return result_; }
  const ClusterFinder& cluster_finder() const { return clusters_; }
  Segmenter& segmenter() { return segmenter_; }

 private:
  std::uint8_t isolated_marks_[kMaxFramePoints];
  ClusterFinder clusters_;
  Segmenter segmenter_;
  Foreground result_;
};

// A front end with scratch of its own (tools and tests; the Pipeline shares it).
struct ForegroundStageStorage {
  ForegroundScratch stage_scratch;
};
class OwnedForegroundStage : private ForegroundStageStorage, public ForegroundStage {
 public:
  OwnedForegroundStage() : ForegroundStage(stage_scratch) {}
};

}  // namespace lxg
