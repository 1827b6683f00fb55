#include "tools/lib/evaluation.h"

#include <cmath>
#include <cstdio>
#include <map>

namespace lxg::tools {

BoxXZ pixel_box_to_mm(const RasterMap& m, std::uint16_t x, std::uint16_t y, std::uint16_t w,
                      std::uint16_t h) {
  const std::int64_t sx = std::int64_t{m.x_max_mm} - m.x_min_mm;
  const std::int64_t sz = std::int64_t{m.z_max_mm} - m.z_min_mm;
  BoxXZ b;
  b.x_min = static_cast<std::int32_t>(m.x_min_mm + x * sx / m.width);
  b.x_max = static_cast<std::int32_t>(m.x_min_mm + (x + w) * sx / m.width);
  b.z_max = static_cast<std::int32_t>(m.z_max_mm - y * sz / m.height);
  b.z_min = static_cast<std::int32_t>(m.z_max_mm - (y + h) * sz / m.height);
  return b;
}

DetectionFrame detection_frame(const FrameReport& r, const RasterMap& map) {
  DetectionFrame d;
  d.frame = r.frame;
  d.t_us = r.t_us;
  d.state = r.state;
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const Object& o = r.objects[i];
    TrackedBox tb;
    tb.id = i < r.object_ids.size() ? r.object_ids[i] : 0;
    tb.box = pixel_box_to_mm(map, o.box_x, o.box_y, o.box_w, o.box_h);
    tb.settled = false;
    ObjReported ob;
    ob.track_id = tb.id;
    ob.bbox_mm = o.bbox_mm;
    ob.has_y = o.points > 0;
    for (const Track& t : r.tracks) {
      if (t.id != tb.id || tb.id == 0) continue;
      tb.velocity_x_mm_s = t.velocity_mm_s[0];
      tb.settled = t.frames_seen >= 5;
      ob.velocity_mm_s = t.velocity_mm_s;
      ob.settled = t.frames_seen >= kSettledFrames;
    }
    d.detections.push_back(tb);
    d.objects.push_back(ob);
  }
  return d;
}

std::vector<std::ptrdiff_t> line_up_frames(const std::vector<LabelFrame>& labels,
                                           const std::vector<std::uint32_t>& frame_t_us) {
  // Frames are lined up by t_us, within a tolerance: the node and the labels may disagree by a
  // packet on which packet opened a window when a block straddles its start (rounding of the
  // interpolated azimuth); windows are at least 50 ms apart, so 5 ms is unambiguous.
  std::map<std::uint32_t, std::ptrdiff_t> by_time;
  for (std::size_t i = 0; i < frame_t_us.size(); ++i) by_time[frame_t_us[i]] = static_cast<std::ptrdiff_t>(i);
  std::vector<std::ptrdiff_t> out;
  out.reserve(labels.size());
  for (const auto& l : labels) {
    constexpr std::uint32_t kTolUs = 5000;
    auto it = by_time.lower_bound(l.t_us >= kTolUs ? l.t_us - kTolUs : 0);
    out.push_back(it != by_time.end() && it->first <= l.t_us + kTolUs ? it->second : -1);
  }
  return out;
}

BoxXZ target_box(const LabelTarget& t) { return BoxXZ{t.bbox_mm[0], t.bbox_mm[3], t.bbox_mm[2], t.bbox_mm[5]}; }

Evaluation evaluate(const std::vector<LabelFrame>& labels, const std::vector<DetectionFrame>& dets) {
  Evaluation e;
  std::vector<std::uint32_t> times;
  times.reserve(dets.size());
  for (const auto& d : dets) times.push_back(d.t_us);
  const std::vector<std::ptrdiff_t> lined_up = line_up_frames(labels, times);
  std::vector<bool> matched_frames(dets.size(), false);
  std::vector<FrameForTracking> track_frames;
  std::vector<ObjFrame> object_frames;
  e.reported = dets.size();
  for (const auto& d : dets) e.calibrating += d.state == NodeState::kCalibrating;
  for (std::size_t li = 0; li < labels.size(); ++li) {
    const LabelFrame& l = labels[li];
    if (lined_up[li] < 0) {
      ++e.unreported;
      continue;
    }
    const auto di = static_cast<std::size_t>(lined_up[li]);
    matched_frames[di] = true;
    const DetectionFrame& d = dets[di];
    if (d.state == NodeState::kCalibrating) continue;
    e.faults += d.state == NodeState::kFault;
    FrameForTracking tf;
    tf.t_us = l.t_us;
    ObjFrame of;
    of.objects = d.objects;
    for (const auto& t : l.targets) of.targets.push_back({t.id, t.cls, t.bbox_mm, t.velocity_mm_s});
    object_frames.push_back(std::move(of));
    std::vector<BoxXZ> targets, boxes;
    for (const auto& t : l.targets) {
      const BoxXZ b = target_box(t);
      targets.push_back(b);
      tf.targets.push_back({t.id, b, static_cast<double>(t.velocity_mm_s[0]), true});
    }
    for (const auto& det : d.detections) boxes.push_back(det.box);
    tf.detections = d.detections;
    e.confusion.add(classify_frame(targets, boxes));
    for (std::size_t i = 0; i < l.targets.size(); ++i) {
      ClassRecall& c = e.classes[l.targets[i].cls];
      ++c.labelled;
      for (const auto& b : boxes)
        if (overlaps(targets[i], b)) {
          ++c.matched;
          break;
        }
    }
    track_frames.push_back(std::move(tf));
  }
  for (std::size_t i = 0; i < dets.size(); ++i)
    if (!matched_frames[i]) ++e.unlabelled;
  e.tracking = tracking_figures(track_frames);
  e.objects = object_metrics(object_frames);
  return e;
}

namespace {
std::string pct(double v) {
  if (std::isnan(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f %%", 100 * v);
  return b;
}
std::string num(double v) {
  if (std::isnan(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
}

std::string ms(double mm_s) {
  if (std::isnan(mm_s)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", mm_s / 1000);
  return b;
}

// The object metrics' lines of the table (object_metrics.h).
std::string object_table(const ObjectMetrics& m) {
  char b[1024];
  std::snprintf(b, sizeof b,
                "  objects (one to one per sweep): %llu target-sweeps, %llu objects reported, %llu matched, "
                "FN %llu, FP %llu\n"
                "    recall %-10s precision %-10s MOTA %-10s MOTP %.0f mm   IDF1 %s\n"
                "    ID switches %llu, fragmentations %llu; speed error median %s m/s, p95 %s m/s (%zu samples)\n",
                static_cast<unsigned long long>(m.gt), static_cast<unsigned long long>(m.dt),
                static_cast<unsigned long long>(m.matched), static_cast<unsigned long long>(m.fn()),
                static_cast<unsigned long long>(m.fp()), pct(m.recall()).c_str(), pct(m.precision()).c_str(),
                pct(m.mota()).c_str(), std::isnan(m.motp_mm()) ? 0.0 : m.motp_mm(), pct(m.idf1()).c_str(),
                static_cast<unsigned long long>(m.id_switches), static_cast<unsigned long long>(m.fragmentations),
                ms(percentile(m.speed_error_mm_s, 0.5)).c_str(), ms(percentile(m.speed_error_mm_s, 0.95)).c_str(),
                m.speed_error_mm_s.size());
  std::string s = b;
  if (m.classes.empty()) return s;
  s += "    per class (matched/labelled, ID switches, speed p95 m/s):";
  for (const auto& [cls, c] : m.classes) {
    std::snprintf(b, sizeof b, " %s %llu/%llu %llu %s;", cls.c_str(), static_cast<unsigned long long>(c.matched),
                  static_cast<unsigned long long>(c.gt), static_cast<unsigned long long>(c.id_switches),
                  ms(percentile(c.speed_error_mm_s, 0.95)).c_str());
    s += b;
  }
  s += "\n";
  return s;
}

std::string object_json(const ObjectMetrics& m) {
  std::string s = "{\"gt\":" + std::to_string(m.gt) + ",\"dt\":" + std::to_string(m.dt) +
                  ",\"matched\":" + std::to_string(m.matched) + ",\"fn\":" + std::to_string(m.fn()) +
                  ",\"fp\":" + std::to_string(m.fp()) + ",\"id_switches\":" + std::to_string(m.id_switches) +
                  ",\"fragmentations\":" + std::to_string(m.fragmentations) + ",\"idtp\":" + std::to_string(m.idtp) +
                  ",\"recall\":" + num(m.recall()) + ",\"precision\":" + num(m.precision()) +
                  ",\"mota\":" + num(m.mota()) + ",\"motp_mm\":" + num(m.motp_mm()) + ",\"idf1\":" + num(m.idf1()) +
                  ",\"speed_samples\":" + std::to_string(m.speed_error_mm_s.size()) +
                  ",\"speed_median_mm_s\":" + num(percentile(m.speed_error_mm_s, 0.5)) +
                  ",\"speed_p95_mm_s\":" + num(percentile(m.speed_error_mm_s, 0.95)) + ",\"speed_hist_50mm_s\":[";
  for (std::size_t i = 0; i < m.speed_hist.size(); ++i) s += (i ? "," : "") + std::to_string(m.speed_hist[i]);
  s += "],\"classes\":{";
  bool first = true;
  for (const auto& [cls, c] : m.classes) {
    s += std::string(first ? "" : ",") + "\"" + cls + "\":{\"gt\":" + std::to_string(c.gt) +
         ",\"matched\":" + std::to_string(c.matched) + ",\"id_switches\":" + std::to_string(c.id_switches) +
         ",\"speed_p95_mm_s\":" + num(percentile(c.speed_error_mm_s, 0.95)) + "}";
    first = false;
  }
  return s + "}}";
}
}  // namespace

std::string evaluation_table(const Evaluation& e, const std::string& title) {
  const Confusion& c = e.confusion;
  char b[2048];
  std::snprintf(b, sizeof b,
                "%s\n"
                "  evaluated frames  %llu   (reported %llu, calibrating %llu, faults %llu, "
                "unlabelled %llu, unreported %llu)\n"
                "  TP %-8llu TN %-8llu FP %-8llu (empty %llu, non-empty %llu)  FN %llu\n"
                "  sensitivity %-10s specificity %-10s precision %-10s F1 %s\n"
                "  tracking: ID switches %llu over %llu matched target-frames; speed error "
                "mean %.0f mm/s, max %.0f mm/s (%llu samples)\n",
                title.c_str(), static_cast<unsigned long long>(c.frames()),
                static_cast<unsigned long long>(e.reported), static_cast<unsigned long long>(e.calibrating),
                static_cast<unsigned long long>(e.faults), static_cast<unsigned long long>(e.unlabelled),
                static_cast<unsigned long long>(e.unreported), static_cast<unsigned long long>(c.tp),
                static_cast<unsigned long long>(c.tn), static_cast<unsigned long long>(c.fp()),
                static_cast<unsigned long long>(c.fp_empty), static_cast<unsigned long long>(c.fp_nonempty),
                static_cast<unsigned long long>(c.fn), pct(c.sensitivity()).c_str(),
                pct(c.specificity()).c_str(), pct(c.precision()).c_str(), pct(c.f1()).c_str(),
                static_cast<unsigned long long>(e.tracking.id_switches),
                static_cast<unsigned long long>(e.tracking.matched_target_frames), e.tracking.speed_mae_mm_s,
                e.tracking.speed_max_error_mm_s, static_cast<unsigned long long>(e.tracking.speed_samples));
  std::string s = b;
  s += object_table(e.objects);
  if (!e.classes.empty()) {
    s += "  per class (target-frames detected / labelled):";
    for (const auto& [cls, r] : e.classes) {
      std::snprintf(b, sizeof b, " %s %llu/%llu", cls.c_str(), static_cast<unsigned long long>(r.matched),
                    static_cast<unsigned long long>(r.labelled));
      s += b;
    }
    s += "\n";
  }
  return s;
}

std::string evaluation_json(const Evaluation& e) {
  const Confusion& c = e.confusion;
  std::string s = "{\"frames\":" + std::to_string(c.frames()) + ",\"reported\":" + std::to_string(e.reported) +
                  ",\"calibrating\":" + std::to_string(e.calibrating) + ",\"faults\":" + std::to_string(e.faults) +
                  ",\"unlabelled\":" + std::to_string(e.unlabelled) + ",\"unreported\":" + std::to_string(e.unreported) +
                  ",\"tp\":" + std::to_string(c.tp) + ",\"tn\":" + std::to_string(c.tn) +
                  ",\"fp\":" + std::to_string(c.fp()) + ",\"fp_empty\":" + std::to_string(c.fp_empty) +
                  ",\"fp_nonempty\":" + std::to_string(c.fp_nonempty) + ",\"fn\":" + std::to_string(c.fn) +
                  ",\"sensitivity\":" + num(c.sensitivity()) + ",\"specificity\":" + num(c.specificity()) +
                  ",\"precision\":" + num(c.precision()) + ",\"f1\":" + num(c.f1()) +
                  ",\"id_switches\":" + std::to_string(e.tracking.id_switches) +
                  ",\"speed_mae_mm_s\":" + num(e.tracking.speed_mae_mm_s) +
                  ",\"speed_max_error_mm_s\":" + num(e.tracking.speed_max_error_mm_s) + ",\"classes\":{";
  bool first = true;
  for (const auto& [cls, r] : e.classes) {
    if (!first) s += ',';
    first = false;
    s += "\"" + cls + "\":{\"labelled\":" + std::to_string(r.labelled) + ",\"matched\":" + std::to_string(r.matched) + "}";
  }
  s += "},\"objects\":" + object_json(e.objects) + "}";
  return s;
}

}  // namespace lxg::tools
