// segments: one object per physical target, separated in 3D (learned mode, behind the range
// gate). The XZ chain decides that something is there; the objects measured, tracked and sent
// are the foreground segments under its kept boxes.
//
// Why: the XZ projection has no depth and the paper's 13 dilations weld neighbours together: a
// group of pedestrians, a pedestrian beside a car, two people whose paths cross become one
// component, whose box and centroid jump as targets join and leave it, and the tracker's IDs and
// speeds follow the jumps. In the sensor's own range image (16 lasers by azimuth) the targets
// are apart: between two people side by side lie the rays the range gate removed (background),
// and two targets in line along a ray are at different ranges.
//
// Segmentation (Bogoslavskyi and Stachniss, "Fast range image-based segmentation of sparse 3D
// laser scans for online operation", IROS 2016): two returns A and B neighbouring in the range
// image, with ranges d1 >= d2 and the angle psi between their beams, belong to one object when
//     beta = atan2(d2 sin psi, d1 - d2 cos psi) > theta
// (beta is the angle at the farther point between its beam and the line to the nearer one: a
// surface seen at a steep angle has beta near 90 deg, a jump in depth between two objects one
// near 0). Their default theta is 10 deg. Evaluated without trigonometry at run time as
// d2 sin psi > tan theta (d1 - d2 cos psi), sin and cos by their Taylor series (psi <= 4 deg here)
// in Q16. The VLP-16's lines are 2 deg apart, so between lasers the rule alone would allow a
// jump of 20 % of the range (2 m at 10 m: a person 1 m in front of another would join it); a
// cap on the range difference, max_jump_mm, bounds that.
// Neighbours: the returns come in firing order (Sweep's: time, then laser), which is the range
// image traversed column by column, so it is kept as one column: the last return of every laser.
// A return is linked to the last return of its own laser when that lies at most max_gap_cdeg
// back in azimuth (a few firings: dropouts and dark spots do not cut an object), and to the last
// returns of the lasers just above and below it in elevation (isolated.h's elevation_rank)
// within the same gap. Across a wider gap along the laser, up to occluded_gap_cdeg, the two
// returns are linked when the gap is the shadow of something static in front of them: every
// range-gate cell of that laser between them holds a static surface nearer than both returns
// (a person walking behind a post is cut in two by the post's shadow, which the gate has
// removed; two people side by side have the background, not something nearer, between them).
// Without a gate (run()'s gate null) that rule is off. A union-find over the returns gives the segments: time linear in the
// points, 16 entries of state. (A full 360 deg window is not closed at its seam.)
//
// A segment of at least min_points returns is kept; its bbox, centroid and count are summed
// while it is formed (the front end reorders the points afterwards, foreground.h).
//
// Objects (Segmenter::make_objects): for each object the XZ chain kept (objects.h), the kept
// segments whose pixel box meets its box become objects, in segment order, each segment once
// (the first box it meets takes it). Under one box, segments whose 3D boxes are at most
// merge_gap_mm apart in x and in y (any z) are one object: the range image cuts one body where
// rays pass between its parts (arms and legs at 3 m are 2 deg apart, more than any firing gap)
// and a vehicle where its windows let the rays through, while two people walking side by side
// leave a wider gap (bodies 0.45 m wide, walking 0.7 m or more apart). The residual returns under
// a box (groups under min_points) join its nearest object in plan: every return under a kept box
// ends in a reported object, so a target too thinly seen for a segment still covers its frame,
// and no object is made of clutter (make_objects says why). A kept box with no segment stays as it was (its points are
// too few to form one, or it has none: objects.h's shadow case), so every detection of the
// chain is still reported and the frame metrics cannot lose a frame. Segments under no kept box
// are dropped: the chain said nothing is there.
//
// Bodies side by side (split_bodies, issue 17): two people walking abreast 0.5 m apart (centre
// to centre) leave a gap of a few cm between their bodies, under max_gap_cdeg from 3 m out, so
// the range image links them into one segment. A segment as wide as two people and as tall as one
// (plan extent kSplitMinWidthMm..kSplitMaxWidthMm, height >= kSplitMinHeightMm) is projected on
// its principal axis in the ground plane (the covariance of its x, y) into kSplitBinMm bins; the
// longest run of empty bins, when at least kSplitGapMm long (more than the spacing of returns
// along a body: 0.2 deg at 14 m is 49 mm) with at least kSplitMinPieceMm of occupied extent and
// min_points returns on either side, cuts it in two at its middle, and the cut is kept when both
// pieces are at least kSplitMinHeightMm tall (two standing bodies; a car's bonnet and roof are
// not). A segment joined across a static occluder's shadow on kSplitMaxBridges lasers or more
// (a person behind a post) is not split: its gap is the post. One split per segment per frame
// (groups walk two abreast); at most kMaxSplitCandidates segments a frame are examined (the
// first ones). Time: three more passes over the frame's foreground returns, each a root lookup
// and, for a candidate's return, a projection.
// Merging then (make_objects): the pieces of a split are never merged again, nor are two
// segments both at least kBodyMinHeightMm tall and at most kBodyMaxWidthMm wide (two bodies
// the range image kept apart, a walker in line behind another). Then, once no two objects are
// merge_gap_mm apart, a vehicle's pieces: a low piece (under kBodyMinHeightMm tall) joins the
// nearest object up to kVehicleMergeGapMm away when one of the two is at least
// kVehicleMinLengthMm long in plan and neither is a body (a car's side cut by a dark wheel or
// by a nearer car in front of it, a strip of its roof). Nearest and last, because a piece that
// joined the first object in reach widened it onto its neighbour, which the close rule then
// took in: a cyclist's wheel seen beside the cyclist riding abreast made one object of the two
// riders (held-out cyclists' recall 0.986 -> 0.917 when the rule came in). Tuned on seeds 1
// and 2 (README, "Objects").
//
// Capacity: at most kMaxSegmentPoints returns per frame are segmented and kMaxSegments segments
// kept; beyond either the frame is counted (overflow()) and the caller reports a fault (kOverload)
// and falls back to the chain's own objects. Memory: about 108 KB, static (32 KB of per-return union-find
// at kMaxSegmentPoints 8192, 17 KB of segments, 17 KB of residual groups, 31 KB of
// make_objects' scratch, 9 KB of split_bodies' and 1 KB of shadow marks). Residual groups beyond kMaxSegments: the frame keeps the chain's objects.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/base/static_vector.h"
#include "lxguard/base/status.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/image/component.h"
#include "lxguard/image/raster_map.h"
#include "lxguard/scene/objects.h"

namespace lxg {

inline constexpr std::size_t kMaxSegmentPoints = 8192;
inline constexpr std::size_t kMaxSegments = 256;
inline constexpr std::uint16_t kMaxSegmentGapCdeg = 200;
// The VLP-16's lines are 2 deg apart (REFERENCE.md section 1): the angle between the beams of
// two lasers next in elevation.
inline constexpr std::uint32_t kLaserSpacingCdeg = 200;

// The split of bodies side by side (above).
inline constexpr std::size_t kMaxSplitCandidates = 32;
inline constexpr std::int32_t kSplitBinMm = 25;
inline constexpr std::size_t kSplitBins = 96;  // +-1.2 m about the centroid along the axis
inline constexpr std::int32_t kSplitMinWidthMm = 600;
inline constexpr std::int32_t kSplitMaxWidthMm = 1600;
inline constexpr std::int32_t kSplitGapMm = 100;
inline constexpr std::int32_t kSplitMinPieceMm = 200;
inline constexpr std::int32_t kSplitMinHeightMm = 900;
inline constexpr std::uint8_t kSplitMaxBridges = 3;
// Merging (make_objects, above).
inline constexpr std::int32_t kBodyMinHeightMm = 700;
inline constexpr std::int32_t kBodyMaxWidthMm = 1200;
inline constexpr std::int32_t kVehicleMinLengthMm = 1200;
inline constexpr std::uint16_t kVehicleMergeGapMm = 800;
inline constexpr std::uint16_t kNotSplit = 0xFFFF;

struct SegmentParams {
  bool enabled = true;              // learned mode behind a gate only (the Pipeline asks)
  std::uint16_t theta_cdeg = 1000;  // 1..8999: beta must exceed it (10 deg, the paper's)
  std::uint16_t max_jump_mm = 400;  // 1..10000: the most the ranges of two linked returns differ
  std::uint16_t max_gap_cdeg = 60;  // 1..kMaxSegmentGapCdeg: how far back along a laser
  std::uint8_t min_points = 3;      // 1..255
  std::uint16_t merge_gap_mm = 250; // 0..2000: segments under one kept box this close are one object
  std::uint16_t occluded_gap_cdeg = 200;  // 0..kMaxSegmentGapCdeg: a static occluder's shadow bridged (0: off)
};
Status validate(const SegmentParams& params);

struct Segment {
  std::array<std::int32_t, 6> bbox_mm{};      // x_min, y_min, z_min, x_max, y_max, z_max
  std::array<std::int32_t, 3> centroid_mm{};  // mean, rounded half away from 0
  std::array<std::int64_t, 3> sum_mm{};       // of the coordinates (for merging)
  std::uint32_t points = 0;
  std::uint16_t split_of = kNotSplit;  // the pieces of one split share it (never merged again)
};

using SegmentList = StaticVector<Segment, kMaxSegments>;

// The beta criterion above for two ranges (mm) and the angle between their beams (cdeg, at most
// 400): true when they belong to one object.
bool same_object(std::uint32_t range_a_mm, std::uint32_t range_b_mm, std::uint32_t psi_cdeg,
                 const SegmentParams& params);

// The segmenter's per-return and make_objects scratch (60 KB), apart from it so that the Pipeline
// can lend it from storage the calibration phases use while no calibration holds it (pipeline.h,
// PhaseBuffers). run() and make_objects() write before they read; only the segment lists (in the
// Segmenter) carry from run() to make_objects().
struct SegmenterScratch {
  std::uint16_t parent[kMaxSegmentPoints];
  std::uint16_t slot[kMaxSegmentPoints];  // per root: count while counting, then segment slot
  bool taken[kMaxSegments];
  Component box[kMaxSegments];
  bool residual_taken[kMaxSegments];
  Component residual_box[kMaxSegments];
  std::uint16_t mine[kMaxSegments];
  Segment merged[kMaxSegments];
};

class Segmenter {
 public:
  // `scratch` is borrowed for the segmenter's life, used during run() and make_objects() only.
  explicit Segmenter(SegmenterScratch& scratch) : scratch_(scratch) {}
  Segmenter(const Segmenter&) = delete;
  Segmenter& operator=(const Segmenter&) = delete;

  // Segments the frame's foreground points (firing order). segments() afterwards; overflow()
  // true when the frame held more returns or segments than the capacities (segments() then
  // holds what fitted and must not be used as the frame's objects).
  void run(Span<const Point> points, const SegmentParams& params, const RangeGate* gate = nullptr);
  const SegmentList& segments() const { return segments_; }
  // The objects of the frame from the last run's segments and the chain's kept objects (above),
  // into *out (cleared first). kResourceExhausted when more than kMaxObjects were made
  // (out->dropped() counts the rest); kInvalidArgument for an invalid map.
  Status make_objects(Span<const Object> kept, const RasterMap& map, const SegmentParams& params, ObjectList* out);
  bool overflow() const { return overflow_; }
  std::uint32_t segmented_points() const { return points_; }

 private:
  std::uint16_t root(std::uint16_t i);
  void split_bodies(Span<const Point> points, std::size_t n, const SegmentParams& params);

  SegmenterScratch& scratch_;
  std::uint16_t (&parent_)[kMaxSegmentPoints] = scratch_.parent;
  std::uint16_t (&slot_)[kMaxSegmentPoints] = scratch_.slot;
  SegmentList segments_;
  // make_objects' scratch (static storage, not the stack).
  bool (&taken_)[kMaxSegments] = scratch_.taken;
  Component (&box_)[kMaxSegments] = scratch_.box;
  SegmentList residuals_;  // the groups under min_points (make_objects' residual returns)
  bool (&residual_taken_)[kMaxSegments] = scratch_.residual_taken;
  Component (&residual_box_)[kMaxSegments] = scratch_.residual_box;
  bool residual_overflow_ = false;
  std::uint16_t (&mine_)[kMaxSegments] = scratch_.mine;
  Segment (&merged_)[kMaxSegments] = scratch_.merged;
  // split_bodies' scratch: per segment its candidate index (0xFF: none), per candidate its
  // segment, axis (Q12 unit vector), histogram and cut, and the two pieces.
  std::uint8_t bridged_[kMaxSegmentPoints / 8];  // per return: linked across a shadow (run)
  std::uint8_t candidate_of_[kMaxSegments];
  struct SplitCandidate {
    std::uint16_t segment;
    std::int64_t sxx, sxy, syy;
    std::int32_t ux_q12, uy_q12;
    std::int32_t cut_mm;  // along the axis from the centroid; pieces: below, at or above
    bool cut;
    std::uint8_t bridges;  // links across a shadow (run)
    std::uint8_t hist[kSplitBins];
    Segment piece[2];
  };
  SplitCandidate split_[kMaxSplitCandidates];
  std::uint32_t points_ = 0;
  bool overflow_ = false;
};

// A segmenter with scratch of its own (tools and tests; the Pipeline shares it).
struct SegmenterStorage {
  SegmenterScratch segmenter_scratch;
};
class OwnedSegmenter : private SegmenterStorage, public Segmenter {
 public:
  OwnedSegmenter() : Segmenter(segmenter_scratch) {}
};

}  // namespace lxg
