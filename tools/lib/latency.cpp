#include "tools/lib/latency.h"

#include <cstdio>

namespace lxg::tools {

LatencyMap first_detection_latency(const std::vector<LabelFrame>& labels, const std::vector<DetectionFrame>& dets,
                                   std::vector<LateTarget>* late) {
  std::vector<std::uint32_t> times;
  times.reserve(dets.size());
  for (const auto& d : dets) times.push_back(d.t_us);
  const std::vector<std::ptrdiff_t> lined_up = line_up_frames(labels, times);
  struct State {
    std::string cls;
    bool counted = false;   // appeared while monitoring
    bool done = false;      // covered once (or left out)
    std::uint32_t sweeps = 0;
    std::uint32_t first_frame = 0, first_points = 0, max_points = 0;
  };
  std::map<std::uint32_t, State> by_id;
  for (std::size_t li = 0; li < labels.size(); ++li) {
    const std::ptrdiff_t di = lined_up[li];
    const DetectionFrame* d = di < 0 ? nullptr : &dets[static_cast<std::size_t>(di)];
    const bool scored = d != nullptr && d->state != NodeState::kCalibrating;
    for (const LabelTarget& t : labels[li].targets) {
      auto [it, first] = by_id.try_emplace(t.id);
      State& s = it->second;
      if (first) {
        s.cls = t.cls;
        s.counted = scored;
        s.done = !scored;
        s.first_frame = labels[li].frame;
        s.first_points = t.points;
      }
      if (s.done) continue;
      const BoxXZ box = target_box(t);
      bool covered = false;
      if (scored)
        for (const auto& det : d->detections) covered = covered || overlaps(box, det.box);
      if (covered) {
        s.done = true;
      } else {
        ++s.sweeps;
        if (t.points > s.max_points) s.max_points = t.points;
      }
    }
  }
  LatencyMap out;
  for (const auto& [id, s] : by_id) {
    if (!s.counted) continue;
    if (late != nullptr && (!s.done || s.sweeps >= kLateSweeps))
      late->push_back({id, s.cls, s.first_frame, s.sweeps, !s.done, s.first_points, s.max_points});
    ClassLatency& c = out[s.cls];
    if (!s.done) {
      ++c.never;
      continue;
    }
    ++c.targets;
    c.sum_sweeps += s.sweeps;
    if (s.sweeps > c.max_sweeps) c.max_sweeps = s.sweeps;
    if (c.histogram.size() <= s.sweeps) c.histogram.resize(s.sweeps + 1, 0);
    ++c.histogram[s.sweeps];
  }
  return out;
}

std::string latency_json(const LatencyMap& m) {
  std::string s = "{";
  bool first = true;
  for (const auto& [cls, c] : m) {
    char b[160];
    std::snprintf(b, sizeof b, "%s\"%s\":{\"targets\":%llu,\"never\":%llu,\"mean_sweeps\":%.6f,\"max_sweeps\":%u,\"histogram\":[",
                  first ? "" : ",", cls.c_str(), static_cast<unsigned long long>(c.targets),
                  static_cast<unsigned long long>(c.never), c.mean(), c.max_sweeps);
    s += b;
    for (std::size_t i = 0; i < c.histogram.size(); ++i) s += (i ? "," : "") + std::to_string(c.histogram[i]);
    s += "]}";
    first = false;
  }
  return s + "}";
}

std::string latency_table(const LatencyMap& m) {
  std::string s = "  first detection (sweeps from a target's first labelled sweep; targets that appeared while monitoring):\n";
  for (const auto& [cls, c] : m) {
    char b[200];
    std::snprintf(b, sizeof b, "    %-14s targets %4llu  mean %.2f  max %u  never covered %llu\n", cls.c_str(),
                  static_cast<unsigned long long>(c.targets), c.mean(), c.max_sweeps,
                  static_cast<unsigned long long>(c.never));
    s += b;
  }
  return s;
}

std::string late_targets_json(const std::vector<LateTarget>& late) {
  std::string s = "[";
  for (std::size_t i = 0; i < late.size(); ++i) {
    const LateTarget& t = late[i];
    char b[200];
    std::snprintf(b, sizeof b, "%s{\"id\":%u,\"class\":\"%s\",\"frame\":%u,\"sweeps\":%u,\"never\":%s,\"first_points\":%u,\"max_points\":%u}",
                  i ? "," : "", t.id, t.cls.c_str(), t.first_frame, t.sweeps, t.never ? "true" : "false", t.first_points,
                  t.max_points);
    s += b;
  }
  return s + "]";
}

std::string late_targets_table(const std::vector<LateTarget>& late) {
  if (late.empty()) return "";
  std::string s = "  first detected late (" + std::to_string(kLateSweeps) + " sweeps or more) or never:\n";
  for (const LateTarget& t : late) {
    char b[200];
    std::snprintf(b, sizeof b, "    target %u (%s) from frame %u: %s%s, %u returns at first, at most %u before\n", t.id,
                  t.cls.c_str(), t.first_frame, t.never ? "never covered in " : "covered after ",
                  (std::to_string(t.sweeps) + " sweeps").c_str(), t.first_points, t.max_points);
    s += b;
  }
  return s;
}

}  // namespace lxg::tools
