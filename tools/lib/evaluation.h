// Scoring a pipeline run against simulator labels: the paper's Table 7 (counts and rates),
// tracking figures, per-class recall, and the object-level metrics (object_metrics.h). Shared by `lxguard eval` and `lxguard explore`.
//
// Frames are lined up by lidar time t_us (the frame contract of tools/lib/sim/README.md).
// Frames the node reported as "calibrating" are not scored (they are counted); fault frames are
// scored with whatever they detected, so a fault that hides a target counts as a miss.
// Detections are the kept boxes in the projection plane: a box of pixels spans the mm range its
// pixels cover (raster_map.h), which is what the paper draws and compares.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "tools/lib/eval_metrics.h"
#include "tools/lib/labels.h"
#include "tools/lib/object_metrics.h"

namespace lxg::tools {

struct DetectionFrame {
  std::uint32_t frame = 0;
  std::uint32_t t_us = 0;
  NodeState state = NodeState::kCalibrating;
  std::vector<TrackedBox> detections;
  std::vector<ObjReported> objects;  // the same objects in 3D, for the object metrics
};

BoxXZ pixel_box_to_mm(const RasterMap& map, std::uint16_t x, std::uint16_t y, std::uint16_t w,
                      std::uint16_t h);
DetectionFrame detection_frame(const FrameReport& r, const RasterMap& map);

struct Evaluation {
  Confusion confusion;
  TrackingFigures tracking;
  ClassRecallMap classes;
  ObjectMetrics objects;          // one to one per sweep (object_metrics.h)
  std::uint64_t reported = 0;     // frames the pipeline reported
  std::uint64_t calibrating = 0;  // not scored
  std::uint64_t faults = 0;       // scored
  std::uint64_t unlabelled = 0;   // reported frames with no label line (e.g. a partial last one)
  std::uint64_t unreported = 0;   // label lines with no reported frame
};

Evaluation evaluate(const std::vector<LabelFrame>& labels, const std::vector<DetectionFrame>& detections);

// How evaluate() lines frames up: for each label frame, the index into `frame_t_us` (the
// reported frames' lidar times, in report order) of the reported frame within 5 ms of its t_us
// (the earliest such time; of frames sharing that time, the last), or -1 when there is none.
// explore scores its settings through this and classify_frame(), exactly as evaluate() does.
std::vector<std::ptrdiff_t> line_up_frames(const std::vector<LabelFrame>& labels,
                                           const std::vector<std::uint32_t>& frame_t_us);
// A label target's box in the projection plane (x and z).
BoxXZ target_box(const LabelTarget& t);

// The paper's Table 7 layout plus tracking and per-class lines, for a terminal.
std::string evaluation_table(const Evaluation& e, const std::string& title);
std::string evaluation_json(const Evaluation& e);

}  // namespace lxg::tools
