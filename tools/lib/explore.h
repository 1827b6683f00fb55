// The paper's parameter exploration (REFERENCE.md section 6, paper section VII.A) for
// `lxguard explore`: score many detection settings over one labelled capture, fast.
//
// A setting is the seven values the paper explores (ExploreSetting); everything else comes from
// the base config. Its score is the Confusion `lxguard eval` gives for the base config with those
// seven values, exactly: the same framing, the same background (the Pipeline's own calibration,
// calibrate.h, from frame `background.frame` on: the paper's golden frame, or in learned mode
// N sweeps with their self-checks, refusals and restarts; frames until the model is set are
// "calibrating" and not scored, except faults, scored with no detections), the same kernels,
// the same kept objects (the
// first kMaxObjects components whose area exceeds min_area, in ccl order), frames lined up with
// the labels by line_up_frames() and scored by classify_frame(). Tracking is not needed for
// these metrics and is not run.
//
// Work shared across the settings of a grid (evaluate_grid), per frame:
//   CR points           decoded once for the whole exploration (load_explore_input)
//   raster + gaussian11 once per (width, height, colour)
//   absdiff             once per (width, height, colour, background model)  (golden models)
//   threshold_bits      once per (..., threshold)   (learned models: band_bits per threshold)
//   dilate_bits + ccl   once per (..., dilations)
//   component_kept      per min_area, from the one component list
// With one background and one threshold per geometry (the paper's stages 3 and 4) the frame goes
// through the Pipeline's fused gaussian_band_bits instead. The models come from one calibration
// per (geometry, background frame), or per setting when the learned self-checks (3 sweeps or
// more) depend on the detection settings; identical sweeps share one model. With the range gate
// (learned mode, background.range_gate) each schedule first learns the gate as the Pipeline
// does (its sweeps, restarts and the relearning after a refused band calibration); gates learned
// from the same sweeps are shared, and a frame is rasterised once per (geometry, gate).
// Frames are shared out to worker threads; each keeps its own scores, summed at the end, so the
// result does not depend on the thread count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "lxguard/app/pipeline.h"
#include "tools/lib/eval_metrics.h"
#include "tools/lib/labels.h"

namespace lxg::tools {

enum class Param : std::uint8_t {
  kBackground = 0,  // background.frame (counted from 0, as the config does)
  kThreshold,       // detect.threshold
  kDilations,       // detect.dilate_iterations
  kColour,          // image.point_colour
  kMinArea,         // detect.min_area
  kWidth,           // image.width
  kHeight,          // image.height
};
inline constexpr std::size_t kParamCount = 7;
inline constexpr std::size_t param_index(Param p) { return static_cast<std::size_t>(p); }
const char* param_name(Param p);          // "background", "threshold", "dilations", ...
const char* param_config_field(Param p);  // "background.frame", "detect.threshold", ...

struct ExploreSetting {
  std::array<std::uint32_t, kParamCount> value{};
  std::uint32_t operator[](Param p) const { return value[param_index(p)]; }
  std::uint32_t& operator[](Param p) { return value[param_index(p)]; }
  bool operator==(const ExploreSetting&) const = default;
};
ExploreSetting setting_from_config(const Config& c);
void apply_setting(const ExploreSetting& s, Config* c);
// "background 5, threshold 9, dilations 13, colour 34, min_area 1100, 160 x 160"
std::string setting_text(const ExploreSetting& s);

// The cartesian product of one value list per parameter. Index order: background slowest, then
// threshold, dilations, colour, min_area, width, and height fastest.
struct ExploreGrid {
  std::array<std::vector<std::uint32_t>, kParamCount> values;

  std::vector<std::uint32_t>& operator[](Param p) { return values[param_index(p)]; }
  const std::vector<std::uint32_t>& operator[](Param p) const { return values[param_index(p)]; }
  std::size_t size() const;
  ExploreSetting at(std::size_t index) const;
  std::size_t index_of(const std::array<std::size_t, kParamCount>& axis_index) const;
  static ExploreGrid single(const ExploreSetting& s);
};

// The paper's fine ranges (Table 2): background 1..23, threshold 5..11, dilations 8..13, point
// colour 32..42 step 2, min box 900..1400 step 100, width and height 150..200 step 10.
ExploreGrid paper_ranges();
// Every value must be one the config accepts (validate()) and no list may be empty; the error
// names the config field and the value. The base config may not turn on background.update:
// the guarded update changes the model as frames go by, which explore does not follow.
bool validate_grid(const ExploreGrid& grid, const Config& base, std::string* error);

// One decoded frame: its CR points (x and z are all the raster needs) and the labels lined up
// with it.
struct ExplorePointXZ {
  std::int32_t x_mm = 0;
  std::int32_t z_mm = 0;
  std::int32_t y_mm = 0;           // the depth: the small-object rule's span, the objects' boxes
                                   // (persistence.h measures from the CR's y sides)
  std::uint32_t distance_mm = 0;   // the ray, for the range gate (range_gate.h)
  std::uint16_t azimuth_cdeg = 0;
  std::uint8_t laser = 0;
  bool in_cr = true;  // false: in the range gate's guard band only (PipelineSettings::sweep)
};
struct ExploreFrame {
  std::uint32_t t_us = 0;
  FrameStats stats;        // the sweep's (calibration checks its returns and coverage)
  bool fully_seen = true;  // Pipeline's rule: no point dropped, coverage >= calibration.min_coverage_pct
  std::vector<ExplorePointXZ> points;             // allocated once, at its size
  std::vector<std::vector<BoxXZ>> label_targets;  // one entry per label frame lined up here
};

struct ExploreInput {
  Config base;
  PipelineSettings settings;  // of `base`
  std::vector<ExploreFrame> frames;
  std::size_t points = 0;  // CR points of all frames
  std::size_t label_frames = 0;
  std::size_t unreported = 0;  // label frames no decoded frame lines up with
  double decode_seconds = 0;
};

// Decodes `pcap` once with the base config's network, sweep and CR settings (as the Pipeline
// would) and lines `labels` up with its frames. False with "PATH: reason" on bad input.
bool load_explore_input(const std::string& pcap, const std::vector<LabelFrame>& labels,
                        const Config& base, ExploreInput* out, std::string* error);

// Golden mode: the frame the Pipeline takes its background from with background.frame = b, the
// first fully seen frame at or after b; -1 when there is none.
std::ptrdiff_t background_source(const ExploreInput& in, std::uint32_t background_frame);

// Called about ten times a second from the calling thread while evaluate_grid runs.
using ExploreProgress = std::function<void(std::size_t frames_done, std::size_t frames_total)>;

// Scores every setting of `grid` (Confusion in grid index order) using `threads` workers
// (0: the hardware's concurrency). The grid must have passed validate_grid(). False with a
// reason if a kernel refused its input (a bug, never expected).
bool evaluate_grid(const ExploreInput& in, const ExploreGrid& grid, unsigned threads,
                   const ExploreProgress& progress, std::vector<Confusion>* out, std::string* error);

// Selection (the paper's rule). The F1 bar is in hundredths of a percent (9800 = 98.00 %) and
// strict: a setting passes when F1 > bar. Among the settings that pass, the best is the one with
// the highest sensitivity; ties go to the higher F1, then the higher specificity, then the lower
// grid index (each parameter's first value: the earlier background, the lower threshold, the
// fewer dilations, the smaller image). When no setting passes, the best is the one with the
// highest F1 (ties: sensitivity, specificity, index) and Selection::bar_met is false. Rates are
// compared exactly as fractions of the counts; an undefined rate (0/0) ranks below every
// defined one, and a setting with an undefined F1 never passes.
struct Selection {
  std::size_t index = 0;
  bool bar_met = false;
  std::size_t passed = 0;  // settings with F1 > bar
};
bool passes_f1_bar(const Confusion& c, std::uint32_t f1_bar_bp);
// True when setting a (at grid index ia) ranks strictly before b (at ib).
bool ranks_before(const Confusion& a, std::size_t ia, const Confusion& b, std::size_t ib,
                  std::uint32_t f1_bar_bp);
// Grid indexes, best first.
std::vector<std::size_t> rank_settings(const std::vector<Confusion>& scores, std::uint32_t f1_bar_bp);
Selection select_setting(const std::vector<Confusion>& scores, std::uint32_t f1_bar_bp);

// The staged fine exploration: stage 1 the background frame, 2 (threshold, dilations),
// 3 (point colour, min area), 4 (width, height); each stage varies its parameters over
// `ranges`, takes the others from the previous stage's choice (stage 1: from `start`), and
// keeps its best setting. The paper carried two background frames (4 and 5) through stages
// 2 to 4: keep_backgrounds = K keeps the K best of stage 1, and every later stage explores each.
struct StageResult {
  int stage = 0;                    // 1..4
  Param row = Param::kBackground;   // the parameters the stage varies (stage 1: background only)
  Param column = Param::kBackground;
  ExploreGrid grid;
  std::vector<Confusion> scores;
  std::uint32_t f1_bar_bp = 9800;
  Selection chosen;
  double seconds = 0;
};
struct StagedOptions {
  ExploreSetting start;           // what stage 1 (or the only stage) does not vary
  ExploreGrid ranges = paper_ranges();
  std::uint32_t f1_bar_bp = 9800;       // stages 1 to 3
  std::uint32_t last_f1_bar_bp = 9850;  // stage 4
  std::size_t keep_backgrounds = 1;
  int only_stage = 0;  // 1..4: that stage alone, from `start`; 0: all four in turn
  unsigned threads = 0;
  std::function<void(int stage, std::size_t done, std::size_t total)> progress;
};
inline constexpr int kStages = 4;
// Row and column parameter of a stage (stage 1: background, background).
void stage_params(int stage, Param* row, Param* column);
bool run_staged(const ExploreInput& in, const StagedOptions& options, std::vector<StageResult>* out,
                ExploreSetting* chosen, std::string* error);

}  // namespace lxg::tools
