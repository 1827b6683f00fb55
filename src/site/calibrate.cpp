#include "lxguard/site/calibrate.h"

#include <cstring>

#include "lxguard/image/band.h"

namespace lxg {
namespace {

Status bad(const char* reason) { return Status(StatusCode::kInvalidArgument, reason); }

std::uint8_t clamp_u8(int v) { return static_cast<std::uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v); }

// Sliding max (or min) over [x - r, x + r] of n values spaced `step` apart, in place; `tmp`
// holds n values. Calibration-time code: plain loops, r is a few pixels.
template <bool kMax>
void window_1d(std::uint8_t* p, std::size_t n, std::size_t step, int r, std::uint8_t* tmp) {
  if (r == 0) return;
  for (std::size_t i = 0; i < n; ++i) tmp[i] = p[i * step];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= static_cast<std::size_t>(r) ? i - static_cast<std::size_t>(r) : 0;
    const std::size_t b = i + static_cast<std::size_t>(r) < n ? i + static_cast<std::size_t>(r) : n - 1;
    std::uint8_t v = tmp[a];
    for (std::size_t j = a + 1; j <= b; ++j) v = kMax ? (tmp[j] > v ? tmp[j] : v) : (tmp[j] < v ? tmp[j] : v);
    p[i * step] = v;
  }
}

template <bool kMax>
void window_2d(std::uint8_t* p, std::uint16_t w, std::uint16_t h, int rx, int rz, std::uint8_t* tmp) {
  for (std::size_t y = 0; y < h; ++y) window_1d<kMax>(p + y * w, w, 1, rx, tmp);
  for (std::size_t x = 0; x < w; ++x) window_1d<kMax>(p + x, h, w, rz, tmp);
}

constexpr int kNoExcess = INT16_MIN;  // a pixel whose band spans 0..255 can never be detected

// How far v lies outside [lo, hi]; negative: inside, by the distance to the nearer end that a
// value can cross (0 and 255 cannot be: v < 0 and v > 255 never happen).
int band_excess(int v, int lo, int hi) {
  if (v > hi) return v - hi;
  if (v < lo) return lo - v;
  const int below = lo > 0 ? v - lo + 1 : 256, above = hi < 255 ? hi - v + 1 : 256;
  const int d = below < above ? below : above;
  return d == 256 ? kNoExcess : -d + 1;
}

}  // namespace

const char* background_mode_name(BackgroundMode mode) {
  return mode == BackgroundMode::kLearned ? "learned" : "golden";
}

bool parse_background_mode(const char* name, BackgroundMode* out) {
  if (std::strcmp(name, "golden") == 0) *out = BackgroundMode::kGolden;
  else if (std::strcmp(name, "learned") == 0) *out = BackgroundMode::kLearned;
  else return false;
  return true;
}

const char* calibration_issue_name(CalibrationIssue issue) {
  switch (issue) {
    case CalibrationIssue::kNone: return "none";
    case CalibrationIssue::kCoverage: return "coverage";
    case CalibrationIssue::kFewReturns: return "few_returns";
    case CalibrationIssue::kNotEmpty: return "not_empty";
    case CalibrationIssue::kMoving: return "moving";
  }
  return "unknown";
}

Status validate(const CalibrationParams& p) {
  if (p.mode != BackgroundMode::kGolden && p.mode != BackgroundMode::kLearned)
    return bad("background.mode: must be golden or learned");
  if (p.frames == 0 || p.frames > kMaxCalibrationFrames)
    return bad("background.calibration_frames: must be 1.." LXG_STRINGIFY(LXG_MAX_CALIBRATION_FRAMES));
  if (p.tolerance_x_px > kMaxTolerancePx || p.tolerance_z_px > kMaxTolerancePx)
    return bad("background.tolerance_px: each must be 0..4");
  if (p.spread_gain_pct > kMaxSpreadGainPct) return bad("background.spread_gain_pct: must be 0..1000");
  if (p.min_returns_pct > 100) return bad("background.min_returns_pct: must be 0..100");
  if (p.max_unstable_pct == 0 || p.max_unstable_pct > 100)
    return bad("background.max_unstable_pct: must be 1..100");
  if (p.min_coverage_pct > 100) return bad("min_coverage_pct: must be 0..100");
  return Status::ok();
}

Status validate(const UpdateParams& p) {
  if (p.quiet_s > kMaxUpdateSeconds) return bad("background.update_quiet_s: must be 0..86400");
  if (p.interval_s == 0 || p.interval_s > kMaxUpdateSeconds)
    return bad("background.update_interval_s: must be 1..86400");
  if (p.step == 0) return bad("background.update_step: must be 1..255");
  return Status::ok();
}

std::uint32_t background_update(Background* bg, ConstImageView frame_smoothed,
                                const BitImage& foreground, std::uint8_t step) {
  if (bg == nullptr || !bg->valid() || frame_smoothed.width != bg->width ||
      frame_smoothed.height != bg->height || foreground.width != bg->width ||
      foreground.height != bg->height || frame_smoothed.data == nullptr)
    return 0;
  std::uint32_t changed = 0;
  for (std::size_t y = 0; y < bg->height; ++y) {
    const std::uint8_t* f = frame_smoothed.row(y);
    std::uint8_t* r = bg->smoothed + y * bg->width;
    const std::uint32_t* fg = foreground.row(y);
    for (std::size_t x = 0; x < bg->width; ++x) {
      if ((fg[x >> 5] >> (x & 31)) & 1u) continue;  // never absorb what was detected
      const int d = static_cast<int>(f[x]) - r[x];
      if (d == 0) continue;
      const int move = d > step ? step : d < -step ? -step : d;
      r[x] = static_cast<std::uint8_t>(r[x] + move);
      ++changed;
    }
  }
  if (changed) bg->above_threshold = -1;  // the band follows the reference
  return changed;
}

Status Calibrator::begin(const CalibrationParams& params, std::uint16_t width, std::uint16_t height,
                         const DetectParams& detect, const ObjectParams& objects) {
  width_ = height_ = 0;
  LXG_TRY(validate(params));
  if (width == 0 || height == 0 || width > kMaxImageWidth || height > kMaxImageHeight)
    return bad("calibration: image size must be 1..256 x 1..256");
  params_ = params;
  detect_ = detect;
  objects_ = objects;
  report_ = CalibrationReport{};
  report_.mode = params.mode;
  report_.limit_area_x2 = 2 * objects.min_area;
  width_ = width;
  height_ = height;
  return Status::ok();
}

Status Calibrator::refuse(CalibrationIssue issue, int sweep, const char* reason) {
  report_.issue = issue;
  report_.failed_sweep = static_cast<std::int16_t>(sweep);
  return Status(StatusCode::kFailedPrecondition, reason);
}

Status Calibrator::add_sweep(ConstImageView raw, const FrameStats& stats, std::uint32_t frame,
                             GaussianScratch* scratch) {
  if (!started()) return Status(StatusCode::kFailedPrecondition, "calibration: not started");
  if (complete()) return Status(StatusCode::kFailedPrecondition, "calibration: already has its sweeps");
  if (raw.width != width_ || raw.height != height_)
    return bad("calibration: sweep size differs from the image size");
  const int k = report_.sweeps;
  SweepCheck& c = report_.sweep[k];
  c = SweepCheck{};
  c.frame = frame;
  c.t_us = stats.t_us;
  c.points = stats.points;
  c.returns = stats.returns;
  c.coverage_pct = stats.coverage_pct;
  if (stats.points_dropped > 0)
    return refuse(CalibrationIssue::kCoverage, k, "calibration: a sweep lost points (frame buffer full)");
  if (stats.coverage_pct < params_.min_coverage_pct)
    return refuse(CalibrationIssue::kCoverage, k, "calibration: a sweep covered too little of the field of view");
  LXG_TRY(gaussian11(raw, ImageView{sweeps_[k], width_, height_, width_}, scratch));
  if (k > 0) {
    std::uint32_t changed = 0;
    for (std::size_t i = 0; i < pixels(); ++i) {
      const int d = sweeps_[k][i] - sweeps_[k - 1][i];
      changed += (d > detect_.threshold) | (-d > detect_.threshold);
    }
    c.changed_px = changed;
  }
  ++report_.sweeps;
  return Status::ok();
}

// e.lo/e.hi = the tolerant envelope of every sweep but `skip` (-1: all), e.lower/e.upper its band
// at threshold t. With one sweep there is nothing to learn from: no tolerance (the paper).
void Calibrator::envelope(const Envelope& e, int skip, std::uint8_t t) {
  const std::size_t n = pixels();
  const int count = report_.sweeps - (skip >= 0 ? 1 : 0);
  std::memset(e.lo, 255, n);
  std::memset(e.hi, 0, n);
  for (int k = 0; k < report_.sweeps; ++k) {
    if (k == skip) continue;
    const std::uint8_t* s = sweeps_[k];
    for (std::size_t i = 0; i < n; ++i) {
      if (s[i] < e.lo[i]) e.lo[i] = s[i];
      if (s[i] > e.hi[i]) e.hi[i] = s[i];
    }
  }
  if (count >= 2) {
    // extra from each pixel's own spread, kept in e.upper while the windows run.
    for (std::size_t i = 0; i < n; ++i)
      e.upper[i] = clamp_u8(static_cast<int>((static_cast<std::uint32_t>(params_.spread_gain_pct) *
                                                 static_cast<std::uint32_t>(e.hi[i] - e.lo[i]) + 99) / 100));
    window_2d<true>(e.hi, width_, height_, params_.tolerance_x_px, params_.tolerance_z_px, row_);
    window_2d<false>(e.lo, width_, height_, params_.tolerance_x_px, params_.tolerance_z_px, row_);
    for (std::size_t i = 0; i < n; ++i) {
      e.hi[i] = clamp_u8(e.hi[i] + e.upper[i]);
      e.lo[i] = clamp_u8(e.lo[i] - e.upper[i]);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    e.lower[i] = clamp_u8(e.lo[i] - t);
    e.upper[i] = clamp_u8(e.hi[i] + t);
  }
}

// Sweep k against the band of the others, through the detection chain.
Status Calibrator::check_sweep(const Envelope& e, int k, DetectScratch* scratch) {
  SweepCheck& c = report_.sweep[k];
  envelope(e, k, detect_.threshold);
  const ConstImageView s(sweeps_[k], width_, height_, width_);
  LXG_TRY(band_bits(s, ConstImageView(e.lower, width_, height_, width_),
                    ConstImageView(e.upper, width_, height_, width_), &scratch->binary));
  int excess = kNoExcess;
  std::uint32_t outside = 0;
  for (std::size_t i = 0; i < pixels(); ++i) {
    const int x = band_excess(sweeps_[k][i], e.lower[i], e.upper[i]);
    if (x > excess) excess = x;
    outside += x > 0;
  }
  c.outside_px = outside;
  c.max_excess = static_cast<std::int16_t>(excess);
  LXG_TRY(dilate_bits(scratch->binary, &scratch->dilated, detect_.dilate_iterations, &scratch->dilate));
  ComponentList comps;
  const Status st = find_external_components(scratch->dilated, &scratch->ccl, &comps);
  std::uint32_t largest = 0;
  std::uint16_t kept = 0;
  for (const Component& comp : comps) {
    const auto a = static_cast<std::uint32_t>(area_x2(comp, objects_.area_measure));  // <= 2 x 256 x 256
    if (a > largest) largest = a;
    kept = static_cast<std::uint16_t>(kept + component_kept(comp, objects_));
  }
  if (st.code() == StatusCode::kResourceExhausted) kept = static_cast<std::uint16_t>(kept + 1);  // too many to be empty
  else LXG_TRY(st);
  c.largest_area_x2 = largest;
  c.detections = kept;
  return Status::ok();
}

Status Calibrator::finish(Background* out, DetectScratch* scratch) {
  if (!complete()) return Status(StatusCode::kFailedPrecondition, "calibration: not enough sweeps");
  if (out == nullptr || scratch == nullptr) return bad("calibration: no output or scratch");
  const int n_sweeps = report_.sweeps;
  // The envelopes live in out's planes (calibrate.h): out is no model until it is written whole.
  out->width = out->height = 0;
  const Envelope e{out->tolerance_down, out->tolerance_up, out->lower, out->upper};

  // Coverage against the median sweep: a blocked window returns much less.
  std::uint32_t returns[kMaxCalibrationFrames];
  for (int k = 0; k < n_sweeps; ++k) returns[k] = report_.sweep[k].returns;
  for (int i = 1; i < n_sweeps; ++i)
    for (int j = i; j > 0 && returns[j] < returns[j - 1]; --j) {
      const std::uint32_t tmp = returns[j];
      returns[j] = returns[j - 1];
      returns[j - 1] = tmp;
    }
  const std::uint64_t median_returns = returns[(n_sweeps - 1) / 2];
  for (int k = 0; k < n_sweeps; ++k)
    if (std::uint64_t{report_.sweep[k].returns} * 100 < median_returns * params_.min_returns_pct)
      return refuse(CalibrationIssue::kFewReturns, k,
                    "calibration: a sweep has far fewer returns than the others (blocked or dirty window?)");

  // Leave-one-out: each against a model of at least two others, as the final model is built.
  report_.leave_one_out = n_sweeps >= 3;
  if (report_.leave_one_out) {
    int failing = 0, first_failing = -1;
    std::uint64_t outside_total = 0;
    std::uint32_t lit = 0;
    for (std::size_t i = 0; i < pixels(); ++i) {
      bool any = false;
      for (int k = 0; k < n_sweeps && !any; ++k) any = sweeps_[k][i] != 0;
      lit += any;
    }
    for (int k = 0; k < n_sweeps; ++k) {
      LXG_TRY(check_sweep(e, k, scratch));
      const SweepCheck& c = report_.sweep[k];
      if (c.max_excess > report_.worst_excess) report_.worst_excess = c.max_excess;
      if (c.largest_area_x2 > report_.worst_area_x2) report_.worst_area_x2 = c.largest_area_x2;
      outside_total += c.outside_px;
      if (c.detections > 0) {
        ++failing;
        if (first_failing < 0) first_failing = k;
      }
    }
    const bool unstable = lit > 0 && outside_total * 100 > std::uint64_t{params_.max_unstable_pct} * lit * n_sweeps;
    if (2 * failing >= n_sweeps || unstable)
      return refuse(CalibrationIssue::kMoving, first_failing >= 0 ? first_failing : 0,
                    "calibration: the scene was moving (the sweeps disagree with each other)");
    if (failing > 0)
      return refuse(CalibrationIssue::kNotEmpty, first_failing,
                    "calibration: a sweep is not empty (it holds a detection the others do not)");
  }

  // The model of all sweeps: reference = median, tolerance from the envelope.
  envelope(e, -1, detect_.threshold);
  const std::size_t n = pixels();
  out->width = width_;
  out->height = height_;
  std::uint8_t v[kMaxCalibrationFrames];
  std::uint32_t lit = 0, tolerant = 0;
  std::uint64_t band_sum = 0;
  std::uint8_t max_up = 0, max_down = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < n_sweeps; ++k) {
      std::uint8_t x = sweeps_[k][i];
      int j = k;
      for (; j > 0 && v[j - 1] > x; --j) v[j] = v[j - 1];
      v[j] = x;
    }
    const std::uint8_t r = v[(n_sweeps - 1) / 2];
    out->smoothed[i] = r;
    // (e.hi and e.lo are these very planes: each pixel is read before it is written.)
    const std::uint8_t up = clamp_u8(e.hi[i] - r), down = clamp_u8(r - e.lo[i]);
    out->tolerance_up[i] = up;
    out->tolerance_down[i] = down;
    if (up > max_up) max_up = up;
    if (down > max_down) max_down = down;
    tolerant += (up | down) != 0;
    if (v[n_sweeps - 1] != 0) {
      ++lit;
      band_sum += e.upper[i] - e.lower[i] + 1u;
    }
  }
  int in_sample = kNoExcess;
  for (int k = 0; k < n_sweeps; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      const int x = band_excess(sweeps_[k][i], e.lower[i], e.upper[i]);
      if (x > in_sample) in_sample = x;
    }
  report_.in_sample_excess = static_cast<std::int16_t>(in_sample);
  background_changed(out);
  report_.lit_px = lit;
  report_.tolerant_px = tolerant;
  report_.max_tolerance_up = max_up;
  report_.max_tolerance_down = max_down;
  report_.mean_band_x16 = lit ? static_cast<std::uint32_t>(band_sum * 16 / lit) : 0;
  return Status::ok();
}

}  // namespace lxg
