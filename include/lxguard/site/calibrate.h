// calibrate: the background model a node learns from its own site (the CALIBRATE operation),
// its self-checks, and the guarded slow update.
//
// The paper takes one golden frame and one global threshold (9), tuned offline for a site whose
// CR was nearly empty. At a real crossing the CR holds thousands of static returns (rails,
// sleepers, a relay hut, posts), and the sensor never draws them twice the same: the azimuth of
// each firing moves by up to one step from sweep to sweep and ranges scatter by centimetres, so
// the crosses of the raster land a pixel over, and edges of the smoothed image change by tens of
// levels. One golden frame at threshold 9 then raises an alarm on every sweep (measured on the
// real captures and the simulated crossing: see the calibration test and the report in README).
//
// Learned model (mode kLearned), from N sweeps of the empty scene, smoothed (S_1 .. S_N):
//   reference      R   = per-pixel median of S_k (lower median for even N)
//   envelope       lo  = min_k S_k,  hi = max_k S_k
//   tolerance      a pixel's band reaches the envelope of its neighbours within tolerance_x_px
//                  columns and tolerance_z_px rows (a return may land that far over), widened by
//                  spread_gain_pct of the pixel's own spread hi - lo (what N sweeps saw is not all
//                  the sensor does):
//                    hi' = max over the window of hi + extra,  lo' = min over the window of lo - extra,
//                    extra = ceil(spread_gain_pct * (hi - lo) / 100)
//                  stored as tolerance_up = hi' - R and tolerance_down = R - lo' (detect.h).
// At threshold t the band is [lo' - t, hi' + t]: the global threshold stays the margin above
// the learned envelope, and pixels that never saw a return keep the paper's threshold, so a
// small object over open ground is found exactly as before. Where nothing varies and there is
// one sweep (N = 1, or mode kGolden) the tolerance is zero and detection is the paper's chain
// bit for bit (detect.h, band.h).
//
// Self-checks (Calibrator::finish), each refusal naming the sweep (report().failed_sweep):
//   - coverage: every sweep fully seen (FoV coverage, no points dropped) and with at least
//     min_returns_pct of the median sweep's returns (a blocked or dirty window);
//   - leave-one-out: each sweep is tested against the model built from the others, with the
//     full detection chain (band, dilation, components, area limit). A sweep that raises a
//     detection holds something the others do not: "not empty". When at least half the sweeps
//     do, or on average more than max_unstable_pct of the lit pixels leave the others' band,
//     the scene itself was moving (wind in vegetation, a vibrating mount, a drifting sensor).
// The report gives the margin: how far the sweeps stayed below detection in the leave-one-out
// test (the largest excess over the others' band, negative when every pixel stayed inside, and
// the largest component against the area limit).
//
// Memory: the N smoothed sweeps (kMaxCalibrationFrames images), static in CalibratorBuffers
// (1 MB at the largest image, 128 KB at the firmware's), given to the Calibrator
// (OwnedCalibrator has its own); the envelopes are built in the output model's planes. Cost: calibration-time only (a few dense passes per sweep); nothing per frame.
#pragma once

#include <cstdint>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/ccl.h"
#include "lxguard/image/detect.h"
#include "lxguard/image/image.h"
#include "lxguard/base/limits.h"
#include "lxguard/scene/objects.h"
#include "lxguard/base/status.h"
#include "lxguard/ingest/sweep.h"

namespace lxg {

enum class BackgroundMode : std::uint8_t { kGolden = 0, kLearned = 1 };

// "golden", "learned" (the config's background.mode values); parse is exact, false leaves *out.
const char* background_mode_name(BackgroundMode mode);
bool parse_background_mode(const char* name, BackgroundMode* out);

struct CalibrationParams {
  BackgroundMode mode = BackgroundMode::kGolden;
  std::uint16_t frames = 5;             // learned: sweeps, 1..kMaxCalibrationFrames (golden: 1)
  std::uint8_t tolerance_x_px = 1;      // 0..kMaxTolerancePx
  std::uint8_t tolerance_z_px = 0;
  std::uint16_t spread_gain_pct = 150;  // 0..kMaxSpreadGainPct
  std::uint8_t min_returns_pct = 50;    // 0..100
  std::uint8_t max_unstable_pct = 5;    // 1..100
  std::uint16_t min_coverage_pct = 90;  // 0..100 (the pipeline's "fully seen")
};

inline constexpr std::uint8_t kMaxTolerancePx = 4;
inline constexpr std::uint16_t kMaxSpreadGainPct = 1000;

// Names the first invalid field as the config spells it ("background.calibration_frames: ...").
Status validate(const CalibrationParams& params);

// Sweeps the calibration takes for these params (1 in golden mode).
constexpr std::uint16_t calibration_sweeps(const CalibrationParams& p) {
  return p.mode == BackgroundMode::kGolden ? 1 : p.frames;
}

enum class CalibrationIssue : std::uint8_t {
  kNone = 0,
  kCoverage,    // a sweep not fully seen (FoV coverage or points dropped)
  kFewReturns,  // a sweep with far fewer returns than the others
  kNotEmpty,    // a sweep holds a detection the others do not
  kMoving,      // the sweeps disagree everywhere: the scene or the sensor moved
};
const char* calibration_issue_name(CalibrationIssue issue);  // "coverage", "few_returns", ...

struct SweepCheck {
  std::uint32_t frame = 0;         // the pipeline's frame number
  std::uint32_t t_us = 0;          // lidar time of the sweep
  std::uint32_t points = 0;        // CR points
  std::uint32_t returns = 0;       // returns in the FoV window before the crop
  std::uint16_t coverage_pct = 0;
  std::uint32_t changed_px = 0;    // pixels that differ by more than the threshold from the
                                   // previous sweep (0 for the first)
  // Leave-one-out, against the band of the other sweeps at the detection threshold:
  std::uint32_t outside_px = 0;    // pixels outside it
  std::int16_t max_excess = 0;     // largest distance outside it (negative: inside by that much)
  std::uint32_t largest_area_x2 = 0;  // largest component after dilation, 2 x area by the
                                      // configured measure (objects need > 2 x min_area)
  std::uint16_t detections = 0;    // components the area limit keeps: 0 for an empty sweep
};

struct CalibrationReport {
  BackgroundMode mode = BackgroundMode::kGolden;
  std::uint16_t sweeps = 0;        // sweeps collected
  SweepCheck sweep[kMaxCalibrationFrames];
  bool leave_one_out = false;      // done (needs 3 sweeps or more: each against two others)
  // What was learned:
  std::uint32_t lit_px = 0;        // pixels some sweep lit (smoothed > 0)
  std::uint32_t tolerant_px = 0;   // pixels with a nonzero tolerance
  std::uint8_t max_tolerance_up = 0;
  std::uint8_t max_tolerance_down = 0;
  std::uint32_t mean_band_x16 = 0;  // mean band width over lit pixels at the threshold, x16
                                    // (the paper's band is 2t + 1 wide)
  // Margins (leave-one-out; 0 / INT16_MIN when not done):
  std::int16_t worst_excess = INT16_MIN;  // max over sweeps of max_excess
  std::int16_t in_sample_excess = INT16_MIN;  // the same against the model of all sweeps
                                              // (at most -t: every sweep lies inside)
  std::uint32_t worst_area_x2 = 0;        // max over sweeps of largest_area_x2
  std::uint32_t limit_area_x2 = 0;        // 2 x min_area: what a detection must exceed
  CalibrationIssue issue = CalibrationIssue::kNone;
  std::int16_t failed_sweep = -1;   // index into sweep[] of the refused sweep
};

// The guarded slow update of the reference (vegetation, seasons): see Pipeline for the guard.
struct UpdateParams {
  bool enabled = false;
  std::uint32_t quiet_s = 60;     // seconds with nothing detected, tracked, alarmed or faulted
  std::uint32_t interval_s = 10;  // seconds between updates, 1..
  std::uint8_t step = 1;          // most a reference pixel moves per update, 1..
};
inline constexpr std::uint32_t kMaxUpdateSeconds = 86400;
Status validate(const UpdateParams& params);  // names "background.update_..." fields

// Moves each reference pixel of bg towards the smoothed frame by at most `step`, except where
// `foreground` (the frame's dilated detection mask, same size) is set, and marks the band stale.
// Returns the number of pixels changed. A frame's foreground is never absorbed, whatever the
// guard: only pixels already inside their band (or far from any detection) move.
std::uint32_t background_update(Background* bg, ConstImageView frame_smoothed,
                                const BitImage& foreground, std::uint8_t step);

// The calibrator's images (the sweeps, smoothed), apart from the calibrator so that their owner
// can place them (pipeline.h). Everything in them is written before it is read, by each
// calibration from begin() on. (The band's working envelopes are built in the planes of the
// model being made: finish().)
struct CalibratorBuffers {
  std::uint8_t sweeps[kMaxCalibrationFrames][kMaxImagePixels];  // smoothed
};

class Calibrator {
 public:
  // `buffers` is borrowed for the calibrator's life; only while started() is it used.
  explicit Calibrator(CalibratorBuffers& buffers) : buffers_(buffers) {}
  Calibrator(const Calibrator&) = delete;
  Calibrator& operator=(const Calibrator&) = delete;

  // Starts a calibration of width x height images; detection settings are those of the run.
  Status begin(const CalibrationParams& params, std::uint16_t width, std::uint16_t height,
               const DetectParams& detect, const ObjectParams& objects);
  bool started() const { return width_ > 0; }
  void abort() { width_ = height_ = 0; }

  // One sweep of the empty scene (its raw raster and stats, `frame` its number). Refuses a sweep
  // that was not fully seen: kFailedPrecondition, report().issue = kCoverage, failed_sweep =
  // its index. The sweep is not kept then.
  Status add_sweep(ConstImageView raw, const FrameStats& stats, std::uint32_t frame,
                   GaussianScratch* scratch);
  bool complete() const { return started() && report_.sweeps >= calibration_sweeps(params_); }

  // Runs the self-checks and, when they pass, writes the model into *out. Refusals are
  // kFailedPrecondition with report().issue and failed_sweep set. The envelopes of the checks are
  // built in *out's tolerance and band planes (they become the model's, so a calibration needs no
  // planes of its own): *out must not be a model in use, and a refusal leaves it invalid (no
  // half-written model is ever valid). `scratch` is borrowed for the leave-one-out detections.
  Status finish(Background* out, DetectScratch* scratch);

  const CalibrationReport& report() const { return report_; }
  const CalibrationParams& params() const { return params_; }

 private:
  std::size_t pixels() const { return static_cast<std::size_t>(width_) * height_; }
  // The planes envelope() works in: *out's (finish()).
  struct Envelope {
    std::uint8_t* lo;
    std::uint8_t* hi;
    std::uint8_t* lower;  // the band at the detection threshold
    std::uint8_t* upper;
  };
  void envelope(const Envelope& e, int skip, std::uint8_t t);
  Status check_sweep(const Envelope& e, int k, DetectScratch* scratch);
  Status refuse(CalibrationIssue issue, int sweep, const char* reason);

  CalibrationParams params_;
  DetectParams detect_;
  ObjectParams objects_;
  std::uint16_t width_ = 0;
  std::uint16_t height_ = 0;
  CalibrationReport report_;
  CalibratorBuffers& buffers_;
  std::uint8_t (&sweeps_)[kMaxCalibrationFrames][kMaxImagePixels] = buffers_.sweeps;
  std::uint8_t row_[kMaxImageWidth > kMaxImageHeight ? kMaxImageWidth : kMaxImageHeight]{};
};

// A calibrator with buffers of its own (tools and tests; the Pipeline shares them).
struct CalibratorStorage {
  CalibratorBuffers calibrator_buffers;
};
class OwnedCalibrator : private CalibratorStorage, public Calibrator {
 public:
  OwnedCalibrator() : Calibrator(calibrator_buffers) {}
};

}  // namespace lxg
