#include "tools/lib/report_json.h"

#include <cstdio>

namespace lxg::tools {
namespace {

template <typename T, std::size_t N>
void append_array(std::string* s, const std::array<T, N>& a) {
  *s += '[';
  for (std::size_t i = 0; i < N; ++i) {
    if (i) *s += ',';
    *s += std::to_string(a[i]);
  }
  *s += ']';
}

const Track* track_by_id(const FrameReport& r, std::uint32_t id) {
  for (const Track& t : r.tracks)
    if (t.id == id) return &t;
  return nullptr;
}

}  // namespace

std::string frame_report_json(const FrameReport& r) {
  std::string s;
  s.reserve(256 + 256 * r.objects.size());
  s += "{\"frame\":" + std::to_string(r.frame) + ",\"t_us\":" + std::to_string(r.t_us);
  s += ",\"state\":\"";
  s += node_state_name(r.state);
  s += "\",\"alarm\":";
  s += r.alarm ? "true" : "false";
  s += ",\"alarm_state\":\"";
  s += alarm_state_name(r.alarm_status.state);
  s += '"';
  if (r.fault != FaultCode::kNone) {
    s += ",\"fault\":\"";
    s += fault_code_name(r.fault);
    s += "\",\"fault_reason\":\"";
    s += r.fault_reason;
    s += '"';
  }
  s += ",\"coverage_pct\":" + std::to_string(r.sweep.coverage_pct);
  s += ",\"cr_points\":" + std::to_string(r.sweep.points);
  if (r.range_gate) {
    s += ",\"gated_points\":" + std::to_string(r.gated_points);
    s += ",\"isolated_points\":" + std::to_string(r.isolated_points);
  }
  s += ",\"lost_packets\":" + std::to_string(r.sweep.lost_packets);
  s += ",\"rpm\":" + std::to_string(r.sweep.rpm);
  s += ",\"components\":" + std::to_string(r.components);
  s += ",\"objects_dropped\":" + std::to_string(r.objects_dropped);
  s += ",\"background\":{\"mode\":\"";
  s += background_mode_name(r.background_mode);
  s += "\",\"learned\":";
  s += r.background_learned ? "true" : "false";
  s += ",\"range_gate\":";
  s += r.range_gate ? "true" : "false";
  s += ",\"updates\":" + std::to_string(r.background_updates) +
       ",\"last_update_t_us\":" + std::to_string(r.background_last_update_t_us) + "}";
  if (r.calibration) {
    const CalibrationReport& c = *r.calibration;
    s += ",\"calibration\":{\"sweeps\":" + std::to_string(c.sweeps) + ",\"issue\":\"";
    s += calibration_issue_name(c.issue);
    s += '"';
    if (c.failed_sweep >= 0)
      s += ",\"failed_frame\":" + std::to_string(c.sweep[c.failed_sweep].frame);
    s += '}';
  }
  s += ",\"objects\":[";
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const Object& o = r.objects[i];
    const std::uint32_t id = i < r.object_ids.size() ? r.object_ids[i] : 0;
    const Track* t = id ? track_by_id(r, id) : nullptr;
    if (i) s += ',';
    s += "{\"id\":" + std::to_string(id);
    s += ",\"box_px\":[" + std::to_string(o.box_x) + "," + std::to_string(o.box_y) + "," +
         std::to_string(o.box_w) + "," + std::to_string(o.box_h) + "]";
    s += ",\"bbox_mm\":";
    append_array(&s, o.bbox_mm);
    s += ",\"centroid_mm\":";
    append_array(&s, o.centroid_mm);
    s += ",\"size_mm\":";
    append_array(&s, o.size_mm);
    s += ",\"velocity_mm_s\":";
    append_array(&s, t ? t->velocity_mm_s : std::array<std::int32_t, 3>{});
    s += ",\"points\":" + std::to_string(o.points);
    if (t) s += ",\"dwell_ms\":" + std::to_string(t->dwell_us / 1000);
    s += '}';
  }
  s += "],\"coasting\":[";
  bool first = true;
  for (const Track& t : r.tracks) {
    if (t.object >= 0) continue;
    if (!first) s += ',';
    first = false;
    s += "{\"id\":" + std::to_string(t.id) + ",\"centroid_mm\":";
    append_array(&s, t.position_mm);
    s += ",\"velocity_mm_s\":";
    append_array(&s, t.velocity_mm_s);
    s += ",\"unseen_frames\":" + std::to_string(t.missed) + "}";
  }
  s += "]}";
  return s;
}

}  // namespace lxg::tools
