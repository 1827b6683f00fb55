// Tracker: persistent IDs and velocities for the objects of successive frames
// (REFERENCE.md section 4).
//
// Association. Each frame, live tracks are matched to the frame's objects by an optimal
// assignment (Hungarian method, integer costs, O(n^3) on at most kMaxTracks x kMaxObjects):
// among the assignments with the most pairs within the match radius, the one with the least total
// Euclidean distance (mm, rounded) between each track's predicted position and the object's
// centroid. A pair farther apart than match_radius_mm never matches. Distances use the axes both sides
// know: an object without points (objects.h) has no y, so it is matched on x and z.
//
// Filter. Per axis, an alpha-beta (constant-velocity) filter in fixed point (Q8 mm, Q8 mm/s):
// the first observation sets the position, the second the velocity (two-point start), later
// ones correct both by the residual. Velocity is in mm/s from the lidar timestamps (hour wrap
// handled, lidar_time.h), positive towards +x (REFERENCE.md section 4), clamped to
// +-kMaxTrackSpeedMmS. An interval of 0 or above max_gap_us does not update the velocity: the
// axis restarts from the new position (velocity 0, next observation re-estimates it).
// A coasting (unmatched) track is predicted at the frame time and matched from there.
//
// With params.schedule, the gains follow the least-squares line fit over the observations so
// far, alpha_k = 2(2k - 1) / (k(k + 1)) and beta_k = 6 / (k(k + 1)) for the k-th observation,
// until they fall to the steady-state alpha and beta (k = 6 for the defaults): a young track's
// velocity is the fit through all its positions, not the difference of its first two (at 10 Hz
// and 5 cm of centroid scatter, that alone is +-0.7 m/s). The noise model behind the defaults:
// the steady-state gains of a constant-velocity Kalman filter (Kalata's tracking index
// lambda = sigma_a dt^2 / sigma_m) for sigma_m = 45 mm of centroid scatter and a white
// acceleration of sigma_a = 1 m/s^2 at dt = 0.1 s: lambda 0.22, alpha 0.48, beta 0.15, i.e. the
// defaults 1/2 and 1/6. A target that stops or starts (a pedestrian pausing, a car at a stop
// line) leaves that model: a residual above manoeuvre_mm on an axis restarts its schedule at
// k = 3, so the velocity follows within a few sweeps instead of decaying over ten.
//
// Lifetime. A track unmatched in a frame coasts (missed + 1) and is dropped once missed >
// max_disappeared. A frame that was not fully seen (frame_ok false) matches and creates tracks
// as usual but never counts as a miss: absence in a partial frame is no evidence. An object
// that stops keeps matching its track, so a stalled car keeps its ID indefinitely.
//
// IDs. 32-bit, starting at first_id (default 1), one per track, never reused for the life of
// the Tracker; reset() drops tracks but keeps the counter. 0 means "no track". When the ID
// space is used up (next ID past 0xFFFFFFFF) no new track is made: ids_exhausted() turns true
// and new objects go untracked (below). A node that must keep IDs unique across reboots
// persists next_id() and passes it back as first_id.
//
// Capacity. At most kMaxTracks tracks. A new object that finds no free slot (or no ID) is not
// tracked: its object_ids() entry is 0, untracked() counts it for this frame and
// untracked_total() for the tracker's life. Live tracks are never evicted for new objects (a
// coasting track may be the stalled car behind an occluder). The object itself is still in the
// frame's detections, and the alarm counts it.
//
// Cut-invariant velocity (params.schedule and size_change_mm > 0). An object entering or leaving
// the CR is cut at its edge, so its centroid moves at a fraction of its speed (half, for a car
// entering whose far end is still outside) while the free edge moves with it. When an axis's box
// extent changed by more than size_change_mm since the track's last observation, the position
// takes the centroid (alpha 1: it is what is seen) and the velocity is corrected (beta of the
// schedule) by the displacement of one box edge instead of the centroid's: the edge whose
// displacement is nearer the predicted one once the track has a velocity (k >= 3), else the
// edge that moved farther (the cut edge stands still). Tracks remember their last box for this
// (24 bytes each).
//
// Fragments (update(ObjectList*), params.schedule and fragment_slack_mm > 0). The segmenter
// sometimes cuts one target in two: the side of a car apart from its body, a person either side
// of a post. The piece would start a new track (a false object and, when the pieces trade
// places, an ID switch). After the assignment, an object left unclaimed that has points, has
// fewer points than the object a confirmed track (seen in >= 3 frames) matched, and lies with
// it inside that track's last box moved by its predicted displacement and grown by
// fragment_slack_mm on every side, and completes it (the pair's extents, summed over the axes,
// differ from the track's box by more than fragment_slack_mm less than the matched object's
// alone: a small object on the ground beside a whole car is no part of it), is merged into the
// matched object (union box, point-weighted
// centroid) and removed from the list; a group seen as one box that splits into two people of
// similar size is not merged (the smaller half must be the smaller in points too, and the pair
// must fit the old box).
//
// Merges (update(ObjectList*), params.schedule and split_min_sep_mm > 0). Two targets close
// together (people abreast, a car beside a pedestrian, two crossing) are often seen as one
// object: one track takes it, the other finds nothing, dies after max_disappeared frames and
// the target gets a new ID when it reappears; meanwhile the box and centroid of the merge drag
// the velocity of the track that took it. After the assignment, a track left without an
// object whose prediction lies, with the prediction of the track that matched it, inside one
// object (150 mm slack in plan), both tracks seen in >= 6 frames, at least split_min_sep_mm
// apart in plan, the object long enough on their axis of separation for both boxes and holding
// >= 8 returns for each half, splits that object in two: cut halfway between the two predicted
// boxes' facing edges, each half keeping the other extents, its share of the returns and its
// track's prediction as centroid; the new half is appended to the list. Neither half is a
// measurement of its target, so both tracks coast through the merge: position where predicted,
// velocity and box kept (constant velocity), until the object splits by itself and the
// assignment takes them back by prediction.
//
// Outliers (params.schedule and manoeuvre_mm > 0). A residual above manoeuvre_mm on an axis of
// a settled track (k > 3) is, alone, an outlier (a mixed pixel or a passing piece joining the
// box): its velocity correction is limited to 3 m/s^2 x the interval. A second in a row the
// same way is a manoeuvre: the schedule restarts at k = 3 (above).
//
// Cut by the CR (params.schedule, cr_known and cr_edge_mm > 0). On x and y, a box edge within
// cr_edge_mm of the CR's side, now or at the last observation, is where the CR cuts the
// object: while exactly one edge of the axis is cut, the velocity is corrected by the other
// edge's displacement and the position is the centroid (as for the size change above), at any
// size change: a car starting from the stop line with its rear outside the CR grows by only
// 20..140 mm a sweep, under size_change_mm, and its returns crowd at its near side, so its
// centroid hardly moves.
//
// Order. tracks() is in ascending ID (creation) order; new tracks are made in object order.
#pragma once

#include <array>
#include <cstdint>

#include "lxguard/base/limits.h"
#include "lxguard/scene/objects.h"
#include "lxguard/base/span.h"
#include "lxguard/base/static_vector.h"
#include "lxguard/base/status.h"

namespace lxg {

inline constexpr std::uint32_t kMaxMatchRadiusMm = 100'000;         // 100 m, four times the CR width
inline constexpr std::int32_t kMaxTrackSpeedMmS = 100'000;   // 360 km/h, far above any road user

struct TrackerParams {
  std::uint32_t max_disappeared = 5;  // frames a track may go unseen before it is dropped
  std::uint32_t match_radius_mm = 3000;  // 1..kMaxMatchRadiusMm (the config calls it tracker.gate_mm)
  // Alpha-beta gains in Q15 (0 < alpha <= 1, 0 < beta <= 1). Defaults: alpha 1/2 and the
  // critically damped beta = alpha^2 / (2 - alpha) = 1/6.
  std::int32_t alpha_q15 = 16384;
  std::int32_t beta_q15 = 5461;
  std::uint32_t max_gap_us = 2'000'000;  // longer intervals restart the velocity (1..1 h)
  // The growing-memory start and the manoeuvre restart (below); off: the two-point start, as
  // the paper's chain (golden mode) has it. The Pipeline turns it on behind a range gate.
  bool schedule = false;
  std::uint32_t manoeuvre_mm = 250;  // a residual this large restarts the schedule (0: never)
  // Behind the schedule only (learned mode; golden mode keeps the paper's tracker):
  // A box extent on an axis that changes by more than this between two observations (the
  // object is being cut by the CR's edge or an occluder) takes its velocity from the box edge
  // that moved as the track predicts, not from the centroid (below). 0: never.
  std::uint32_t size_change_mm = 150;
  // An object that no track claimed and lies inside a confirmed track's predicted box grown by
  // this much, together with the track's own object, is a fragment of it and is merged into
  // that object (update(ObjectList*) only). 0: never, the default: on the held-out scenarios it
  // takes ID switches from 1347 to 1225 but object recall from 0.924 to 0.917 (a bag set down
  // beside its owner, a group that walked as one box, are merged back), and recall comes first.
  std::uint32_t fragment_slack_mm = 0;
  // A track and an object whose box extents differ by more than this in sum over the axes
  // (x, y, z; x, z without points) do not match; below it, half the difference adds to the cost.
  // 0: extents ignored.
  std::uint32_t size_gate_mm = 0;
  // The CR (objects.h box order: x, y, z minima then maxima), behind the schedule only: a box
  // edge on x or y within cr_edge_mm of the CR's side, now or at the last observation, is where
  // the CR cuts the object (a car entering or leaving), not where the object is; while exactly
  // one edge of an axis is cut, that axis's velocity comes from the other edge (below). The
  // Pipeline passes its CR; cr_known false (the default) or cr_edge_mm 0: never.
  // Merges (update(ObjectList*) only, behind the schedule): an object that a confirmed track
  // matched and whose box also holds the prediction of another confirmed track that matched
  // nothing, is two targets seen as one (people abreast, a car beside a pedestrian): it is
  // split between the two (below). 0: never; else the least distance in plan between the two
  // predictions for a split.
  std::uint32_t split_min_sep_mm = 300;
  std::array<std::int32_t, 6> cr_mm{};
  bool cr_known = false;
  std::uint32_t cr_edge_mm = 100;
};

// Names the first invalid field in its reason ("tracker.gate_mm: ...").
Status validate(const TrackerParams& params);

struct Track {
  std::uint32_t id = 0;
  // Estimate at this frame's time: filtered when matched, predicted when coasting.
  std::array<std::int32_t, 3> position_mm{};
  std::array<std::int32_t, 3> velocity_mm_s{};  // x positive towards +x
  std::uint64_t dwell_us = 0;        // time since first seen (sum of frame intervals)
  std::uint32_t first_seen_t_us = 0;
  std::uint32_t frames_seen = 0;     // frames in which an object matched (or created) it
  std::uint32_t missed = 0;          // consecutive fully-seen frames unmatched; 0 when matched
  std::int32_t object = -1;          // index of its object in this frame, -1 while coasting
  bool y_known = false;              // some matched object had points (objects.h); until
                                     // then position and velocity y are 0
};

class Tracker {
 public:
  constexpr explicit Tracker(std::uint32_t first_id = 1) : next_id_(first_id == 0 ? 1 : first_id) {}

  // Takes effect from the next update; live tracks are kept.
  Status configure(const TrackerParams& params);
  const TrackerParams& params() const { return params_; }

  // One frame: its objects (at most kMaxObjects are considered; the rest go untracked), the
  // lidar time of the frame (microseconds past the hour) and whether it was fully seen.
  // kInvalidArgument for a time stamp >= 1 h: the tracker is left as it was.
  Status update(Span<const Object> objects, std::uint32_t t_us, bool frame_ok = true);
  // The same, merging fragments of tracked objects in the list first (above); the list then
  // holds the merged objects, and object_ids() is parallel to it.
  Status update(ObjectList* objects, std::uint32_t t_us, bool frame_ok = true);

  Span<const Track> tracks() const { return tracks_.span(); }
  // Track ID of each object of the last update, 0 for an untracked object.
  Span<const std::uint32_t> object_ids() const {
    return Span<const std::uint32_t>(object_ids_, object_count_);
  }
  std::uint32_t untracked() const { return untracked_; }
  std::uint64_t untracked_total() const { return untracked_total_; }
  bool ids_exhausted() const { return next_id_ > 0xFFFF'FFFFull; }
  std::uint64_t next_id() const { return next_id_; }

  // Drops every track (a new monitoring session); IDs continue from next_id().
  void reset();

 private:
  struct Axis {
    std::int64_t pos_q8 = 0;
    std::int64_t vel_q8 = 0;       // Q8 mm/s
    std::uint32_t t_us = 0;        // time of the last observation of this axis
    std::uint8_t observations = 0; // 0, 1, 2 (saturating)
    std::uint8_t k = 0;            // observations in the gain schedule (saturating at 255)
    std::int8_t big = 0;           // sign of the last residual above manoeuvre_mm, 0: none
  };
  struct State {
    Axis axis[3];
    std::array<std::int32_t, 6> bbox_mm{};  // the last matched object's box (objects.h order)
    bool box_known = false;
  };
  // One axis's view of an observed object: centroid, box edges, and the track's last edges
  // (lo > hi when there is no previous box on this axis).
  // lo_cut / hi_cut: that edge is at the CR's side (TrackerParams::cr_mm), now or before.
  struct AxisObs {
    std::int32_t z_mm, lo_mm, hi_mm, prev_lo_mm, prev_hi_mm;
    bool lo_cut = false, hi_cut = false;
  };

  Status update_impl(Span<const Object> objects, ObjectList* editable, std::uint32_t t_us, bool frame_ok);
  std::int64_t predict_q8(const Axis& a, std::uint32_t t_us) const;
  void observe(Axis& a, const AxisObs& obs, std::uint32_t t_us) const;
  void mark_cr_cut(std::size_t a, AxisObs* obs) const;
  void merge_fragments(ObjectList* objects, std::size_t n_tracks, std::uint32_t t_us);
  void split_merges(ObjectList* objects, std::size_t n_tracks, std::uint32_t t_us);
  bool split_pair(ObjectList* objects, std::size_t i, std::size_t m, std::uint32_t t_us);
  void predicted_box(std::size_t k, std::uint32_t t_us, std::int64_t box[6], std::int64_t centre[3]) const;
  void coast_axes(std::size_t k, std::uint32_t t_us);
  void assign(std::size_t tracks, std::size_t objects);
  void publish(std::size_t k, std::uint32_t t_us);

  TrackerParams params_{};
  StaticVector<Track, kMaxTracks> tracks_;
  State state_[kMaxTracks];  // parallel to tracks_
  std::uint32_t object_ids_[kMaxObjects] = {};
  std::size_t object_count_ = 0;
  std::uint32_t untracked_ = 0;
  std::uint64_t untracked_total_ = 0;
  std::uint64_t next_id_ = 1;
  std::uint32_t last_t_us_ = 0;
  bool have_last_t_ = false;

  // Assignment scratch (static storage inside the tracker, not the stack).
  std::int32_t cost_[kMaxTracks][kMaxObjects] = {};
  std::int32_t match_of_track_[kMaxTracks] = {};  // object index or -1
  bool split_half_[kMaxObjects] = {};             // the object is half of a split merge
};

}  // namespace lxg
