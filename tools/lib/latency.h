// First-detection latency per labelled target: how many sweeps a target is in the labels before
// a detection first covers it (issue 18: what the persistence rule of weak evidence costs, per
// class). Frames are lined up as evaluate() lines them up (evaluation.h: line_up_frames, the
// label box against the detections' boxes in the projection plane).
//
// Counted for the targets that appear while the node monitors: a target whose first label frame
// is calibrating (or unreported) is left out, since its "arrival" was never seen. Latency 0: the
// target's first sweep already alarms; a target never covered counts in `never`.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tools/lib/evaluation.h"
#include "tools/lib/labels.h"

namespace lxg::tools {

struct ClassLatency {
  std::uint64_t targets = 0;      // that appeared while monitoring and were covered at some sweep
  std::uint64_t never = 0;        // that appeared while monitoring and were never covered
  std::uint64_t sum_sweeps = 0;   // of the latencies of `targets`
  std::uint32_t max_sweeps = 0;
  std::vector<std::uint32_t> histogram;  // [latency] = targets (0, 1, 2, ... sweeps)
  double mean() const { return targets == 0 ? 0.0 : static_cast<double>(sum_sweeps) / static_cast<double>(targets); }
};
using LatencyMap = std::map<std::string, ClassLatency>;  // by class

// A target first covered kLateSweeps or more sweeps after it appeared, or never: listed one by
// one so that a late detection can be looked at (which target, where, how well it was seen).
inline constexpr std::uint32_t kLateSweeps = 3;
struct LateTarget {
  std::uint32_t id = 0;
  std::string cls;
  std::uint32_t first_frame = 0;   // its first labelled sweep (the label file's frame number)
  std::uint32_t sweeps = 0;        // labelled sweeps before the first that covers it
  bool never = false;              // never covered
  std::uint32_t first_points = 0;  // returns on it in its first labelled sweep
  std::uint32_t max_points = 0;    // the most returns on it in a sweep before it was covered
};

// `late` (optional) receives the late targets, in order of id.
LatencyMap first_detection_latency(const std::vector<LabelFrame>& labels, const std::vector<DetectionFrame>& detections,
                                   std::vector<LateTarget>* late = nullptr);

// {"class":{"targets":n,"never":n,"mean_sweeps":x,"max_sweeps":n,"histogram":[...]},...}
std::string latency_json(const LatencyMap& m);
// One line per class, for the eval's table.
std::string latency_table(const LatencyMap& m);
// [{"id":n,"class":"c","frame":n,"sweeps":n,"never":b,"first_points":n,"max_points":n},...]
std::string late_targets_json(const std::vector<LateTarget>& late);
// One line per late target, for the eval's table.
std::string late_targets_table(const std::vector<LateTarget>& late);

}  // namespace lxg::tools
