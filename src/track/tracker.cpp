// Tracker: see include/lxguard/track/tracker.h for the contract.
#include "lxguard/track/tracker.h"

#include <limits>

#include "lxguard/base/fixed.h"
#include "lxguard/base/lidar_time.h"

namespace lxg {
namespace {

constexpr int kQ8 = 8;
constexpr std::int64_t kUsPerS = 1'000'000;
// A lone residual above manoeuvre_mm changes the velocity by at most this acceleration
// (tracker.h): 3 m/s^2, a car braking firmly, a pedestrian breaking into a run.
constexpr std::int64_t kOutlierAccelMmS2 = 3000;
constexpr std::int64_t kMaxVelQ8 = std::int64_t{kMaxTrackSpeedMmS} << kQ8;

// Worst cases of the fixed-point products below stay far inside int64:
// velocity x interval (prediction) and residual x 1e6 (velocity correction).
static_assert(kMaxVelQ8 * kLidarHourUs < std::numeric_limits<std::int64_t>::max() / 4);
static_assert((std::int64_t{kMaxMatchRadiusMm} << kQ8) * kUsPerS * 2 <
              std::numeric_limits<std::int64_t>::max() / 4);


constexpr std::int64_t clamp_vel(std::int64_t v) {
  return v > kMaxVelQ8 ? kMaxVelQ8 : (v < -kMaxVelQ8 ? -kMaxVelQ8 : v);
}

// The cost of a pair beyond the match radius: more than any set of in-radius pairs together (at most
// kMaxObjects pairs of at most radius_mm each), so the optimal assignment first has the most
// in-radius pairs, then the least total distance; unmatched pairs are discarded afterwards.
constexpr std::int32_t unmatched_cost(std::uint32_t radius_mm) {
  return static_cast<std::int32_t>(std::int64_t{radius_mm} * static_cast<std::int64_t>(kMaxObjects) + 1);
}
// Sums of kMaxObjects + 1 costs (the assignment's potentials) stay inside int32 as well.
static_assert(std::int64_t{kMaxMatchRadiusMm} * kMaxObjects * (kMaxObjects + 1) <
              std::numeric_limits<std::int32_t>::max());

// Minimum-cost perfect assignment on an N x N matrix (Hungarian method with row and column
// potentials, shortest augmenting paths, O(N^3)). cost(i, j) >= 0. Writes col_of_row[i].
template <typename Cost>
void hungarian(std::size_t n, const Cost& cost, std::int32_t* col_of_row) {
  constexpr std::size_t kN = (kMaxTracks > kMaxObjects ? kMaxTracks : kMaxObjects) + 1;
  constexpr std::int64_t kInf = std::numeric_limits<std::int64_t>::max() / 4;
  // Index 0 is the virtual column the augmenting path starts from; rows and columns are 1..n.
  std::int64_t row_pot[kN] = {};
  std::int64_t col_pot[kN] = {};
  std::size_t row_of_col[kN] = {};  // 0: column free
  std::size_t prev_col[kN] = {};
  for (std::size_t row = 1; row <= n; ++row) {
    std::int64_t min_slack[kN];
    bool in_tree[kN];
    for (std::size_t j = 0; j <= n; ++j) {
      min_slack[j] = kInf;
      in_tree[j] = false;
    }
    row_of_col[0] = row;
    std::size_t col = 0;
    do {
      in_tree[col] = true;
      const std::size_t r = row_of_col[col];
      std::int64_t delta = kInf;
      std::size_t next = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (in_tree[j]) continue;
        const std::int64_t slack = cost(r - 1, j - 1) - row_pot[r] - col_pot[j];
        if (slack < min_slack[j]) {
          min_slack[j] = slack;
          prev_col[j] = col;
        }
        if (min_slack[j] < delta) {
          delta = min_slack[j];
          next = j;
        }
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (in_tree[j]) {
          row_pot[row_of_col[j]] += delta;
          col_pot[j] -= delta;
        } else {
          min_slack[j] -= delta;
        }
      }
      col = next;
    } while (row_of_col[col] != 0);
    // Flip the augmenting path back to the start.
    while (col != 0) {
      const std::size_t p = prev_col[col];
      row_of_col[col] = row_of_col[p];
      col = p;
    }
  }
  for (std::size_t j = 1; j <= n; ++j) col_of_row[row_of_col[j] - 1] = static_cast<std::int32_t>(j - 1);
}

// A track must have been seen this often before it may claim fragments (tracker.h).
constexpr std::uint32_t kFragmentHostFrames = 3;

// Merges a fragment into its host object: union of the boxes (mm and pixels), point-weighted
// centroid, summed points.
// How far outside an object's box (in plan) a prediction may fall and still be in the object.
constexpr std::int64_t kSplitSlackMm = 150;
// A merge is split only when each half holds this many of its returns (by its share of the
// length): a long object of a few returns (mixed pixels, a far sliver) is no pair of targets.
constexpr std::uint32_t kSplitMinPoints = 8;
// Both tracks of a split must have been seen in this many frames: a piece of clutter
// beside a stalled car, followed for a few frames, is not brought back as a target.
constexpr std::uint32_t kSplitTrackFrames = 6;

void absorb_object(Object* into, const Object& o) {
  const std::int64_t n = std::int64_t{into->points} + o.points;
  for (std::size_t a = 0; a < 3; ++a) {
    into->centroid_mm[a] = static_cast<std::int32_t>(
        div_round(std::int64_t{into->centroid_mm[a]} * into->points + std::int64_t{o.centroid_mm[a]} * o.points, n));
    if (o.bbox_mm[a] < into->bbox_mm[a]) into->bbox_mm[a] = o.bbox_mm[a];
    if (o.bbox_mm[a + 3] > into->bbox_mm[a + 3]) into->bbox_mm[a + 3] = o.bbox_mm[a + 3];
    into->size_mm[a] = into->bbox_mm[a + 3] - into->bbox_mm[a];
  }
  const std::uint32_t x0 = o.box_x < into->box_x ? o.box_x : into->box_x;
  const std::uint32_t y0 = o.box_y < into->box_y ? o.box_y : into->box_y;
  const std::uint32_t x1a = std::uint32_t{into->box_x} + into->box_w, x1b = std::uint32_t{o.box_x} + o.box_w;
  const std::uint32_t y1a = std::uint32_t{into->box_y} + into->box_h, y1b = std::uint32_t{o.box_y} + o.box_h;
  into->box_x = static_cast<std::uint16_t>(x0);
  into->box_y = static_cast<std::uint16_t>(y0);
  into->box_w = static_cast<std::uint16_t>((x1a > x1b ? x1a : x1b) - x0);
  into->box_h = static_cast<std::uint16_t>((y1a > y1b ? y1a : y1b) - y0);
  into->points = static_cast<std::uint32_t>(n);
}

// Keeps the box of a matched object for the next observation (y only from an object with points).
void remember_box_of(std::array<std::int32_t, 6>* box, bool* known, const Object& o) {
  for (std::size_t a = 0; a < 3; ++a) {
    if (a == 1 && o.points == 0) continue;
    (*box)[a] = o.bbox_mm[a];
    (*box)[a + 3] = o.bbox_mm[a + 3];
  }
  *known = true;
}

}  // namespace

Status validate(const TrackerParams& p) {
  if (p.match_radius_mm == 0 || p.match_radius_mm > kMaxMatchRadiusMm)
    return Status(StatusCode::kInvalidArgument, "tracker.gate_mm: must be 1..100000");
  if (p.alpha_q15 <= 0 || p.alpha_q15 > kOneQ15)
    return Status(StatusCode::kInvalidArgument, "tracker.alpha_q15: must be 1..32768");
  if (p.beta_q15 <= 0 || p.beta_q15 > kOneQ15)
    return Status(StatusCode::kInvalidArgument, "tracker.beta_q15: must be 1..32768");
  if (p.manoeuvre_mm > kMaxMatchRadiusMm)
    return Status(StatusCode::kInvalidArgument, "tracker.manoeuvre_mm: must be 0..100000");
  if (p.size_change_mm > kMaxMatchRadiusMm)
    return Status(StatusCode::kInvalidArgument, "tracker.size_change_mm: must be 0..100000");
  if (p.size_gate_mm > kMaxMatchRadiusMm)
    return Status(StatusCode::kInvalidArgument, "tracker.size_gate_mm: must be 0..100000");
  if (p.fragment_slack_mm > kMaxMatchRadiusMm)
    return Status(StatusCode::kInvalidArgument, "tracker.fragment_slack_mm: must be 0..100000");
  if (p.max_gap_us == 0 || !lidar_time_valid(p.max_gap_us))
    return Status(StatusCode::kInvalidArgument, "tracker.max_gap_us: must be 1 us..1 h");
  return Status::ok();
}

Status Tracker::configure(const TrackerParams& params) {
  LXG_TRY(validate(params));
  params_ = params;
  return Status::ok();
}

void Tracker::reset() {
  tracks_.clear();
  object_count_ = 0;
  untracked_ = 0;
  have_last_t_ = false;
}

std::int64_t Tracker::predict_q8(const Axis& a, std::uint32_t t_us) const {
  if (a.observations < 2) return a.pos_q8;
  std::uint32_t dt = lidar_elapsed_us(a.t_us, t_us);
  if (dt > params_.max_gap_us) dt = params_.max_gap_us;  // do not extrapolate past the gap
  return a.pos_q8 + div_round(a.vel_q8 * dt, kUsPerS);
}

void Tracker::observe(Axis& a, const AxisObs& obs, std::uint32_t t_us) const {
  const std::int64_t z_q8 = std::int64_t{obs.z_mm} * (1 << kQ8);
  const std::uint32_t dt = a.observations == 0 ? 0 : lidar_elapsed_us(a.t_us, t_us);
  // A cut object (tracker.h): the extent changed by more than size_change_mm.
  const bool have_prev = obs.prev_lo_mm <= obs.prev_hi_mm;
  const std::int64_t size_change = have_prev ? (std::int64_t{obs.hi_mm} - obs.lo_mm) - (std::int64_t{obs.prev_hi_mm} - obs.prev_lo_mm) : 0;
  const bool cut = params_.schedule && params_.size_change_mm > 0 && have_prev &&
                   (size_change > params_.size_change_mm || size_change < -std::int64_t{params_.size_change_mm});
  // Cut by the CR's side (tracker.h): the other edge is the object's; its displacement, in Q8.
  const bool cr_cut = params_.schedule && have_prev && obs.lo_cut != obs.hi_cut;
  const std::int64_t free_step_q8 =
      (obs.lo_cut ? std::int64_t{obs.hi_mm} - obs.prev_hi_mm : std::int64_t{obs.lo_mm} - obs.prev_lo_mm) * (1 << kQ8);
  if (a.observations == 0 || dt == 0 || dt > params_.max_gap_us) {
    // First sight, or an interval that cannot give a velocity: restart from here.
    a.pos_q8 = z_q8;
    a.vel_q8 = 0;
    a.observations = 1;
  } else if (a.observations == 1) {
    std::int64_t d_q8 = z_q8 - a.pos_q8;
    if (cr_cut) {
      d_q8 = free_step_q8;
    } else if (cut) {
      // No velocity yet: the edge that moved farther (the cut one stands still).
      const std::int64_t d_lo = std::int64_t{obs.lo_mm} - obs.prev_lo_mm, d_hi = std::int64_t{obs.hi_mm} - obs.prev_hi_mm;
      d_q8 = ((d_lo < 0 ? -d_lo : d_lo) > (d_hi < 0 ? -d_hi : d_hi) ? d_lo : d_hi) * (1 << kQ8);
    }
    a.vel_q8 = clamp_vel(div_round(d_q8 * kUsPerS, dt));
    a.pos_q8 = z_q8;
    a.observations = 2;
  } else {
    const std::int64_t pred = predict_q8(a, t_us);
    std::int64_t residual = z_q8 - pred;
    std::int64_t alpha = params_.alpha_q15, beta = params_.beta_q15;
    bool outlier = false;
    if (cr_cut) {
      residual = free_step_q8 - (pred - a.pos_q8);
    } else if (cut) {
      // The edge whose displacement fits the prediction (or the one that moved farther while
      // the velocity is young); its displacement residual corrects the velocity.
      const std::int64_t step_q8 = pred - a.pos_q8;
      const std::int64_t r_lo = (std::int64_t{obs.lo_mm} - obs.prev_lo_mm) * (1 << kQ8) - step_q8;
      const std::int64_t r_hi = (std::int64_t{obs.hi_mm} - obs.prev_hi_mm) * (1 << kQ8) - step_q8;
      const std::int64_t abs_lo = r_lo < 0 ? -r_lo : r_lo, abs_hi = r_hi < 0 ? -r_hi : r_hi;
      if (a.k >= 3) {
        residual = abs_lo <= abs_hi ? r_lo : r_hi;
      } else {
        const std::int64_t d_lo = r_lo + step_q8, d_hi = r_hi + step_q8;
        residual = ((d_lo < 0 ? -d_lo : d_lo) > (d_hi < 0 ? -d_hi : d_hi) ? d_lo : d_hi) - step_q8;
      }
    }
    if (params_.schedule) {
      const std::int64_t limit = std::int64_t{params_.manoeuvre_mm} << kQ8;
      const std::int8_t sign = residual > limit ? 1 : (residual < -limit ? -1 : 0);
      if (params_.manoeuvre_mm > 0 && sign != 0 && a.k > 3) {
        if (sign == a.big) {
          a.k = 2;  // the second in a row, the same way: a manoeuvre
        } else {
          outlier = true;  // one alone: an outlier until the next confirms it
        }
      }
      a.big = params_.manoeuvre_mm > 0 ? sign : 0;
      if (a.k < 255) ++a.k;
      const std::int64_t k = a.k;
      const std::int64_t alpha_k = div_round(std::int64_t{kOneQ15} * 2 * (2 * k - 1), k * (k + 1));
      const std::int64_t beta_k = div_round(std::int64_t{kOneQ15} * 6, k * (k + 1));
      if (alpha_k > alpha) alpha = alpha_k;
      if (beta_k > beta) beta = beta_k;
    }
    a.pos_q8 = cut || cr_cut ? z_q8 : pred + round_shift_symmetric(residual * alpha, kQ15);
    const std::int64_t dv = round_shift_symmetric(residual * beta, kQ15);
    std::int64_t dvel = div_round(dv * kUsPerS, dt);
    if (outlier) {
      const std::int64_t cap = div_round((std::int64_t{kOutlierAccelMmS2} << kQ8) * dt, kUsPerS);
      dvel = dvel > cap ? cap : (dvel < -cap ? -cap : dvel);
    }
    a.vel_q8 = clamp_vel(a.vel_q8 + dvel);
  }
  if (a.observations == 1) a.k = 1;
  if (a.observations == 2 && a.k < 2) a.k = 2;
  a.t_us = t_us;
}

void Tracker::mark_cr_cut(std::size_t a, AxisObs* obs) const {
  if (!params_.schedule || !params_.cr_known || params_.cr_edge_mm == 0 || a > 1) return;  // x and y only
  const std::int64_t lo = std::int64_t{params_.cr_mm[a]} + params_.cr_edge_mm;
  const std::int64_t hi = std::int64_t{params_.cr_mm[a + 3]} - params_.cr_edge_mm;
  obs->lo_cut = obs->lo_mm <= lo || obs->prev_lo_mm <= lo;
  obs->hi_cut = obs->hi_mm >= hi || obs->prev_hi_mm >= hi;
}

void Tracker::assign(std::size_t n_tracks, std::size_t n_objects) {
  for (std::size_t i = 0; i < n_tracks; ++i) match_of_track_[i] = -1;
  if (n_tracks == 0 || n_objects == 0) return;
  const std::int32_t unmatched = unmatched_cost(params_.match_radius_mm);
  const std::size_t n = n_tracks > n_objects ? n_tracks : n_objects;
  auto cost = [&](std::size_t i, std::size_t j) -> std::int64_t {
    return (i < n_tracks && j < n_objects) ? cost_[i][j] : 0;  // padding rows/columns are free
  };
  std::int32_t col_of_row[kMaxTracks > kMaxObjects ? kMaxTracks : kMaxObjects];
  hungarian(n, cost, col_of_row);
  for (std::size_t i = 0; i < n_tracks; ++i) {
    const std::int32_t j = col_of_row[i];
    if (j >= 0 && static_cast<std::size_t>(j) < n_objects && cost_[i][j] != unmatched) match_of_track_[i] = j;
  }
}

void Tracker::publish(std::size_t k, std::uint32_t t_us) {
  Track& tr = tracks_[k];
  for (std::size_t a = 0; a < 3; ++a) {
    const Axis& ax = state_[k].axis[a];
    const std::int64_t pos = tr.object >= 0 ? ax.pos_q8 : predict_q8(ax, t_us);
    tr.position_mm[a] = static_cast<std::int32_t>(round_shift_symmetric(pos, kQ8));
    tr.velocity_mm_s[a] = static_cast<std::int32_t>(round_shift_symmetric(ax.vel_q8, kQ8));
  }
}

Status Tracker::update(Span<const Object> objects, std::uint32_t t_us, bool frame_ok) {
  return update_impl(objects, nullptr, t_us, frame_ok);
}

Status Tracker::update(ObjectList* objects, std::uint32_t t_us, bool frame_ok) {
  return update_impl(objects->span(), objects, t_us, frame_ok);
}

Status Tracker::update_impl(Span<const Object> objects, ObjectList* editable, std::uint32_t t_us, bool frame_ok) {
  if (!lidar_time_valid(t_us))
    return Status(StatusCode::kInvalidArgument, "tracker: time stamp past the hour");

  const std::uint32_t frame_dt = have_last_t_ ? lidar_elapsed_us(last_t_us_, t_us) : 0;
  last_t_us_ = t_us;
  have_last_t_ = true;
  for (Track& tr : tracks_) tr.dwell_us += frame_dt;

  std::size_t n_objects = objects.size() < kMaxObjects ? objects.size() : kMaxObjects;

  // Cost of every (track, object) pair from the track's prediction at this frame's time.
  const std::size_t n_tracks = tracks_.size();
  const std::int64_t radius = params_.match_radius_mm;
  const std::int32_t unmatched = unmatched_cost(params_.match_radius_mm);
  const std::int64_t size_gate = params_.schedule ? params_.size_gate_mm : 0;
  for (std::size_t i = 0; i < n_tracks; ++i) {
    std::int64_t pred[3];
    for (std::size_t a = 0; a < 3; ++a)
      pred[a] = round_shift_symmetric(predict_q8(state_[i].axis[a], t_us), kQ8);
    for (std::size_t j = 0; j < n_objects; ++j) {
      const Object& o = objects[j];
      const bool use_y = tracks_[i].y_known && o.points > 0;
      std::int64_t d2 = 0;
      bool in_radius = true;
      for (std::size_t a = 0; a < 3 && in_radius; ++a) {
        if (a == 1 && !use_y) continue;
        const std::int64_t d = o.centroid_mm[a] - pred[a];
        if (d > radius || d < -radius) in_radius = false;
        d2 += d * d;
      }
      in_radius = in_radius && d2 <= radius * radius;
      // The extents must fit too (tracker.h): a pedestrian's track does not take a car.
      std::int64_t size_diff = 0;
      if (in_radius && size_gate > 0 && state_[i].box_known) {
        for (std::size_t a = 0; a < 3; ++a) {
          if (a == 1 && !use_y) continue;
          const std::int64_t d = std::int64_t{o.bbox_mm[a + 3] - o.bbox_mm[a]} - (state_[i].bbox_mm[a + 3] - state_[i].bbox_mm[a]);
          size_diff += d < 0 ? -d : d;
        }
        if (size_diff > size_gate) in_radius = false;
      }
      // A distance exactly at the radius still matches; only beyond it is refused.
      // (Capped at the radius, so that unmatched_cost still outweighs every in-radius set.)
      std::int64_t c = static_cast<std::int64_t>(isqrt_round(static_cast<std::uint64_t>(d2))) + size_diff / 2;
      if (c > radius) c = radius;
      cost_[i][j] = in_radius ? static_cast<std::int32_t>(c) : unmatched;
    }
  }
  assign(n_tracks, n_objects);
  if (editable != nullptr && params_.schedule && params_.fragment_slack_mm > 0) {
    merge_fragments(editable, n_tracks, t_us);
    objects = editable->span();
    n_objects = objects.size() < kMaxObjects ? objects.size() : kMaxObjects;
  }
  for (std::size_t j = 0; j < kMaxObjects; ++j) split_half_[j] = false;
  if (editable != nullptr && params_.schedule && params_.split_min_sep_mm > 0) {
    split_merges(editable, n_tracks, t_us);
    objects = editable->span();
    n_objects = objects.size() < kMaxObjects ? objects.size() : kMaxObjects;
  }
  object_count_ = n_objects;
  untracked_ = static_cast<std::uint32_t>(objects.size() - n_objects);
  for (std::size_t j = 0; j < n_objects; ++j) object_ids_[j] = 0;
  bool object_taken[kMaxObjects] = {};
  for (std::size_t i = 0; i < n_tracks; ++i) {
    Track& tr = tracks_[i];
    const std::int32_t j = match_of_track_[i];
    if (j < 0) {
      tr.object = -1;
      if (frame_ok && tr.missed < 0xFFFF'FFFFu) ++tr.missed;
      continue;
    }
    const Object& o = objects[static_cast<std::size_t>(j)];
    State& st = state_[i];
    if (split_half_[j]) {
      coast_axes(i, t_us);  // half of a merge is no measurement of either target: both coast
    } else {
    for (std::size_t a = 0; a < 3; ++a) {
      if (a == 1 && o.points == 0) continue;  // no y without points
      const bool prev = st.box_known && (a != 1 || tr.y_known);
      AxisObs obs{o.centroid_mm[a], o.bbox_mm[a], o.bbox_mm[a + 3], prev ? st.bbox_mm[a] : 1,
                  prev ? st.bbox_mm[a + 3] : 0};
      if (prev) mark_cr_cut(a, &obs);
      observe(st.axis[a], obs, t_us);
    }
    remember_box_of(&st.bbox_mm, &st.box_known, o);
    }
    tr.y_known = tr.y_known || o.points > 0;
    tr.object = j;
    tr.missed = 0;
    ++tr.frames_seen;
    object_ids_[j] = tr.id;
    object_taken[j] = true;
  }

  // Drop tracks unseen for too long, keeping the order (and the parallel filter states).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (tracks_[i].missed > params_.max_disappeared) continue;
    if (kept != i) {
      tracks_[kept] = tracks_[i];
      state_[kept] = state_[i];
    }
    ++kept;
  }
  while (tracks_.size() > kept) tracks_.pop_back();

  // New tracks for the objects nobody claimed, in object order.
  for (std::size_t j = 0; j < n_objects; ++j) {
    if (object_taken[j]) continue;
    if (tracks_.full() || ids_exhausted()) {
      ++untracked_;
      continue;
    }
    const Object& o = objects[j];
    Track tr;
    tr.id = static_cast<std::uint32_t>(next_id_++);
    tr.first_seen_t_us = t_us;
    tr.frames_seen = 1;
    tr.object = static_cast<std::int32_t>(j);
    tr.y_known = o.points > 0;
    State st;
    for (std::size_t a = 0; a < 3; ++a) {
      if (a == 1 && o.points == 0) continue;
      observe(st.axis[a], AxisObs{o.centroid_mm[a], o.bbox_mm[a], o.bbox_mm[a + 3], 1, 0}, t_us);
    }
    remember_box_of(&st.bbox_mm, &st.box_known, o);
    state_[tracks_.size()] = st;
    tracks_.push_back(tr).ignore();  // not full: checked above
    object_ids_[j] = tr.id;
  }
  untracked_total_ += untracked_;

  for (std::size_t k = 0; k < tracks_.size(); ++k) publish(k, t_us);
  return Status::ok();
}


void Tracker::merge_fragments(ObjectList* objects, std::size_t n_tracks, std::uint32_t t_us) {
  const std::size_t n = objects->size();
  bool claimed[kMaxObjects] = {};
  for (std::size_t i = 0; i < n_tracks; ++i)
    if (match_of_track_[i] >= 0) claimed[match_of_track_[i]] = true;
  bool gone[kMaxObjects] = {};
  bool any = false;
  const std::int64_t slack = params_.fragment_slack_mm;
  for (std::size_t j = 0; j < n; ++j) {
    const Object& frag = (*objects)[j];
    if (claimed[j] || frag.points == 0) continue;
    for (std::size_t i = 0; i < n_tracks; ++i) {
      const std::int32_t m = match_of_track_[i];
      if (m < 0 || tracks_[i].frames_seen < kFragmentHostFrames || !state_[i].box_known || !tracks_[i].y_known) continue;
      Object& host = (*objects)[static_cast<std::size_t>(m)];
      if (host.points <= frag.points) continue;
      // The track's last box where it is predicted now, grown by the slack: host and fragment inside.
      bool inside = true;
      for (std::size_t a = 0; a < 3 && inside; ++a) {
        const Axis& ax = state_[i].axis[a];
        const std::int64_t shift = round_shift_symmetric(predict_q8(ax, t_us) - ax.pos_q8, kQ8);
        const std::int64_t lo = state_[i].bbox_mm[a] + shift - slack, hi = state_[i].bbox_mm[a + 3] + shift + slack;
        inside = frag.bbox_mm[a] >= lo && frag.bbox_mm[a + 3] <= hi && host.bbox_mm[a] >= lo && host.bbox_mm[a + 3] <= hi;
      }
      if (!inside) continue;
      // And it must complete the host: the pair's extents nearer the track's than the host's alone
      // by more than the slack (a small object beside a whole car is not part of it).
      std::int64_t miss_host = 0, miss_pair = 0;
      for (std::size_t a = 0; a < 3; ++a) {
        const std::int64_t track = std::int64_t{state_[i].bbox_mm[a + 3]} - state_[i].bbox_mm[a];
        const std::int64_t lo = frag.bbox_mm[a] < host.bbox_mm[a] ? frag.bbox_mm[a] : host.bbox_mm[a];
        const std::int64_t hi = frag.bbox_mm[a + 3] > host.bbox_mm[a + 3] ? frag.bbox_mm[a + 3] : host.bbox_mm[a + 3];
        const std::int64_t dh = track - (std::int64_t{host.bbox_mm[a + 3]} - host.bbox_mm[a]), dp = track - (hi - lo);
        miss_host += dh < 0 ? -dh : dh;
        miss_pair += dp < 0 ? -dp : dp;
      }
      if (miss_pair + slack >= miss_host) continue;
      absorb_object(&host, frag);
      gone[j] = true;
      any = true;
      break;
    }
  }
  if (!any) return;
  // Compact the list, keeping the order; the assignment follows the objects' new indices.
  std::int32_t new_index[kMaxObjects];
  std::size_t kept = 0;
  for (std::size_t j = 0; j < n; ++j) {
    new_index[j] = gone[j] ? -1 : static_cast<std::int32_t>(kept);
    if (!gone[j]) (*objects)[kept++] = (*objects)[j];
  }
  while (objects->size() > kept) objects->pop_back();
  for (std::size_t i = 0; i < n_tracks; ++i)
    if (match_of_track_[i] >= 0) match_of_track_[i] = new_index[match_of_track_[i]];
}

// A track's last box moved by its predicted displacement, and its predicted position (mm).
void Tracker::predicted_box(std::size_t k, std::uint32_t t_us, std::int64_t box[6], std::int64_t centre[3]) const {
  for (std::size_t a = 0; a < 3; ++a) {
    const Axis& ax = state_[k].axis[a];
    const std::int64_t pred = predict_q8(ax, t_us);
    const std::int64_t shift = round_shift_symmetric(pred - ax.pos_q8, kQ8);
    box[a] = state_[k].bbox_mm[a] + shift;
    box[a + 3] = state_[k].bbox_mm[a + 3] + shift;
    centre[a] = round_shift_symmetric(pred, kQ8);
  }
}

// Matched to half of a split merge: position where predicted, velocity kept, box moved with it.
void Tracker::coast_axes(std::size_t k, std::uint32_t t_us) {
  State& st = state_[k];
  for (std::size_t a = 0; a < 3; ++a) {
    Axis& ax = st.axis[a];
    if (ax.observations < 2) continue;
    const std::int64_t pred = predict_q8(ax, t_us);
    const std::int64_t shift = round_shift_symmetric(pred - ax.pos_q8, kQ8);
    st.bbox_mm[a] = static_cast<std::int32_t>(st.bbox_mm[a] + shift);
    st.bbox_mm[a + 3] = static_cast<std::int32_t>(st.bbox_mm[a + 3] + shift);
    ax.pos_q8 = pred;
    ax.t_us = t_us;
  }
}

// Merges (tracker.h): each confirmed track that matched nothing looks for a matched object
// holding its prediction and its owner's, and splits it between them.
void Tracker::split_merges(ObjectList* objects, std::size_t n_tracks, std::uint32_t t_us) {
  for (std::size_t m = 0; m < n_tracks; ++m) {
    if (match_of_track_[m] >= 0 || tracks_[m].frames_seen < kFragmentHostFrames || !state_[m].box_known ||
        !tracks_[m].y_known)
      continue;
    for (std::size_t i = 0; i < n_tracks && !objects->full(); ++i) {
      if (i == m || match_of_track_[i] < 0 || tracks_[i].frames_seen < kFragmentHostFrames || !state_[i].box_known ||
          !tracks_[i].y_known)
        continue;
      if (split_pair(objects, i, m, t_us)) break;
    }
  }
}

// Splits track i's object between i and the unmatched track m (both seen in kSplitTrackFrames or
// more) when it holds both predictions (within kSplitSlackMm in plan), they lie
// split_min_sep_mm or more apart in plan, the object is longer on their axis of separation than
// i's own box by half of m's (room for both), and each half keeps kSplitMinPoints. The cut
// is halfway between the facing edges of their predicted boxes, kept between the predictions;
// each half keeps the object's extent on the other axes, a share of its points by length, and
// its track's prediction as centroid (clamped into the half).
bool Tracker::split_pair(ObjectList* objects, std::size_t i, std::size_t m, std::uint32_t t_us) {
  const std::size_t j = static_cast<std::size_t>(match_of_track_[i]);
  Object& o = (*objects)[j];
  if (tracks_[m].frames_seen < kSplitTrackFrames || tracks_[i].frames_seen < kSplitTrackFrames) return false;
  if (o.points < 2 * kSplitMinPoints) return false;
  std::int64_t bi[6], ci[3], bm[6], cm[3];
  predicted_box(i, t_us, bi, ci);
  predicted_box(m, t_us, bm, cm);
  for (std::size_t a = 0; a < 2; ++a) {
    const std::int64_t lo = std::int64_t{o.bbox_mm[a]} - kSplitSlackMm, hi = std::int64_t{o.bbox_mm[a + 3]} + kSplitSlackMm;
    if (ci[a] < lo || ci[a] > hi || cm[a] < lo || cm[a] > hi) return false;
  }
  const std::int64_t dx = cm[0] - ci[0], dy = cm[1] - ci[1];
  const std::int64_t sep = std::int64_t{params_.split_min_sep_mm};
  if (dx * dx + dy * dy < sep * sep) return false;
  const std::size_t a = (dx < 0 ? -dx : dx) >= (dy < 0 ? -dy : dy) ? 0 : 1;
  const std::int64_t lo = o.bbox_mm[a], hi = o.bbox_mm[a + 3];
  if (hi - lo < (bi[a + 3] - bi[a]) + (bm[a + 3] - bm[a]) / 2) return false;
  const bool i_low = ci[a] < cm[a];
  const std::int64_t* low_box = i_low ? bi : bm;
  const std::int64_t* up_box = i_low ? bm : bi;
  const std::int64_t c_low = i_low ? ci[a] : cm[a], c_up = i_low ? cm[a] : ci[a];
  std::int64_t cut = (low_box[a + 3] + up_box[a]) / 2;
  if (cut < c_low) cut = c_low;
  if (cut > c_up) cut = c_up;
  if (cut <= lo || cut >= hi) return false;
  Object low = o, up = o;
  low.bbox_mm[a + 3] = static_cast<std::int32_t>(cut);
  up.bbox_mm[a] = static_cast<std::int32_t>(cut);
  low.size_mm[a] = low.bbox_mm[a + 3] - low.bbox_mm[a];
  up.size_mm[a] = up.bbox_mm[a + 3] - up.bbox_mm[a];
  std::int64_t n_low = div_round(std::int64_t{o.points} * (cut - lo), hi - lo);
  if (n_low < 1) n_low = 1;
  if (n_low > std::int64_t{o.points} - 1) n_low = std::int64_t{o.points} - 1;
  low.points = static_cast<std::uint32_t>(n_low);
  if (low.points < kSplitMinPoints || o.points - low.points < kSplitMinPoints) return false;
  up.points = o.points - low.points;
  if (a == 0 && o.box_w >= 2) {
    std::int64_t px = o.box_x + div_round(std::int64_t{o.box_w} * (cut - lo), hi - lo);
    if (px < o.box_x + 1) px = o.box_x + 1;
    if (px > o.box_x + o.box_w - 1) px = o.box_x + o.box_w - 1;
    low.box_w = static_cast<std::uint16_t>(px - o.box_x);
    up.box_x = static_cast<std::uint16_t>(px);
    up.box_w = static_cast<std::uint16_t>(o.box_x + o.box_w - px);
  }
  const std::int64_t* c_of_low = i_low ? ci : cm;
  const std::int64_t* c_of_up = i_low ? cm : ci;
  for (std::size_t b = 0; b < 3; ++b) {
    auto clamp_into = [b](std::int64_t v, const Object& h) {
      return static_cast<std::int32_t>(v < h.bbox_mm[b] ? h.bbox_mm[b] : (v > h.bbox_mm[b + 3] ? h.bbox_mm[b + 3] : v));
    };
    low.centroid_mm[b] = clamp_into(c_of_low[b], low);
    up.centroid_mm[b] = clamp_into(c_of_up[b], up);
  }
  o = i_low ? low : up;
  objects->push_back(i_low ? up : low).ignore();  // not full: the caller checked
  const std::size_t n = objects->size() - 1;
  match_of_track_[m] = static_cast<std::int32_t>(n);
  split_half_[j] = true;
  split_half_[n] = true;
  return true;
}
}  // namespace lxg
