#include "tools/lib/eval_metrics.h"

#include <cmath>
#include <limits>

namespace lxg::tools {

bool overlaps(const BoxXZ& a, const BoxXZ& b) {
  return a.x_min <= b.x_max && b.x_min <= a.x_max && a.z_min <= b.z_max && b.z_min <= a.z_max;
}

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kTruePositive: return "TP";
    case Outcome::kTrueNegative: return "TN";
    case Outcome::kFalsePositiveEmpty: return "FP";
    case Outcome::kFalsePositiveNonEmpty: return "FP";
    case Outcome::kFalseNegative: return "FN";
  }
  return "?";
}

Outcome classify_frame(const std::vector<BoxXZ>& targets, const std::vector<BoxXZ>& detections) {
  if (targets.empty()) return detections.empty() ? Outcome::kTrueNegative : Outcome::kFalsePositiveEmpty;
  for (const auto& t : targets) {
    bool matched = false;
    for (const auto& d : detections) matched = matched || overlaps(t, d);
    if (!matched) return Outcome::kFalseNegative;
  }
  for (const auto& d : detections) {
    bool matches = false;
    for (const auto& t : targets) matches = matches || overlaps(t, d);
    if (!matches) return Outcome::kFalsePositiveNonEmpty;
  }
  return Outcome::kTruePositive;
}

void Confusion::add(Outcome o) {
  switch (o) {
    case Outcome::kTruePositive: ++tp; break;
    case Outcome::kTrueNegative: ++tn; break;
    case Outcome::kFalsePositiveEmpty: ++fp_empty; break;
    case Outcome::kFalsePositiveNonEmpty: ++fp_nonempty; break;
    case Outcome::kFalseNegative: ++fn; break;
  }
}

namespace {
double ratio(std::uint64_t num, std::uint64_t den) {
  return den == 0 ? std::numeric_limits<double>::quiet_NaN()
                  : static_cast<double>(num) / static_cast<double>(den);
}
}  // namespace

double Confusion::sensitivity() const { return ratio(tp, tp + fn); }
double Confusion::specificity() const { return ratio(tn, tn + fp()); }
double Confusion::precision() const { return ratio(tp, tp + fp()); }
double Confusion::f1() const {
  const double p = precision(), s = sensitivity();
  if (std::isnan(p) || std::isnan(s)) return std::numeric_limits<double>::quiet_NaN();
  return p + s == 0 ? 0.0 : 2 * p * s / (p + s);
}

TrackingFigures tracking_figures(const std::vector<FrameForTracking>& frames) {
  TrackingFigures f;
  std::map<std::uint32_t, std::uint32_t> last_track;  // target id -> track id last matched
  double err_sum = 0;
  for (const auto& fr : frames) {
    for (const auto& t : fr.targets) {
      // The detection that covers this target alone is the best evidence of its track.
      const TrackedBox* own = nullptr;
      const TrackedBox* any = nullptr;
      for (const auto& d : fr.detections) {
        if (!overlaps(t.box, d.box)) continue;
        if (!any) any = &d;
        int covered = 0;
        for (const auto& other : fr.targets) covered += overlaps(other.box, d.box) ? 1 : 0;
        if (covered == 1 && !own) own = &d;
      }
      const TrackedBox* m = own ? own : any;
      if (!m) continue;
      ++f.matched_target_frames;
      if (m->id != 0) {
        auto it = last_track.find(t.id);
        if (it != last_track.end() && it->second != m->id) ++f.id_switches;
        last_track[t.id] = m->id;
      }
      if (own && own->id != 0 && own->settled) {
        const double err = std::fabs(own->velocity_x_mm_s - t.velocity_x_mm_s);
        err_sum += err;
        ++f.speed_samples;
        if (err > f.speed_max_error_mm_s) f.speed_max_error_mm_s = err;
      }
    }
  }
  f.speed_mae_mm_s = f.speed_samples ? err_sum / static_cast<double>(f.speed_samples) : 0;
  return f;
}

}  // namespace lxg::tools
