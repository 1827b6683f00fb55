// Segments: see include/lxguard/scene/segments.h for the contract.

#include "lxguard/scene/segments.h"

#include "lxguard/base/union_find.h"

#include <limits>

#include "lxguard/base/fixed.h"
#include "lxguard/base/limits.h"
#include "lxguard/ingest/geom.h"
#include "lxguard/scene/clusters.h"
#include "lxguard/scene/isolated.h"

namespace lxg {
namespace {

static_assert(kMaxSegmentPoints <= 0xFFFF, "parent_ holds 16-bit indices (0xFFFF: none)");
constexpr std::uint16_t kNone = 0xFFFF;
// slot_ values from kResidual up name a residual group (kResidual + its index in residuals_).
constexpr std::uint16_t kResidual = 0x8000;
static_assert(kMaxSegments <= kResidual && kMaxSegments < kNone - kResidual, "segment and residual slots apart");

// The ray of a point, in one place (the compact point may store them differently).
inline std::uint8_t laser_of(const Point& p) { return p.laser; }
inline std::uint16_t azimuth_of(const Point& p) { return p.azimuth_cdeg; }

std::int64_t sin_q30(std::uint32_t cdeg) { return kSinQ30[cdeg]; }
std::int64_t cos_q30(std::uint32_t cdeg) { return kSinQ30[cdeg + 9000]; }

// The beam angle between lasers next in elevation, `daz` cdeg apart in azimuth:
// sqrt(spacing^2 + daz^2), to within 1 cdeg for daz <= kMaxSegmentGapCdeg.
std::uint32_t vertical_psi_cdeg(std::uint32_t daz) {
  return kLaserSpacingCdeg + (daz * daz + kLaserSpacingCdeg) / (2 * kLaserSpacingCdeg);
}
static_assert(kLaserSpacingCdeg + (kMaxSegmentGapCdeg * kMaxSegmentGapCdeg + kLaserSpacingCdeg) / (2 * kLaserSpacingCdeg) <= 400,
              "same_object takes psi up to 4 deg");

// A static surface must stand this much nearer than both returns to cast the shadow between
// them (the static range is a per-cell minimum over calibration sweeps, itself scattered).
constexpr std::uint32_t kShadowMarginMm = 500;

// Whether a static surface nearer than `range_mm` (by the margin) stands in every range-gate cell
// of `laser` strictly between azimuth `from` and `from + daz` (a static occluder's shadow:
// segments.h); a gap with any cell open to the background is a real gap.
bool shadow_between(const RangeGate& gate, std::uint8_t laser, std::uint32_t from, std::uint32_t daz, std::uint32_t range_mm) {
  bool any = false;
  for (std::uint32_t step = kRangeGateBinCdeg; step < daz; step += kRangeGateBinCdeg) {
    const std::uint32_t s = gate.static_mm(laser, (from + step) % 36000);
    if (s == 0 || s + kShadowMarginMm >= range_mm) return false;
    any = true;
  }
  return any;
}

Segment empty_segment() {
  Segment s;
  s.bbox_mm = {std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max(),
               std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::min(),
               std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::min()};
  return s;
}

void add_point(Segment* s, const Point& p) {
  const std::int32_t v[3] = {p.x_mm, p.y_mm, p.z_mm};
  for (std::size_t a = 0; a < 3; ++a) {
    if (v[a] < s->bbox_mm[a]) s->bbox_mm[a] = v[a];
    if (v[a] > s->bbox_mm[a + 3]) s->bbox_mm[a + 3] = v[a];
    s->sum_mm[a] += v[a];
  }
  ++s->points;
}

void set_centroid(Segment* s) {
  for (std::size_t a = 0; a < 3; ++a)
    s->centroid_mm[a] = static_cast<std::int32_t>(div_round(s->sum_mm[a], std::int64_t{s->points}));
}

// The larger of a segment's extents in x and y.
std::int32_t plan_extent_mm(const Segment& s) {
  const std::int32_t ex = s.bbox_mm[3] - s.bbox_mm[0], ey = s.bbox_mm[4] - s.bbox_mm[1];
  return ex > ey ? ex : ey;
}

}  // namespace

Status validate(const SegmentParams& p) {
  if (p.theta_cdeg == 0 || p.theta_cdeg > 8900)
    return Status(StatusCode::kInvalidArgument, "segments.theta_cdeg: must be 1..8900");
  if (p.max_jump_mm == 0 || p.max_jump_mm > 10000)
    return Status(StatusCode::kInvalidArgument, "segments.max_jump_mm: must be 1..10000");
  if (p.max_gap_cdeg == 0 || p.max_gap_cdeg > kMaxSegmentGapCdeg)
    return Status(StatusCode::kInvalidArgument, "segments.max_gap_cdeg: must be 1..200");
  if (p.min_points == 0) return Status(StatusCode::kInvalidArgument, "segments.min_points: must be 1..255");
  if (p.merge_gap_mm > 2000) return Status(StatusCode::kInvalidArgument, "segments.merge_gap_mm: must be 0..2000");
  if (p.occluded_gap_cdeg > kMaxSegmentGapCdeg)
    return Status(StatusCode::kInvalidArgument, "segments.occluded_gap_cdeg: must be 0..200");
  return Status::ok();
}

bool same_object(std::uint32_t range_a_mm, std::uint32_t range_b_mm, std::uint32_t psi_cdeg, const SegmentParams& params) {
  const std::uint32_t d1 = range_a_mm > range_b_mm ? range_a_mm : range_b_mm;
  const std::uint32_t d2 = range_a_mm > range_b_mm ? range_b_mm : range_a_mm;
  if (d1 - d2 > params.max_jump_mm) return false;
  if (psi_cdeg > 400) psi_cdeg = 400;
  // d2 sin(psi) cos(theta) > sin(theta) (d1 - d2 cos(psi)), both sides in Q14 mm x Q30:
  // d <= 2^32 mm would not fit, but a VLP-16 range is < 2^18 mm (131 m in 2 mm units), so each
  // term is < 2^18 x 2^30 = 2^48 before the shift and < 2^32 x 2^30 after it.
  const std::int64_t along = (std::int64_t{d2} * sin_q30(psi_cdeg)) >> 16;
  const std::int64_t across = ((std::int64_t{d1} << 30) - std::int64_t{d2} * cos_q30(psi_cdeg)) >> 16;
  if (across <= 0) return true;  // beta >= 90 deg
  return along * cos_q30(params.theta_cdeg) > across * sin_q30(params.theta_cdeg);
}

std::uint16_t Segmenter::root(std::uint16_t i) { return union_find_root(parent_, i); }

void Segmenter::run(Span<const Point> points, const SegmentParams& params, const RangeGate* gate) {
  segments_.clear();
  residuals_.clear();
  residual_overflow_ = false;
  overflow_ = points.size() > kMaxSegmentPoints;
  const std::size_t n = overflow_ ? kMaxSegmentPoints : points.size();
  points_ = static_cast<std::uint32_t>(n);
  // The range image's last column: per elevation rank, the last return seen on that laser.
  std::uint16_t last[kLasers];
  for (std::uint16_t& l : last) l = kNone;
  auto link = [&](std::uint16_t a, std::uint16_t b) {
    const std::uint16_t ra = root(a), rb = root(b);
    if (ra != rb) parent_[ra > rb ? ra : rb] = ra < rb ? ra : rb;  // the root is the earliest return
  };
  for (std::size_t i = 0; i < (n + 7) / 8; ++i) bridged_[i] = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::uint16_t>(i);
    parent_[k] = k;
    const Point& p = points[i];
    if (laser_of(p) >= kLasers) continue;  // (no ray: a return of its own)
    const std::uint8_t rank = elevation_rank(laser_of(p));
    // Same laser, a few firings back; then the lasers just below and above.
    const std::uint16_t q = last[rank];
    if (q != kNone) {
      const std::uint32_t daz = forward_cdeg(azimuth_of(points[q]), azimuth_of(p));
      const bool near = daz <= params.max_gap_cdeg ||
                        (gate != nullptr && daz <= params.occluded_gap_cdeg &&
                         shadow_between(*gate, laser_of(p), azimuth_of(points[q]), daz,
                                        points[q].distance_mm < p.distance_mm ? points[q].distance_mm : p.distance_mm));
      if (near && same_object(points[q].distance_mm, p.distance_mm, daz, params)) {
        link(q, k);
        if (daz > params.max_gap_cdeg) bridged_[k >> 3] = static_cast<std::uint8_t>(bridged_[k >> 3] | (1u << (k & 7)));
      }
    }
    for (int d = -1; d <= 1; d += 2) {
      const int r = rank + d;
      if (r < 0 || r >= static_cast<int>(kLasers)) continue;
      const std::uint16_t v = last[r];
      if (v == kNone) continue;
      // Either order: the neighbour's return may be of this firing or of one before.
      const std::uint32_t fwd = forward_cdeg(azimuth_of(points[v]), azimuth_of(p));
      const std::uint32_t daz = fwd > 18000u ? 36000u - fwd : fwd;
      if (daz <= params.max_gap_cdeg && same_object(points[v].distance_mm, p.distance_mm, vertical_psi_cdeg(daz), params))
        link(v, k);
    }
    last[rank] = k;
  }
  // Count per root, then give the roots with enough returns a slot, in order of their first return.
  for (std::size_t i = 0; i < n; ++i) slot_[i] = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t r = root(static_cast<std::uint16_t>(i));
    if (slot_[r] < 0xFFFF) ++slot_[r];
  }
  // Groups under min_points go to residuals_ (slots kResidual + index), so that make_objects can
  // still account for every return under a kept box.
  for (std::size_t i = 0; i < n; ++i) {
    if (parent_[i] != i) continue;
    const Segment s = empty_segment();
    if (slot_[i] < params.min_points) {
      if (!residuals_.push_back(s).is_ok()) {
        residual_overflow_ = true;
        slot_[i] = kNone;
        continue;
      }
      slot_[i] = static_cast<std::uint16_t>(kResidual + residuals_.size() - 1);
      continue;
    }
    if (!segments_.push_back(s).is_ok()) {
      overflow_ = true;
      slot_[i] = kNone;
      continue;
    }
    slot_[i] = static_cast<std::uint16_t>(segments_.size() - 1);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t sl = slot_[root(static_cast<std::uint16_t>(i))];
    if (sl == kNone) continue;
    add_point(sl >= kResidual ? &residuals_[sl - kResidual] : &segments_[sl], points[i]);
  }
  for (SegmentList* list : {&segments_, &residuals_})
    for (std::size_t k = 0; k < list->size(); ++k) set_centroid(&(*list)[k]);
  split_bodies(points, n, params);
}

void Segmenter::split_bodies(Span<const Point> points, std::size_t n, const SegmentParams& params) {
  // Candidates: as wide as two people, as tall as one (segments.h).
  std::size_t m = 0;
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    candidate_of_[k] = 0xFF;
    const Segment& s = segments_[k];
    const std::int32_t w = plan_extent_mm(s);
    if (m == kMaxSplitCandidates || w < kSplitMinWidthMm || w > kSplitMaxWidthMm ||
        s.bbox_mm[5] - s.bbox_mm[2] < kSplitMinHeightMm || s.points < 2u * params.min_points)
      continue;
    SplitCandidate& c = split_[m];
    c.segment = static_cast<std::uint16_t>(k);
    c.sxx = c.sxy = c.syy = 0;
    c.cut = false;
    c.bridges = 0;
    for (std::uint8_t& h : c.hist) h = 0;
    candidate_of_[k] = static_cast<std::uint8_t>(m++);
  }
  if (m == 0) return;
  // A segment joined across a static occluder's shadow on several lasers (a post in front of a
  // person: every laser on it is cut) has its gap explained: not split. (One or two such links
  // are a rail's top or a kerb in front of a group, which the rule also bridges.)
  for (std::size_t i = 0; i < n; ++i) {
    if ((bridged_[i >> 3] & (1u << (i & 7))) == 0) continue;
    const std::uint16_t sl = slot_[root(static_cast<std::uint16_t>(i))];
    if (sl < kResidual && candidate_of_[sl] != 0xFF && ++split_[candidate_of_[sl]].bridges >= kSplitMaxBridges) candidate_of_[sl] = 0xFF;
  }
  auto candidate = [&](std::size_t i) -> SplitCandidate* {
    const std::uint16_t sl = slot_[root(static_cast<std::uint16_t>(i))];
    if (sl >= kResidual || candidate_of_[sl] == 0xFF) return nullptr;  // (kNone is above kResidual)
    return &split_[candidate_of_[sl]];
  };
  // The principal axis in plan: the covariance of x, y about the centroid.
  for (std::size_t i = 0; i < n; ++i) {
    SplitCandidate* c = candidate(i);
    if (c == nullptr) continue;
    const Segment& s = segments_[c->segment];
    const std::int64_t dx = points[i].x_mm - s.centroid_mm[0], dy = points[i].y_mm - s.centroid_mm[1];
    c->sxx += dx * dx;
    c->sxy += dx * dy;
    c->syy += dy * dy;
  }
  for (std::size_t j = 0; j < m; ++j) {
    SplitCandidate& c = split_[j];
    const std::int64_t pts = segments_[c.segment].points;
    // Per return (each term below kSplitMaxWidthMm^2 x 2), so that the squares fit in 64 bits.
    const std::int64_t a = c.sxx / pts, b = c.sxy / pts, d = c.syy / pts;
    const std::int64_t half = (a - d) / 2;
    const auto r = static_cast<std::int64_t>(isqrt(static_cast<std::uint64_t>(half * half + b * b)));
    const std::int64_t lambda = (a + d) / 2 + r;  // the larger eigenvalue
    std::int64_t vx = a >= d ? lambda - d : b, vy = a >= d ? b : lambda - a;
    if (vx == 0 && vy == 0) vx = 1;
    const auto len = static_cast<std::int64_t>(isqrt(static_cast<std::uint64_t>(vx * vx + vy * vy)));
    c.ux_q12 = static_cast<std::int32_t>(div_round(vx * 4096, len > 0 ? len : 1));
    c.uy_q12 = static_cast<std::int32_t>(div_round(vy * 4096, len > 0 ? len : 1));
  }
  constexpr std::int32_t kHalfSpanMm = static_cast<std::int32_t>(kSplitBins / 2) * kSplitBinMm;
  auto along_mm = [&](const SplitCandidate& c, const Point& p) -> std::int32_t {
    const Segment& s = segments_[c.segment];
    const std::int64_t t = (std::int64_t{p.x_mm - s.centroid_mm[0]} * c.ux_q12 + std::int64_t{p.y_mm - s.centroid_mm[1]} * c.uy_q12);
    return static_cast<std::int32_t>(round_shift_symmetric(t, 12));
  };
  auto bin_of = [&](std::int32_t t) -> std::size_t {
    const std::int32_t b = (t + kHalfSpanMm) / kSplitBinMm;
    return b < 0 ? 0 : (b >= static_cast<std::int32_t>(kSplitBins) ? kSplitBins - 1 : static_cast<std::size_t>(b));
  };
  for (std::size_t i = 0; i < n; ++i) {
    SplitCandidate* c = candidate(i);
    if (c == nullptr) continue;
    std::uint8_t& h = c->hist[bin_of(along_mm(*c, points[i]))];
    if (h < 0xFF) ++h;
  }
  // The longest run of empty bins between occupied ones; enough on either side.
  bool any = false;
  for (std::size_t j = 0; j < m; ++j) {
    SplitCandidate& c = split_[j];
    std::size_t lo = 0, hi = kSplitBins;
    while (lo < kSplitBins && c.hist[lo] == 0) ++lo;
    while (hi > lo && c.hist[hi - 1] == 0) --hi;
    std::size_t best_start = 0, best_len = 0;
    std::uint32_t below = 0, best_below = 0;
    for (std::size_t b = lo; b < hi;) {
      if (c.hist[b] != 0) {
        below += c.hist[b++];
        continue;
      }
      std::size_t e = b;
      while (e < hi && c.hist[e] == 0) ++e;
      if (e - b > best_len) {
        best_start = b;
        best_len = e - b;
        best_below = below;
      }
      b = e;
    }
    const auto gap_mm = static_cast<std::int32_t>(best_len) * kSplitBinMm;
    const auto left_mm = static_cast<std::int32_t>(best_start - lo) * kSplitBinMm;
    const auto right_mm = static_cast<std::int32_t>(hi - best_start - best_len) * kSplitBinMm;
    if (gap_mm < kSplitGapMm || left_mm < kSplitMinPieceMm || right_mm < kSplitMinPieceMm || best_below < params.min_points ||
        below - best_below < params.min_points)
      continue;
    c.cut = true;
    c.cut_mm = static_cast<std::int32_t>(best_start + best_len / 2) * kSplitBinMm - kHalfSpanMm;
    for (Segment& piece : c.piece) piece = empty_segment();
    any = true;
  }
  if (!any) return;
  for (std::size_t i = 0; i < n; ++i) {
    SplitCandidate* c = candidate(i);
    if (c == nullptr || !c->cut) continue;
    add_point(&c->piece[along_mm(*c, points[i]) >= c->cut_mm ? 1 : 0], points[i]);
  }
  // Both pieces standing bodies: the segment becomes the first piece, the second is appended.
  for (std::size_t j = 0; j < m; ++j) {
    SplitCandidate& c = split_[j];
    if (!c.cut || segments_.full()) continue;
    bool bodies = true;
    for (const Segment& piece : c.piece) bodies = bodies && piece.bbox_mm[5] - piece.bbox_mm[2] >= kSplitMinHeightMm;
    if (!bodies) continue;
    for (Segment& piece : c.piece) {
      set_centroid(&piece);
      piece.split_of = c.segment;
    }
    segments_[c.segment] = c.piece[0];
    segments_.push_back(c.piece[1]).ignore();  // not full: checked above
  }
}

namespace {

// The gap between two intervals (0 when they overlap).
std::int64_t gap_mm(std::int32_t a0, std::int32_t a1, std::int32_t b0, std::int32_t b1) {
  if (b0 > a1) return std::int64_t{b0} - a1;
  if (a0 > b1) return std::int64_t{a0} - b1;
  return 0;
}

// Two standing bodies (segments.h): tall, no wider than a person.
bool body(const Segment& s) {
  return s.bbox_mm[5] - s.bbox_mm[2] >= kBodyMinHeightMm && plan_extent_mm(s) <= kBodyMaxWidthMm;
}

bool close_in_plan(const Segment& a, const Segment& b, std::uint16_t merge_gap_mm) {
  if (a.split_of != kNotSplit && a.split_of == b.split_of) return false;  // the halves of a split
  if (body(a) && body(b)) return false;
  return gap_mm(a.bbox_mm[0], a.bbox_mm[3], b.bbox_mm[0], b.bbox_mm[3]) <= merge_gap_mm &&
         gap_mm(a.bbox_mm[1], a.bbox_mm[4], b.bbox_mm[1], b.bbox_mm[4]) <= merge_gap_mm;
}

// The plan distance between two boxes, as the larger of the gaps in x and in y.
std::int64_t plan_gap_mm(const Segment& a, const Segment& b) {
  const std::int64_t gx = gap_mm(a.bbox_mm[0], a.bbox_mm[3], b.bbox_mm[0], b.bbox_mm[3]);
  const std::int64_t gy = gap_mm(a.bbox_mm[1], a.bbox_mm[4], b.bbox_mm[1], b.bbox_mm[4]);
  return gx > gy ? gx : gy;
}

// Whether the low piece `piece` may join `host` as a piece of one vehicle (segments.h): one of
// them as long as a vehicle, neither a standing body, at most kVehicleMergeGapMm apart. (Two
// cyclists riding abreast are each long and tall: never pieces of each other.)
bool vehicle_piece(const Segment& host, const Segment& piece) {
  return piece.bbox_mm[5] - piece.bbox_mm[2] < kBodyMinHeightMm &&
         (plan_extent_mm(host) >= kVehicleMinLengthMm || plan_extent_mm(piece) >= kVehicleMinLengthMm) && !body(host) &&
         !body(piece) && plan_gap_mm(host, piece) <= kVehicleMergeGapMm;
}

void absorb(Segment* into, const Segment& s) {
  for (std::size_t a = 0; a < 3; ++a) {
    if (s.bbox_mm[a] < into->bbox_mm[a]) into->bbox_mm[a] = s.bbox_mm[a];
    if (s.bbox_mm[a + 3] > into->bbox_mm[a + 3]) into->bbox_mm[a + 3] = s.bbox_mm[a + 3];
    into->sum_mm[a] += s.sum_mm[a];
  }
  into->points += s.points;
}

}  // namespace

Status Segmenter::make_objects(Span<const Object> kept, const RasterMap& map, const SegmentParams& params,
                               ObjectList* out) {
  out->clear();
  if (!map.valid()) return Status(StatusCode::kInvalidArgument, "segments: invalid raster map");
  const SegmentList& segments = segments_;
  bool* const taken = taken_;
  Component* const box = box_;
  std::uint16_t* const mine = mine_;   // the segments under this box, in segment order
  Segment* const merged = merged_;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    taken[k] = false;
    const Segment& s = segments[k];
    box[k] = pixel_box_of(map, s.bbox_mm[0], s.bbox_mm[3], s.bbox_mm[2], s.bbox_mm[5]);
  }
  // Residual groups the list could not hold: their returns cannot be accounted for, so the
  // frame keeps the chain's own objects (every return under a kept box is then reported).
  if (residual_overflow_) {
    for (const Object& ko : kept)
      if (!out->push_back(ko).is_ok())
        return Status(StatusCode::kResourceExhausted, "segments: more objects than kMaxObjects");
    return Status::ok();
  }
  const SegmentList& residuals = residuals_;
  bool* const residual_taken = residual_taken_;
  Component* const residual_box = residual_box_;
  for (std::size_t k = 0; k < residuals.size(); ++k) {
    residual_taken[k] = false;
    const Segment& s = residuals[k];
    residual_box[k] = pixel_box_of(map, s.bbox_mm[0], s.bbox_mm[3], s.bbox_mm[2], s.bbox_mm[5]);
  }
  Status st = Status::ok();
  auto add = [&](const Object& o) {
    if (!out->push_back(o).is_ok() && st.is_ok())
      st = Status(StatusCode::kResourceExhausted, "segments: more objects than kMaxObjects");
  };
  for (const Object& ko : kept) {
    const Component kb{ko.box_x, ko.box_y, ko.box_w, ko.box_h, 0, 0};
    bool any = false;
    std::size_t n = 0;
    for (std::size_t k = 0; k < segments.size(); ++k) {
      if (!boxes_meet(box[k], kb)) continue;
      any = true;  // (a segment an earlier box took still speaks for this one: not reported twice)
      if (taken[k]) continue;
      taken[k] = true;
      mine[n++] = static_cast<std::uint16_t>(k);
    }
    if (!any) {
      add(ko);  // too few returns for a segment, or none (the shadow case): as the chain saw it
      continue;
    }
    // Merge the close ones: each segment joins the first object it is close to, and a segment
    // that bridges two objects folds the later into the earlier (repeated until none changes).
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) merged[m++] = segments[mine[i]];
    auto remove = [&](std::size_t b) {
      for (std::size_t c = b + 1; c < m; ++c) merged[c - 1] = merged[c];
      --m;
    };
    for (bool again = true; again;) {
      again = false;
      for (std::size_t a = 0; a < m && !again; ++a)
        for (std::size_t b = a + 1; b < m && !again; ++b) {
          if (!close_in_plan(merged[a], merged[b], params.merge_gap_mm)) continue;
          absorb(&merged[a], merged[b]);
          remove(b);
          again = true;
        }
    }
    // Then a vehicle's low pieces, farther apart (segments.h): each joins the nearest object it
    // may be a piece of, and only after the close merges are done, so that a piece never widens
    // an object towards a neighbour that the close rule would then take in (a cyclist's wheel
    // seen beside the cyclist riding abreast, then that cyclist).
    for (bool again = true; again;) {
      again = false;
      for (std::size_t b = 0; b < m && !again; ++b) {
        std::size_t best = m;
        for (std::size_t a = 0; a < m; ++a)
          if (a != b && vehicle_piece(merged[a], merged[b]) &&
              (best == m || plan_gap_mm(merged[a], merged[b]) < plan_gap_mm(merged[best], merged[b])))
            best = a;
        if (best == m) continue;
        absorb(&merged[best], merged[b]);
        remove(b);
        again = true;
      }
    }
    // The residual returns under this box (groups under min_points) each join the nearest object
    // of this box in plan. Why: the chain kept this box because of all its returns, and the frame
    // metric (REFERENCE.md section 5) asks every target to be covered by some reported box; a
    // target with one or two returns (far, dark, half hidden) beside a well-seen one would
    // otherwise vanish from the report although the chain saw it. Joining, not an object of
    // their own: near a segment the few returns are most likely a part of it the range image cut
    // off (an arm, a wheel arch); far from it they are as often clutter the gate let through
    // (the edge of a post: measured, such objects of their own made 160 of 21,600 held-out
    // frames false positives), and a box widened by a return or two still matches its target
    // (3D overlap) with a centroid that hardly moves. When the box's segments were all taken by
    // an earlier box, the residual returns together are its object.
    Segment rest;
    bool have_rest = false;
    for (std::size_t k = 0; k < residuals.size(); ++k) {
      if (residual_taken[k] || !boxes_meet(residual_box[k], kb)) continue;
      residual_taken[k] = true;
      const Segment& g = residuals[k];
      std::size_t best = 0;
      for (std::size_t i = 1; i < m; ++i)
        if (plan_gap_mm(merged[i], g) < plan_gap_mm(merged[best], g)) best = i;
      if (m > 0) {
        absorb(&merged[best], g);
      } else if (have_rest) {
        absorb(&rest, g);
      } else {
        rest = g;
        have_rest = true;
      }
    }
    if (have_rest) merged[m++] = rest;  // (m was 0)
    for (std::size_t i = 0; i < m; ++i) {
      const Segment& s = merged[i];
      const Component pb = pixel_box_of(map, s.bbox_mm[0], s.bbox_mm[3], s.bbox_mm[2], s.bbox_mm[5]);
      Object o;
      o.box_x = pb.x;
      o.box_y = pb.y;
      o.box_w = pb.w;
      o.box_h = pb.h;
      o.component = ko.component;
      o.points = s.points;
      o.bbox_mm = s.bbox_mm;
      for (std::size_t a = 0; a < 3; ++a) {
        o.size_mm[a] = s.bbox_mm[a + 3] - s.bbox_mm[a];
        o.centroid_mm[a] = static_cast<std::int32_t>(div_round(s.sum_mm[a], std::int64_t{s.points}));
      }
      add(o);
    }
  }
  return st;
}

}  // namespace lxg
