// range_gate: per-ray background subtraction in range, learned in calibration, in front of the
// paper's XZ chain (learned mode only).
//
// Why: the XZ projection loses depth. A pedestrian walking in line (in XZ) with a static pole
// lands on the pole's pixels, lit in the learned background with a wide tolerance band, and
// vanishes into them; no threshold can fix that. Along the pedestrian's own rays, though, the
// pole is metres behind. So a CR point is *foreground* only when it lies clearly in front of the
// static surface its own ray saw during calibration; background points are not rasterised, and
// the XZ chain (gaussian, band, dilation, ccl, min area) filters what noise remains.
//
// Table: one cell per laser (16) and azimuth bin of kRangeGateBinCdeg (0.2 deg, 1800 bins: the
// VLP-16 fires every ~0.2 deg at 600 rpm, 0.1 at 300, 0.4 at 1200), each holding the static
// range in the sensor's own unit, 2 mm (uint16, up to 131 m; 0 = no static range). Ranges are
// the lidar's own distances (before the pose), so the table does not depend on the pose. The
// firmware keeps the bins of the field of view's window only (kRangeGateBins, RangeGateWindow);
// a calibration file holds the whole turn.
//
// Learning, from the CR points of N sweeps (RangeGateLearner):
//   1. per sweep and cell, the nearest return;
//   2. per sweep, widened over the neighbouring bins (b - 1, b, b + 1, wrapping at 0/360 deg):
//      the nearest return of the three. The firing azimuths shift between sweeps by up to a
//      step, so one surface lands in neighbouring bins from sweep to sweep;
//   3. per cell, the static range is the nearest of those N values that at least min_sweeps of
//      them support: lie within [v, v + margin]. One raindrop or a bird passing during
//      calibration is seen in one sweep only and cannot make a cell "static at 2 m" and hide
//      everything behind it. A too-near static range is the dangerous direction (it hides
//      targets: false negatives); a too-far one, or none, only lets static points through to
//      the XZ chain, whose band model (learned on gated sweeps) absorbs them.
//   A cell no sweep supports has no static range: every CR point there is foreground.
//   5. how often each ray returns: per cell, the sweeps (of the gate's and then the band model's,
//      2N in all, widened as in 2) that saw a return. A cell that returned in some of them but
//      not all is *unsteady*: a dark or grazing surface at the edge of the sensor's reach (on
//      the real vlp16-go capture, laser 3 at 160.8 deg read 7.6 m in 3 of 10 calibration sweeps,
//      laser 1 at 166.9 deg 5.23 m in 1), rain, or a return that comes and goes with the firing
//      phase. Its nearest return then bounds what is evidence there (deep(), below): a return of
//      that surface again, or near it, is not evidence; something clearly in front of it is.
//      One byte per cell: that range in kUnsteadyUnitMm steps (0: steady or never returned).
// Decision: foreground when distance < static - margin (margin_mm, 200 mm by default; the
// VLP-16 scatters by about +-3 cm, the support rule and widening take the nearest, so the
// surface's own returns stay well behind static - margin). The margin also gives the support
// tolerance of the learning, and is part of the learned gate (a calibration file carries it):
// the band model behind it was learned with exactly that cut.
//
// The gate is never updated after calibration (the guarded background update leaves it alone):
// a stalled car that became "static" in range would hide everything at and behind it for good;
// the XZ band's bounded, guarded update is the only slow adaptation.
//
// A static object present during the whole calibration is learned as background, as with any
// learned background: calibrate on an empty scene (the band model's self-checks still run on the
// gated sweeps that follow).
//
// Memory: 7 bytes per cell in RangeGate (the table, its cut in mm and the unsteady byte: 199 KB
// over the turn, 112 KB over the firmware's window of 1000 bins); RangeGateLearner 2 bytes per
// cell per sweep plus 4 (RangeGateLearnerBuffers, which the Pipeline shares with monitoring's
// scratch), static (step 5's counts, 4 bytes per cell, reuse its tables; with one sweep's
// scratch they hold the first 6 bytes per cell while the band model is learned). Cost per point: one table load and a compare; filter() measured 24 ARM instructions per
// point (Cortex-A7 model, 13 % foreground), about 60k per frame of 2500 CR points.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/limits.h"
#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg {

inline constexpr std::uint32_t kRangeGateBinCdeg = 20;
inline constexpr std::size_t kRangeGateTurnBins = 36000 / kRangeGateBinCdeg;  // 1800
inline constexpr std::size_t kRangeGateTurnCells = kLasers * kRangeGateTurnBins;  // 28800: the calibration file's
// The tables' bins per laser, a build-time capacity (limits.h's rule): the host's cover the whole
// turn; the firmware's an azimuth window (RangeGateWindow) of the configured field of view and
// kRangeGateWindowPad bins on each side, 1000 bins: the paper's 180 deg take 906, and any FoV up
// to kRangeGateMaxFovCdeg (198.6 deg) fits; a gate over a wider FoV is refused naming fov_cdeg
// (a board that needs one sets LXG_RANGE_GATE_BINS=1800 in its board.mk).
#ifndef LXG_RANGE_GATE_BINS
#if defined(LXG_FIRMWARE)
#define LXG_RANGE_GATE_BINS 1000
#else
#define LXG_RANGE_GATE_BINS 1800
#endif
#endif
inline constexpr std::size_t kRangeGateBins = LXG_RANGE_GATE_BINS;
inline constexpr std::size_t kRangeGateCells = kLasers * kRangeGateBins;  // 16000 (firmware), 28800 (host)
// Empty bins on each side of the FoV's in a window: the widening (step 2) reaches one bin past the
// FoV, the fill (step 4) two more, and both wrap at the window's ends as they do at 0/360 deg, so
// that they meet only empty bins there, as over the whole turn: the same gate bit for bit.
inline constexpr std::size_t kRangeGateWindowPad = 3;
inline constexpr std::uint32_t kRangeGateMaxFovCdeg =
    kRangeGateBins >= kRangeGateTurnBins ? 36000u
                                         : static_cast<std::uint32_t>(kRangeGateBins - 2 * kRangeGateWindowPad - 1) * kRangeGateBinCdeg;
static_assert(kRangeGateBins > 2 * kRangeGateWindowPad + 1 && kRangeGateBins <= kRangeGateTurnBins,
              "LXG_RANGE_GATE_BINS: 8..1800");
inline constexpr std::uint32_t kRangeGateUnitMm = 2;                           // the VLP-16's unit
inline constexpr std::uint16_t kMaxRangeMarginMm = 5000;
// The gate learns from the returns of a box kRangeGateGuardMm larger than the CR on every side:
// a surface that straddles the CR's boundary (the ground at the CR floor, a wall at its edge)
// falls inside in some sweeps and outside in others, and its rays must be static in all of them.
inline constexpr std::int32_t kRangeGateGuardMm = 500;
// Reach of the weak-cell fill (step 4 below): 2 bins, 0.4 deg.
inline constexpr std::size_t kRangeGateFillBins = 2;
// The unsteady table's unit (step 5): 0.5 m steps, up to 127 m in a byte.
inline constexpr std::uint32_t kUnsteadyUnitMm = 512;
// The mast's tilt the gate tolerates (knocks of 0.1..0.3 deg, trucks, a slow drift; the
// vibration scenario): a ray tilted by it turns tilt / gap of the way to its neighbour in
// elevation (2 deg on a VLP-16). On far grazing ground, or where a laser's trace runs along an
// edge (a rail's foot over the ballast behind it), that moves its range by more than the margin,
// for as long as the tilt lasts. Each cut is lowered by that range change (at most
// kRangeGateMaxTiltToleranceMm), computed from the table when the gate is set (no state added).
inline constexpr std::uint32_t kRangeGateTiltCdeg = 30;
inline constexpr std::uint32_t kRangeGateMaxTiltToleranceMm = 1000;

struct RangeGateParams {
  bool enabled = true;             // acts in learned mode only (the Pipeline)
  std::uint16_t margin_mm = 200;   // 0..kMaxRangeMarginMm
  std::uint8_t min_sweeps = 2;     // 1..kMaxCalibrationFrames, at most the sweeps learned from
};
// Names the field as the config spells it ("background.range_margin_mm: ...").
Status validate(const RangeGateParams& params);

// Where the tables' bins lie on the turn: bin b of a laser's row is the turn's bin first_bin + b
// (modulo the turn). A table of the whole turn has first_bin 0. kBins is the tables' capacity
// (a parameter so that the tests check a window's arithmetic in every build).
template <std::size_t kBins>
struct RangeGateWindowOf {
  static constexpr std::uint16_t kNone = 0xFFFF;  // no window: the FoV is wider than the tables
  std::uint16_t first_bin = 0;

  bool fits() const { return first_bin != kNone; }
  static Status too_wide() {
    return Status(StatusCode::kInvalidArgument,
                  "fov_cdeg: wider than the range gate's tables hold in this build (LXG_RANGE_GATE_BINS)");
  }
  // The window of a field of view [start, start + width): its first bin kRangeGateWindowPad
  // before the FoV's. too_wide() (naming fov_cdeg, *out without a window) when the FoV is wider
  // than the tables.
  static Status for_fov(std::uint32_t start_cdeg, std::uint32_t width_cdeg, RangeGateWindowOf* out) {
    if constexpr (kBins >= kRangeGateTurnBins) {
      *out = RangeGateWindowOf{};
      return Status::ok();
    } else {
      constexpr std::uint32_t kMaxCdeg = static_cast<std::uint32_t>(kBins - 2 * kRangeGateWindowPad - 1) * kRangeGateBinCdeg;
      if (width_cdeg > kMaxCdeg || start_cdeg >= 36000) {
        out->first_bin = kNone;
        return too_wide();
      }
      const std::uint32_t b = start_cdeg / kRangeGateBinCdeg;
      out->first_bin = static_cast<std::uint16_t>((b + kRangeGateTurnBins - kRangeGateWindowPad) % kRangeGateTurnBins);
      return Status::ok();
    }
  }
  // The table index of a point, or -1 when it has none (laser outside 0..15, azimuth outside
  // 0..35999 or outside the window).
  std::int32_t cell(const Point& p) const {
    if (p.laser >= kLasers || p.azimuth_cdeg >= 36000) return -1;
    std::uint32_t b = p.azimuth_cdeg / kRangeGateBinCdeg;
    if constexpr (kBins < kRangeGateTurnBins) {
      b = b >= first_bin ? b - first_bin : b + kRangeGateTurnBins - first_bin;
      if (b >= kBins) return -1;
    }
    return static_cast<std::int32_t>(p.laser * kBins + b);
  }
  // The table index of a cell of the whole turn (laser * 1800 + bin), or -1 outside the window.
  std::int32_t cell_of_turn(std::size_t turn_cell) const {
    const std::size_t laser = turn_cell / kRangeGateTurnBins, tb = turn_cell % kRangeGateTurnBins;
    const std::size_t b = (tb + kRangeGateTurnBins - first_bin) % kRangeGateTurnBins;
    return b < kBins ? static_cast<std::int32_t>(laser * kBins + b) : -1;
  }
  bool operator==(const RangeGateWindowOf&) const = default;
};
using RangeGateWindow = RangeGateWindowOf<kRangeGateBins>;

// The cell of a point in `window` (the whole turn's by default), or -1 when it has none.
inline std::int32_t range_gate_cell(const Point& p, const RangeGateWindow& window = {}) { return window.cell(p); }
// A distance in the table's unit (rounded down, saturating).
inline std::uint16_t range_gate_units(std::uint32_t distance_mm) {
  const std::uint32_t u = distance_mm / kRangeGateUnitMm;
  return u > 0xFFFFu ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(u);
}

// The gate learns from the first sweeps of a calibration of `calibration_frames`: min_sweeps must
// fit in them. The one check of that rule (config validation, the Pipeline, the learner).
Status validate_gate_sweeps(const RangeGateParams& params, std::uint32_t calibration_frames);

class RangeGate {
 public:
  RangeGate() = default;
  RangeGate(const RangeGate&) = delete;
  RangeGate& operator=(const RangeGate&) = delete;

  void clear();  // (keeps the window)
  bool valid() const { return valid_; }
  std::uint16_t margin_mm() const { return margin_mm_; }
  const RangeGateWindow& window() const { return window_; }
  // Clears the gate and sets the window the next set_turn_le16() reads into (a calibration file).
  void set_window(const RangeGateWindow& window) {
    clear();
    window_ = window;
  }

  // Sets the gate from a table (kRangeGateCells values in `window`, 2 mm units, 0 = none) and
  // its margin.
  Status set(Span<const std::uint16_t> static_range_2mm, std::uint16_t margin_mm, const RangeGateWindow& window = {});
  // The whole turn's table as little-endian bytes (2 x kRangeGateTurnCells), as a calibration
  // file holds it, into `window`: refused when a cell outside it has a static range.
  Status set_turn_le16(ByteSpan static_range_2mm, std::uint16_t margin_mm, const RangeGateWindow& window);
  Span<const std::uint16_t> table() const { return Span<const std::uint16_t>(static_, kRangeGateCells); }
  std::uint32_t static_cells() const { return static_cells_; }
  // The unsteady table (step 5): kRangeGateCells bytes in window(), 0 = steady; set() clears it.
  Status set_unsteady(ByteSpan unsteady);
  // The same over the whole turn (kRangeGateTurnCells bytes, a calibration file's).
  Status set_turn_unsteady(ByteSpan unsteady);
  ByteSpan unsteady() const { return ByteSpan(unsteady_, kRangeGateCells); }
  std::uint32_t unsteady_cells() const { return unsteady_cells_; }

  // True when p lies clearly in front of its cell's static surface, or its cell has none.
  // An invalid gate lets everything through.
  bool foreground(const Point& p) const {
    if (!valid_) return true;
    const std::int32_t c = window_.cell(p);
    if (c < 0) return true;
    // In 2 mm units (distance_mm is even): d / 2 < cut is d / 2 - 1 < cut - 1 for the decoder's
    // d >= 2 (raw 0 is "no return" and never decoded: geom.cpp's window starts at raw 1), and
    // storing cut - 1 lets kNoCut pass even the top unit with one compare per point. A d of 0
    // wraps to the top and is background.
    return (p.distance_mm >> 1) - 1u < cut_[c];
  }

  // How far in front of its cell's static surface p lies is at least depth_mm (true too when the
  // cell has no static range), and in front of the nearest return of an unsteady cell by as much
  // (step 5). The small-object rule (objects.h) takes only such points as evidence: what leaks
  // through the gate from static clutter lies just in front of it, and a ray that returned on
  // some sweeps of the empty scene is no evidence when it returns again.
  bool deep(const Point& p, std::uint32_t depth_mm) const {
    if (!valid_) return true;
    const std::int32_t c = window_.cell(p);
    if (c < 0) return true;
    const std::uint64_t front = std::uint64_t{p.distance_mm} + depth_mm;
    if (unsteady_[c] != 0 && front > std::uint64_t{unsteady_[c] - 1u} * kUnsteadyUnitMm) return false;
    return static_[c] == 0 || front <= std::uint64_t{static_[c]} * kRangeGateUnitMm;
  }
  // The static surface's range in mm of a laser's cell at an azimuth (cdeg), 0 where the cell has
  // none or the gate is invalid. (The segmenter asks whether a gap is a static occluder's shadow.)
  std::uint32_t static_mm(std::uint8_t laser, std::uint32_t azimuth_cdeg) const {
    if (!valid_ || laser >= kLasers || azimuth_cdeg >= 36000) return 0;
    // Through the window: the firmware's tables hold the FoV's bins only, not the turn.
    const std::int32_t c = window_.cell_of_turn(std::size_t{laser} * kRangeGateTurnBins + azimuth_cdeg / kRangeGateBinCdeg);
    return c < 0 ? 0 : std::uint32_t{static_[c]} * kRangeGateUnitMm;
  }

  // Whether a laser's cell at an azimuth (cdeg) returned in any calibration sweep (it has a static
  // range or is unsteady); false for a ray that met nothing in the CR and its guard band (open
  // sky, or ground beyond them), and for an invalid gate. (The airborne rule, airborne.h.)
  bool ever_returned(std::uint8_t laser, std::uint32_t azimuth_cdeg) const {
    if (!valid_ || laser >= kLasers || azimuth_cdeg >= 36000) return false;
    const std::int32_t c = window_.cell_of_turn(std::size_t{laser} * kRangeGateTurnBins + azimuth_cdeg / kRangeGateBinCdeg);
    return c >= 0 && (static_[c] != 0 || unsteady_[c] != 0);
  }

  // Whether a tilt of the sensor may explain p (tilt.h): its cell's static range lies more than
  // edge_mm behind the nearest static range of the lasers just above and below it in elevation
  // (at p's bin and the two beside it), and p no nearer than that range less the margin. False
  // for an invalid gate, a point outside the window or a cell without a static range.
  bool tilt_explained(const Point& p, std::uint32_t edge_mm) const;

  // Moves the points of points[0, n) that are deep (above) to the front, in no particular order;
  // returns how many there are.
  std::size_t partition_deep(Point* points, std::size_t n, std::uint32_t depth_mm) const;

  // Copies the foreground points of `in` into `out` (in order); returns how many it copied.
  // `out` must hold in.size() points; it may be in.data() (filtered in place).
  std::size_t filter(Span<const Point> in, Point* out) const;

 private:
  template <typename Get>
  Status set_with(std::size_t cells, std::uint16_t margin_mm, Get get);

  // static_ in 2 mm units as stored; cut_ = static - margin - tilt tolerance, the first distance
  // that is background, in 2 mm units rounded up, minus 1 (foreground() says why; kNoCut where
  // there is no static range: every point is foreground; 0 where the static range is within the
  // margin of the sensor: every point is background). 16 bits: a cut is at most the static range.
  static constexpr std::uint16_t kNoCut = 0xFFFF;
  std::uint16_t static_[kRangeGateCells]{};
  std::uint16_t cut_[kRangeGateCells]{};
  std::uint8_t unsteady_[kRangeGateCells]{};  // step 5: nearest return / kUnsteadyUnitMm + 1, 0 steady
  std::uint16_t margin_mm_ = 0;
  std::uint32_t static_cells_ = 0;
  std::uint32_t unsteady_cells_ = 0;
  RangeGateWindow window_;
  bool valid_ = false;
};

struct RangeGateSweep {
  std::uint32_t frame = 0;   // the pipeline's frame number
  std::uint32_t points = 0;  // CR points
  std::uint32_t cells = 0;   // cells that saw a return
};

struct RangeGateReport {
  std::uint16_t sweeps = 0;
  RangeGateSweep sweep[kMaxCalibrationFrames];
  std::uint16_t margin_mm = 0;
  std::uint8_t min_sweeps = 0;
  std::uint32_t seen_cells = 0;       // cells some sweep saw a return in (before widening)
  std::uint32_t static_cells = 0;     // cells with a supported static range
  std::uint32_t unsupported_cells = 0;  // cells some sweep saw (widened) that no support made static
  std::uint32_t filled_cells = 0;       // of those, cells the weak-cell fill made static
  std::uint32_t nearest_static_mm = 0;  // over static cells (0: none)
  std::uint16_t counted_sweeps = 0;     // step 5: the sweeps the return counts are over (2N)
  std::uint32_t unsteady_cells = 0;     // cells that returned in some of them, not all
};

// The learner's per-sweep storage (16 x 56 KB + 2 x 56 KB at the host's capacities), apart from
// the learner so that the Pipeline can share it with monitoring's scratch, which never runs while
// the learner holds it (pipeline.h, PhaseBuffers). Everything in it is written before it is read, by
// each learning from begin() on. While the learner counts the band model's sweeps (step 5) it
// uses only the first kRangeGateBandPhaseBytes (`counts`, over table and filled, and nearest[0]):
// the band calibration's buffers lie behind them then (pipeline.h).
//
// Step 5 needs, per cell, how many sweeps returned and their nearest return only as the unsteady
// byte will hold it (kUnsteadyUnitMm steps), so both are bytes: the byte of the nearest return is
// that of the nearest of the bytes (the rounding is monotonic), the same table bit for bit as from
// the 2 mm ranges. Counts are at most 2 x kMaxCalibrationFrames.
struct RangeGateStep5Counts {
  std::uint8_t gate_count[kRangeGateCells];    // the gate's sweeps (kept over band restarts)
  std::uint8_t gate_nearest[kRangeGateCells];  // unsteady_byte(), 0 = none
  std::uint8_t band_count[kRangeGateCells];    // the band model's sweeps (restart_band clears)
  std::uint8_t band_nearest[kRangeGateCells];
};
struct RangeGateLearnerBuffers {
  union {
    struct {
      std::uint16_t table[kRangeGateCells];
      std::uint16_t filled[kRangeGateCells];
    } gate;                       // steps 1..4 (until finish())
    RangeGateStep5Counts counts;  // step 5 (from finish() on)
  } tables;
  std::uint16_t nearest[kMaxCalibrationFrames][kRangeGateCells];  // 2 mm units, 0 = none
};
static_assert(2 * kMaxCalibrationFrames <= 255, "step 5's counts are bytes");
static_assert(sizeof(RangeGateStep5Counts) == 2 * kRangeGateCells * sizeof(std::uint16_t),
              "step 5's counts lie over table and filled");
inline constexpr std::size_t kRangeGateBandPhaseBytes = 3 * kRangeGateCells * sizeof(std::uint16_t);
static_assert(offsetof(RangeGateLearnerBuffers, nearest) + sizeof(RangeGateLearnerBuffers::nearest[0]) ==
                  kRangeGateBandPhaseBytes,
              "step 5 uses the counts and nearest[0], the buffers' first bytes");
// A nearest return (2 mm units, 0 = none) as the unsteady table's byte: 0 none, else
// range / kUnsteadyUnitMm + 1, at most 255.
inline std::uint8_t unsteady_byte(std::uint16_t nearest_2mm) {
  if (nearest_2mm == 0) return 0;
  const std::uint32_t q = std::uint32_t{nearest_2mm} * kRangeGateUnitMm / kUnsteadyUnitMm + 1;
  return static_cast<std::uint8_t>(q > 255 ? 255 : q);
}

class RangeGateLearner {
 public:
  // `buffers` is borrowed for the learner's life; only while started() does the learner use it.
  explicit RangeGateLearner(RangeGateLearnerBuffers& buffers) : buffers_(buffers) {}
  RangeGateLearner(const RangeGateLearner&) = delete;
  RangeGateLearner& operator=(const RangeGateLearner&) = delete;

  // Starts learning from `sweeps` sweeps (1..kMaxCalibrationFrames), into tables of `window`
  // (the gate finish() writes has it).
  Status begin(const RangeGateParams& params, std::uint16_t sweeps, const RangeGateWindow& window = {});
  bool started() const { return target_ > 0; }
  bool complete() const { return started() && report_.sweeps >= target_; }
  void abort() {
    target_ = 0;
    band_ = false;
    open_ = Open::kNone;
  }

  // The CR points of one fully seen sweep (`frame` its number): open_sweep(frame),
  // add_points(points) and commit_sweep() at once.
  Status add_sweep(Span<const Point> points, std::uint32_t frame);
  // One sweep in parts (a frame the Pipeline packs as it comes, pipeline.h): open_sweep() (a
  // gate sweep) or open_band_sweep() (while counting_band()), add_points() for each part in any
  // order (a nearest return per cell does not mind), commit_sweep() once the sweep proved fully
  // seen. A sweep not committed is forgotten by the next open, abort() or restart_band().
  Status open_sweep(std::uint32_t frame);
  Status open_band_sweep();
  void add_points(Span<const Point> points);
  Status commit_sweep();
  // Writes the learned gate into *out (kFailedPrecondition unless complete()). The return
  // counts (step 5) go on over the band model's sweeps: add_band_sweep() each, restart_band()
  // when that phase restarts, finish_unsteady() when it completed.
  Status finish(RangeGate* out);
  bool counting_band() const { return band_; }
  void add_band_sweep(Span<const Point> points);
  void restart_band();
  // Sets out's unsteady table from the counts (kFailedPrecondition unless counting_band()).
  Status finish_unsteady(RangeGate* out);

  const RangeGateReport& report() const { return report_; }

 private:
  void fill_weak_cells();
  // One sweep's widened nearest return per cell (near) folded into counts and nearest (as
  // unsteady_byte()).
  void count_sweep(const std::uint16_t* near, std::uint8_t* count, std::uint8_t* nearest) const;

  RangeGateParams params_;
  RangeGateWindow window_;
  std::uint16_t target_ = 0;
  RangeGateReport report_;
  RangeGateLearnerBuffers& buffers_;
  std::uint16_t (&nearest_)[kMaxCalibrationFrames][kRangeGateCells] = buffers_.nearest;
  std::uint16_t (&table_)[kRangeGateCells] = buffers_.tables.gate.table;
  std::uint16_t (&filled_)[kRangeGateCells] = buffers_.tables.gate.filled;
  // Step 5, after finish() (the tables above are then free): counts_ over them, nearest_[0] one
  // band sweep's scratch.
  RangeGateStep5Counts& counts_ = buffers_.tables.counts;
  bool band_ = false;
  std::uint16_t band_sweeps_ = 0;
  enum class Open : std::uint8_t { kNone, kGate, kBand };  // the sweep open_sweep() opened
  Open open_ = Open::kNone;
};

// A learner with buffers of its own (tools and tests; the Pipeline shares them).
struct RangeGateLearnerStorage {
  RangeGateLearnerBuffers learner_buffers;
};
class OwnedRangeGateLearner : private RangeGateLearnerStorage, public RangeGateLearner {
 public:
  OwnedRangeGateLearner() : RangeGateLearner(learner_buffers) {}
};

}  // namespace lxg
