// The paper's per-frame detection metrics (REFERENCE.md section 5) and tracking figures.
//
// A frame's ground truth is the list of targets inside the CR that the sensor sees; its
// detections are the pipeline's kept boxes. Both are compared in the projection plane (x and z):
// a detection matches a target when their x intervals and their z intervals both overlap
// (closed intervals: touching counts). One detection may cover several targets.
//   TN: no targets, no detections.        FP (empty frame): no targets, some detection.
//   TP: every target matched and every detection matches some target.
//   FN: at least one target unmatched (whatever else is there).
//   FP (non-empty frame): every target matched, some detection matches no target.
// A frame the node did not see (fault) has no detections to give: it is scored as the node
// reported it; eval counts such frames separately so they are never silently "negative".
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace lxg::tools {

struct BoxXZ {
  std::int32_t x_min = 0, x_max = 0, z_min = 0, z_max = 0;
};

bool overlaps(const BoxXZ& a, const BoxXZ& b);

enum class Outcome { kTruePositive, kTrueNegative, kFalsePositiveEmpty, kFalsePositiveNonEmpty,
                     kFalseNegative };
const char* outcome_name(Outcome o);

Outcome classify_frame(const std::vector<BoxXZ>& targets, const std::vector<BoxXZ>& detections);

struct Confusion {
  std::uint64_t tp = 0, tn = 0, fp_empty = 0, fp_nonempty = 0, fn = 0;
  void add(Outcome o);
  std::uint64_t fp() const { return fp_empty + fp_nonempty; }
  std::uint64_t frames() const { return tp + tn + fp() + fn; }
  // Rates in [0, 1]; a rate whose denominator is 0 is reported as NaN (not as a perfect 1).
  double sensitivity() const;
  double specificity() const;
  double precision() const;
  double f1() const;
};

// One labelled target or one detection in one frame, for the tracking figures.
struct TrackedBox {
  std::uint32_t id = 0;  // target id (labels) or track id (detections; 0 = untracked)
  BoxXZ box;
  double velocity_x_mm_s = 0;  // labels: the true speed; detections: the tracker's estimate
  bool settled = true;         // detections: the track has enough history for a speed
};

struct FrameForTracking {
  std::uint32_t t_us = 0;
  std::vector<TrackedBox> targets;
  std::vector<TrackedBox> detections;
};

struct TrackingFigures {
  std::uint64_t id_switches = 0;       // a target's matched track id changed between frames
  std::uint64_t matched_target_frames = 0;
  std::uint64_t speed_samples = 0;     // target-frames with a detection of its own whose
  double speed_mae_mm_s = 0;           //   track is settled: |estimate - truth| along x
  double speed_max_error_mm_s = 0;
};

// Per target id: which track id covered it frame by frame (the detection overlapping it that
// covers no other target, else the first overlapping one), ID switches counted when it changes
// between two frames in which the target was matched; speed error against the labels' true
// speed, where one detection covers that target alone and its track is settled.
TrackingFigures tracking_figures(const std::vector<FrameForTracking>& frames);

// Per target class: labelled target-frames and how many of them some detection matched.
struct ClassRecall {
  std::uint64_t labelled = 0;
  std::uint64_t matched = 0;
};
using ClassRecallMap = std::map<std::string, ClassRecall>;

}  // namespace lxg::tools
