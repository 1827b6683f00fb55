#include "lxguard/scene/range_gate.h"

#include <cstring>

#include "lxguard/base/byte_io.h"
#include "lxguard/ingest/geom.h"
#include "lxguard/scene/isolated.h"

namespace lxg {

Status validate(const RangeGateParams& p) {
  if (p.margin_mm > kMaxRangeMarginMm)
    return Status(StatusCode::kInvalidArgument, "background.range_margin_mm: must be 0..5000");
  if (p.min_sweeps == 0 || p.min_sweeps > kMaxCalibrationFrames)
    return Status(StatusCode::kInvalidArgument, "background.range_min_sweeps: must be 1.." LXG_STRINGIFY(LXG_MAX_CALIBRATION_FRAMES));
  return Status::ok();
}

void RangeGate::clear() {
  valid_ = false;
  static_cells_ = 0;
  margin_mm_ = 0;
  std::memset(unsteady_, 0, sizeof unsteady_);
  unsteady_cells_ = 0;
}

Status RangeGate::set_unsteady(ByteSpan unsteady) {
  if (!valid_) return Status(StatusCode::kFailedPrecondition, "range gate: no gate to add return counts to");
  if (unsteady.size() != kRangeGateCells)
    return Status(StatusCode::kInvalidArgument, "range gate: unsteady table is not the gate's size");
  std::uint32_t n = 0;
  for (std::size_t i = 0; i < kRangeGateCells; ++i) {
    unsteady_[i] = unsteady[i];
    n += unsteady[i] != 0 ? 1u : 0u;
  }
  unsteady_cells_ = n;
  return Status::ok();
}

Status RangeGate::set_turn_unsteady(ByteSpan unsteady) {
  if (!valid_) return Status(StatusCode::kFailedPrecondition, "range gate: no gate to add return counts to");
  if (unsteady.size() != kRangeGateTurnCells)
    return Status(StatusCode::kInvalidArgument, "range gate: unsteady table is not 16 lasers x 1800 bins");
  std::memset(unsteady_, 0, sizeof unsteady_);
  std::uint32_t n = 0;
  for (std::size_t t = 0; t < kRangeGateTurnCells; ++t) {
    if (unsteady[t] == 0) continue;
    const std::int32_t c = window_.cell_of_turn(t);
    if (c < 0) {
      clear();
      return Status(StatusCode::kInvalidArgument, "range gate: unsteady cells outside the field of view's window (fov_cdeg)");
    }
    unsteady_[c] = unsteady[t];
    ++n;
  }
  unsteady_cells_ = n;
  return Status::ok();
}

namespace {
// The lasers next to each laser in elevation (below, above; -1 at the fan's ends) and the gap to
// them in cdeg, from the VLP-16's table (a Puck Hi-Res's gaps are 2/3 of these, so its
// tolerance comes out 2/3 of the intended one: on the safe side for detection).
struct ElevationNeighbours {
  std::int8_t below[kLasers];
  std::int8_t above[kLasers];
  std::int16_t gap_below_cdeg[kLasers];
  std::int16_t gap_above_cdeg[kLasers];
};
ElevationNeighbours elevation_neighbours() {
  ElevationNeighbours n{};
  const std::int16_t* e = kVlp16Geometry.elevation_cdeg;
  for (std::size_t l = 0; l < kLasers; ++l) {
    n.below[l] = n.above[l] = -1;
    for (std::size_t k = 0; k < kLasers; ++k) {
      if (e[k] < e[l] && (n.below[l] < 0 || e[k] > e[static_cast<std::size_t>(n.below[l])])) n.below[l] = static_cast<std::int8_t>(k);
      if (e[k] > e[l] && (n.above[l] < 0 || e[k] < e[static_cast<std::size_t>(n.above[l])])) n.above[l] = static_cast<std::int8_t>(k);
    }
    if (n.below[l] >= 0) n.gap_below_cdeg[l] = static_cast<std::int16_t>(e[l] - e[static_cast<std::size_t>(n.below[l])]);
    if (n.above[l] >= 0) n.gap_above_cdeg[l] = static_cast<std::int16_t>(e[static_cast<std::size_t>(n.above[l])] - e[l]);
  }
  return n;
}

// The range change a small tilt of the sensor (kRangeGateTiltCdeg) gives at cell c, in mm: its
// cut is lowered by it. A tilt of kRangeGateTiltCdeg turns the ray a fraction tilt / gap of the
// way to its neighbour in elevation; on a smooth receding surface (ground, ballast) its range
// moves about that fraction of the way to the neighbour's, and where the laser's trace runs along
// an edge (a rail's foot over the ballast behind it) the edge's crossing slides along the trace.
// Only a nearer neighbour matters: a farther range is background anyway.
std::uint32_t tilt_tolerance_mm(const ElevationNeighbours& n, const std::uint16_t* static_range, std::size_t c) {
  if (kRangeGateTiltCdeg == 0) return 0;
  const std::size_t l = c / kRangeGateBins, b = c % kRangeGateBins;
  std::uint32_t tol = 0;
  const std::int8_t nb[2] = {n.below[l], n.above[l]};
  const std::int16_t gap[2] = {n.gap_below_cdeg[l], n.gap_above_cdeg[l]};
  for (int i = 0; i < 2; ++i) {
    if (nb[i] < 0 || gap[i] <= 0) continue;
    const std::uint16_t r = static_range[static_cast<std::size_t>(nb[i]) * kRangeGateBins + b];
    if (r == 0 || r >= static_range[c]) continue;
    const std::uint32_t nearer_mm = (std::uint32_t{static_range[c]} - r) * kRangeGateUnitMm;
    const std::uint32_t t = nearer_mm * kRangeGateTiltCdeg / static_cast<std::uint32_t>(gap[i]);
    if (t > tol) tol = t;
  }
  return tol > kRangeGateMaxTiltToleranceMm ? kRangeGateMaxTiltToleranceMm : tol;
}
}  // namespace

template <typename Get>
Status RangeGate::set_with(std::size_t cells_given, std::uint16_t margin_mm, Get get) {
  clear();
  if (cells_given != kRangeGateCells)
    return Status(StatusCode::kInvalidArgument, "range gate: table size is not the gate's (16 lasers x kRangeGateBins)");
  if (margin_mm > kMaxRangeMarginMm)
    return Status(StatusCode::kInvalidArgument, "background.range_margin_mm: must be 0..5000");
  std::uint32_t cells = 0;
  for (std::size_t i = 0; i < kRangeGateCells; ++i) {
    static_[i] = get(i);
    cells += static_[i] != 0;
  }
  const ElevationNeighbours n = elevation_neighbours();
  for (std::size_t i = 0; i < kRangeGateCells; ++i) {
    if (static_[i] == 0) {
      cut_[i] = kNoCut;
      continue;
    }
    const std::uint32_t s_mm = std::uint32_t{static_[i]} * kRangeGateUnitMm;
    std::uint32_t cut_mm = s_mm > margin_mm ? s_mm - margin_mm : 0;
    const std::uint32_t tol = cut_mm == 0 ? 0 : tilt_tolerance_mm(n, static_, i);
    cut_mm = cut_mm > tol ? cut_mm - tol : 0;
    // Distances are even (2 mm units), so d < cut_mm exactly when d / 2 < ceil(cut_mm / 2); stored
    // minus 1 (at most 65,534, below kNoCut), and a cut of 0 as 1: no d >= 2 is below either.
    const std::uint32_t cut_units = (cut_mm + 1) / kRangeGateUnitMm;
    cut_[i] = static_cast<std::uint16_t>(cut_units == 0 ? 0 : cut_units - 1);
  }
  margin_mm_ = margin_mm;
  static_cells_ = cells;
  valid_ = true;
  return Status::ok();
}


Status RangeGate::set(Span<const std::uint16_t> table, std::uint16_t margin_mm, const RangeGateWindow& window) {
  window_ = window;
  return set_with(table.size(), margin_mm, [&](std::size_t i) { return table[i]; });
}

Status RangeGate::set_turn_le16(ByteSpan bytes, std::uint16_t margin_mm, const RangeGateWindow& window) {
  window_ = window;
  if (!window.fits()) {
    clear();
    return RangeGateWindow::too_wide();
  }
  if (bytes.size() != 2 * kRangeGateTurnCells)
    return Status(StatusCode::kInvalidArgument, "range gate: table size is not 16 lasers x 1800 bins");
  // A file made for this FoV has static ranges within its window only (fov_cdeg is part of its
  // geometry); each window cell then reads its turn cell.
  std::uint32_t outside = 0;
  for (std::size_t t = 0; t < kRangeGateTurnCells; ++t)
    if (window.cell_of_turn(t) < 0 && load_le16(bytes.data() + 2 * t) != 0) ++outside;
  if (outside != 0) {
    clear();
    return Status(StatusCode::kInvalidArgument, "range gate: static cells outside the field of view's window (fov_cdeg)");
  }
  return set_with(kRangeGateCells, margin_mm, [&](std::size_t i) {
    const std::size_t laser = i / kRangeGateBins, b = i % kRangeGateBins;
    const std::size_t t = laser * kRangeGateTurnBins + (window.first_bin + b) % kRangeGateTurnBins;
    return load_le16(bytes.data() + 2 * t);
  });
}

std::size_t RangeGate::filter(Span<const Point> in, Point* out) const {
  std::size_t n = 0;
  if (!valid_) {
    if (!in.empty() && out != in.data()) std::memmove(out, in.data(), in.size() * sizeof(Point));
    return in.size();
  }
  // Most CR points of a site are background: copy only the foreground ones.
  for (const Point& p : in)
    if (foreground(p)) out[n++] = p;
  return n;
}

bool RangeGate::tilt_explained(const Point& p, std::uint32_t edge_mm) const {
  if (!valid_) return false;
  const std::int32_t c = window_.cell(p);
  if (c < 0 || static_[c] == 0) return false;
  const std::size_t b = static_cast<std::size_t>(c) % kRangeGateBins;
  const std::uint8_t rank = elevation_rank(static_cast<std::uint8_t>(p.laser));
  std::uint32_t nearest = 0;  // 2 mm units, 0 = none
  for (int d = -1; d <= 1; d += 2) {
    if ((d < 0 && rank == 0) || (d > 0 && rank + 1u >= kLasers)) continue;
    const std::size_t row = std::size_t{laser_of_rank(static_cast<std::uint8_t>(rank + d))} * kRangeGateBins;
    for (std::size_t k = b == 0 ? 0 : b - 1; k <= b + 1 && k < kRangeGateBins; ++k) {
      const std::uint32_t v = static_[row + k];
      if (v != 0 && (nearest == 0 || v < nearest)) nearest = v;
    }
  }
  if (nearest == 0) return false;
  const std::uint64_t near_mm = std::uint64_t{nearest} * kRangeGateUnitMm;
  if (std::uint64_t{static_[c]} * kRangeGateUnitMm <= near_mm + edge_mm) return false;
  return std::uint64_t{p.distance_mm} + margin_mm_ >= near_mm;
}

std::size_t RangeGate::partition_deep(Point* points, std::size_t n, std::uint32_t depth_mm) const {
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!deep(points[i], depth_mm)) continue;
    if (i != k) {
      const Point t = points[k];
      points[k] = points[i];
      points[i] = t;
    }
    ++k;
  }
  return k;
}

Status validate_gate_sweeps(const RangeGateParams& params, std::uint32_t calibration_frames) {
  if (params.min_sweeps > calibration_frames)
    return Status(StatusCode::kInvalidArgument,
                  "background.range_min_sweeps: must be at most background.calibration_frames");
  return Status::ok();
}

Status RangeGateLearner::begin(const RangeGateParams& params, std::uint16_t sweeps, const RangeGateWindow& window) {
  target_ = 0;
  band_ = false;
  window_ = window;
  LXG_TRY(validate(params));
  if (!window.fits()) return RangeGateWindow::too_wide();
  if (sweeps == 0 || sweeps > kMaxCalibrationFrames)
    return Status(StatusCode::kInvalidArgument, "background.calibration_frames: must be 1.." LXG_STRINGIFY(LXG_MAX_CALIBRATION_FRAMES));
  LXG_TRY(validate_gate_sweeps(params, sweeps));
  params_ = params;
  report_ = RangeGateReport{};
  report_.margin_mm = params.margin_mm;
  report_.min_sweeps = params.min_sweeps;
  target_ = sweeps;
  return Status::ok();
}

Status RangeGateLearner::add_sweep(Span<const Point> points, std::uint32_t frame) {
  LXG_TRY(open_sweep(frame));
  add_points(points);
  return commit_sweep();
}

Status RangeGateLearner::open_band_sweep() {
  open_ = Open::kNone;
  if (!band_) return Status(StatusCode::kFailedPrecondition, "range gate: not counting the band model's sweeps");
  std::memset(nearest_[0], 0, sizeof nearest_[0]);  // step 5: one band sweep's nearest returns
  open_ = Open::kBand;
  return Status::ok();
}

Status RangeGateLearner::open_sweep(std::uint32_t frame) {
  open_ = Open::kNone;
  if (!started()) return Status(StatusCode::kFailedPrecondition, "range gate: learning not started");
  if (complete()) return Status(StatusCode::kFailedPrecondition, "range gate: already has its sweeps");
  const std::uint16_t k = report_.sweeps;
  std::memset(nearest_[k], 0, sizeof nearest_[k]);
  report_.sweep[k] = RangeGateSweep{};
  report_.sweep[k].frame = frame;
  open_ = Open::kGate;
  return Status::ok();
}

void RangeGateLearner::add_points(Span<const Point> points) {
  if (open_ == Open::kNone) return;
  const bool gate = open_ == Open::kGate;
  std::uint16_t* near = gate ? nearest_[report_.sweeps] : nearest_[0];
  std::uint32_t cells = 0;
  for (const Point& p : points) {
    const std::int32_t c = window_.cell(p);
    if (c < 0) continue;
    std::uint16_t u = range_gate_units(p.distance_mm);
    if (u == 0) u = 1;  // (0 means "none"; a return at 0..1 mm is still a return)
    std::uint16_t& v = near[c];
    if (v == 0) ++cells;
    if (v == 0 || u < v) v = u;
  }
  if (gate) {
    RangeGateSweep& s = report_.sweep[report_.sweeps];
    s.points += static_cast<std::uint32_t>(points.size());
    s.cells += cells;
  }
}

Status RangeGateLearner::commit_sweep() {
  const Open open = open_;
  open_ = Open::kNone;
  if (open == Open::kGate) {
    ++report_.sweeps;
  } else if (open == Open::kBand) {
    count_sweep(nearest_[0], counts_.band_count, counts_.band_nearest);
    ++band_sweeps_;
  } else {
    return Status(StatusCode::kFailedPrecondition, "range gate: no sweep open");
  }
  return Status::ok();
}

namespace {

// The nearest nonzero of three values (0 when all are 0).
inline std::uint16_t nearest3(std::uint16_t a, std::uint16_t b, std::uint16_t c) {
  std::uint16_t m = 0;
  for (std::uint16_t v : {a, b, c})
    if (v != 0 && (m == 0 || v < m)) m = v;
  return m;
}

}  // namespace

void RangeGateLearner::fill_weak_cells() {
  // From the supported table only (filled cells do not fill others): a fill never reaches
  // further than kRangeGateFillBins from a surface that was seen steadily.
  std::memcpy(filled_, table_, sizeof table_);
  report_.filled_cells = 0;
  const std::uint16_t n = report_.sweeps;
  const std::uint32_t tol = params_.margin_mm / kRangeGateUnitMm;
  constexpr std::int32_t kBins = static_cast<std::int32_t>(kRangeGateBins);
  constexpr std::int32_t kReach = static_cast<std::int32_t>(kRangeGateFillBins);
  for (std::int32_t l = 0; l < static_cast<std::int32_t>(kLasers); ++l) {
    const std::uint16_t* row = table_ + l * kBins;
    for (std::int32_t b = 0; b < kBins; ++b) {
      if (row[b] != 0) continue;
      const std::size_t c = static_cast<std::size_t>(l * kBins + b);
      const std::size_t lo = static_cast<std::size_t>(l * kBins + (b == 0 ? kBins - 1 : b - 1));
      const std::size_t hi = static_cast<std::size_t>(l * kBins + (b + 1 == kBins ? 0 : b + 1));
      // The cell's own (widened) values, each checked against the supported neighbours; the
      // first agreement wins, the farther of the two (the one that hides less).
      std::uint16_t s = 0;
      for (std::uint16_t k = 0; k < n && s == 0; ++k) {
        const std::uint16_t v = nearest3(nearest_[k][lo], nearest_[k][c], nearest_[k][hi]);
        if (v == 0) continue;
        for (std::int32_t d = -kReach; d <= kReach && s == 0; ++d) {
          const std::uint16_t u = row[(b + d + kBins) % kBins];
          if (u == 0) continue;
          const std::uint32_t gap = v > u ? std::uint32_t{v} - u : std::uint32_t{u} - v;
          if (gap <= tol) s = v > u ? v : u;
        }
      }
      if (s == 0) continue;
      filled_[c] = s;
      ++report_.filled_cells;
    }
  }
  std::memcpy(table_, filled_, sizeof table_);
}

Status RangeGateLearner::finish(RangeGate* out) {
  if (!complete()) return Status(StatusCode::kFailedPrecondition, "range gate: learning not complete");
  const std::uint16_t n = report_.sweeps;
  const std::uint32_t tol = params_.margin_mm / kRangeGateUnitMm;
  report_.seen_cells = report_.static_cells = report_.unsupported_cells = 0;
  report_.nearest_static_mm = 0;
  std::uint16_t nearest_static = 0;
  for (std::size_t l = 0; l < kLasers; ++l) {
    for (std::size_t b = 0; b < kRangeGateBins; ++b) {
      const std::size_t c = l * kRangeGateBins + b;
      const std::size_t lo = l * kRangeGateBins + (b == 0 ? kRangeGateBins - 1 : b - 1);
      const std::size_t hi = l * kRangeGateBins + (b + 1 == kRangeGateBins ? 0 : b + 1);
      // Per sweep, the nearest return of the bin and its neighbours, sorted ascending.
      std::uint16_t v[kMaxCalibrationFrames];
      std::size_t m = 0;
      bool seen = false;
      for (std::uint16_t k = 0; k < n; ++k) {
        seen = seen || nearest_[k][c] != 0;
        const std::uint16_t w = nearest3(nearest_[k][lo], nearest_[k][c], nearest_[k][hi]);
        if (w == 0) continue;
        std::size_t i = m++;
        for (; i > 0 && v[i - 1] > w; --i) v[i] = v[i - 1];
        v[i] = w;
      }
      report_.seen_cells += seen ? 1u : 0u;
      // The nearest value that at least min_sweeps values support (within [v, v + tol]).
      std::uint16_t s = 0;
      for (std::size_t i = 0; i < m && s == 0; ++i) {
        std::size_t j = i;
        while (j < m && std::uint32_t{v[j]} <= std::uint32_t{v[i]} + tol) ++j;
        if (j - i >= params_.min_sweeps) s = v[i];
      }
      table_[c] = s;
      if (s != 0) {
        ++report_.static_cells;
        if (nearest_static == 0 || s < nearest_static) nearest_static = s;
      } else if (m > 0) {
        ++report_.unsupported_cells;
      }
    }
  }
  fill_weak_cells();
  report_.nearest_static_mm = std::uint32_t{nearest_static} * kRangeGateUnitMm;
  LXG_TRY(out->set(Span<const std::uint16_t>(table_, kRangeGateCells), params_.margin_mm, window_));
  // Step 5 over the gate's sweeps; the band model's sweeps follow (add_band_sweep).
  std::memset(counts_.gate_count, 0, sizeof counts_.gate_count);
  std::memset(counts_.gate_nearest, 0, sizeof counts_.gate_nearest);
  for (std::uint16_t k = 0; k < n; ++k) count_sweep(nearest_[k], counts_.gate_count, counts_.gate_nearest);
  band_ = true;
  restart_band();
  return Status::ok();
}

void RangeGateLearner::count_sweep(const std::uint16_t* near, std::uint8_t* count, std::uint8_t* nearest) const {
  for (std::size_t l = 0; l < kLasers; ++l) {
    for (std::size_t b = 0; b < kRangeGateBins; ++b) {
      const std::size_t c = l * kRangeGateBins + b;
      const std::size_t lo = l * kRangeGateBins + (b == 0 ? kRangeGateBins - 1 : b - 1);
      const std::size_t hi = l * kRangeGateBins + (b + 1 == kRangeGateBins ? 0 : b + 1);
      const std::uint16_t w = nearest3(near[lo], near[c], near[hi]);
      if (w == 0) continue;
      ++count[c];
      const std::uint8_t q = unsteady_byte(w);
      if (nearest[c] == 0 || q < nearest[c]) nearest[c] = q;
    }
  }
}

void RangeGateLearner::restart_band() {
  // The band counts use counts_ and nearest_[0]: kRangeGateBandPhaseBytes, no more.
  open_ = Open::kNone;
  if (!band_) return;
  band_sweeps_ = 0;
  std::memset(counts_.band_count, 0, sizeof counts_.band_count);
  std::memset(counts_.band_nearest, 0, sizeof counts_.band_nearest);
}

void RangeGateLearner::add_band_sweep(Span<const Point> points) {
  if (!band_) return;
  open_band_sweep().ignore();  // (opens: band_)
  add_points(points);
  commit_sweep().ignore();
}

Status RangeGateLearner::finish_unsteady(RangeGate* out) {
  if (!band_) return Status(StatusCode::kFailedPrecondition, "range gate: no return counts");
  const std::uint32_t sweeps = std::uint32_t{report_.sweeps} + band_sweeps_;
  std::uint32_t unsteady = 0;
  // (nearest_[0] is free now: the table is built there.)
  std::uint8_t* table = reinterpret_cast<std::uint8_t*>(nearest_[0]);
  for (std::size_t c = 0; c < kRangeGateCells; ++c) {
    const std::uint32_t count = std::uint32_t{counts_.gate_count[c]} + counts_.band_count[c];
    std::uint8_t v = 0;
    if (count > 0 && count < sweeps) {
      // The nearest of the two bytes: 0 is none (a cell counted in one phase only).
      const std::uint8_t g = counts_.gate_nearest[c], b = counts_.band_nearest[c];
      v = g == 0 ? b : b == 0 ? g : g < b ? g : b;
      ++unsteady;
    }
    table[c] = v;
  }
  report_.counted_sweeps = static_cast<std::uint16_t>(sweeps);
  report_.unsteady_cells = unsteady;
  band_ = false;
  return out->set_unsteady(ByteSpan(table, kRangeGateCells));
}

}  // namespace lxg
