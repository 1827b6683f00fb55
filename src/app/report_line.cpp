#include "lxguard/app/report_line.h"

namespace lxg {
namespace {

template <typename T, std::size_t N>
void array(JsonWriter* w, const std::array<T, N>& a) {
  w->raw("[");
  for (std::size_t i = 0; i < N; ++i) {
    if (i) w->raw(",");
    w->i64(a[i]);
  }
  w->raw("]");
}

const Track* track_by_id(const FrameReport& r, std::uint32_t id) {
  for (const Track& t : r.tracks)
    if (t.id == id) return &t;
  return nullptr;
}

}  // namespace

JsonWriter::JsonWriter(char* buffer, std::size_t capacity) : buffer_(buffer), capacity_(capacity) {
  if (capacity_ > 0) buffer_[0] = '\0';
}

void JsonWriter::clear() {
  size_ = 0;
  overflowed_ = false;
  if (capacity_ > 0) buffer_[0] = '\0';
}

void JsonWriter::put(char c) {
  if (size_ + 1 >= capacity_) {  // keep room for the NUL
    overflowed_ = true;
    return;
  }
  buffer_[size_++] = c;
  buffer_[size_] = '\0';
}

void JsonWriter::raw(const char* text) {
  for (const char* p = text; *p != '\0'; ++p) put(*p);
}

void JsonWriter::string(const char* text) {
  static constexpr char kHex[] = "0123456789abcdef";
  put('"');
  for (const char* p = text; *p != '\0'; ++p) {
    const auto c = static_cast<unsigned char>(*p);
    if (c == '"' || c == '\\') {
      put('\\');
      put(static_cast<char>(c));
    } else if (c < 0x20) {
      raw("\\u00");
      put(kHex[c >> 4]);
      put(kHex[c & 0xF]);
    } else {
      put(static_cast<char>(c));
    }
  }
  put('"');
}

void JsonWriter::u64(std::uint64_t v) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  while (n > 0) put(digits[--n]);
}

void JsonWriter::i64(std::int64_t v) {
  if (v < 0) {
    put('-');
    u64(~static_cast<std::uint64_t>(v) + 1u);  // the magnitude, INT64_MIN included
  } else {
    u64(static_cast<std::uint64_t>(v));
  }
}

void JsonWriter::key(const char* name, bool first) {
  if (!first) put(',');
  string(name);
  put(':');
}

// Field for field what tools/lib/report_json.cpp printed before this moved here (the CLI's
// tests pin it): keep the order.
void write_frame_report_json(const FrameReport& r, JsonWriter* w) {
  w->raw("{");
  w->key("frame", true);
  w->u64(r.frame);
  w->key("t_us");
  w->u64(r.t_us);
  w->key("state");
  w->string(node_state_name(r.state));
  w->key("alarm");
  w->boolean(r.alarm);
  w->key("alarm_state");
  w->string(alarm_state_name(r.alarm_status.state));
  if (r.fault != FaultCode::kNone) {
    w->key("fault");
    w->string(fault_code_name(r.fault));
    w->key("fault_reason");
    w->string(r.fault_reason);
  }
  w->key("coverage_pct");
  w->u64(r.sweep.coverage_pct);
  w->key("cr_points");
  w->u64(r.sweep.points);
  if (r.range_gate) {
    w->key("gated_points");
    w->u64(r.gated_points);
    w->key("isolated_points");
    w->u64(r.isolated_points);
    w->key("held_objects");
    w->u64(r.held_objects);
    w->key("airborne_objects");
    w->u64(r.airborne_objects);
  }
  w->key("lost_packets");
  w->u64(r.sweep.lost_packets);
  w->key("rpm");
  w->u64(r.sweep.rpm);
  w->key("components");
  w->u64(r.components);
  w->key("objects_dropped");
  w->u64(r.objects_dropped);
  w->key("background");
  w->raw("{");
  w->key("mode", true);
  w->string(background_mode_name(r.background_mode));
  w->key("learned");
  w->boolean(r.background_learned);
  w->key("range_gate");
  w->boolean(r.range_gate);
  w->key("updates");
  w->u64(r.background_updates);
  w->key("last_update_t_us");
  w->u64(r.background_last_update_t_us);
  w->raw("}");
  if (r.calibration) {
    const CalibrationReport& c = *r.calibration;
    w->key("calibration");
    w->raw("{");
    w->key("sweeps", true);
    w->u64(c.sweeps);
    w->key("issue");
    w->string(calibration_issue_name(c.issue));
    if (c.failed_sweep >= 0) {
      w->key("failed_frame");
      w->u64(c.sweep[c.failed_sweep].frame);
    }
    w->raw("}");
  }
  w->key("objects");
  w->raw("[");
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const Object& o = r.objects[i];
    const std::uint32_t id = i < r.object_ids.size() ? r.object_ids[i] : 0;
    const Track* t = id ? track_by_id(r, id) : nullptr;
    if (i) w->raw(",");
    w->raw("{");
    w->key("id", true);
    w->u64(id);
    w->key("box_px");
    array(w, std::array<std::int32_t, 4>{o.box_x, o.box_y, o.box_w, o.box_h});
    w->key("bbox_mm");
    array(w, o.bbox_mm);
    w->key("centroid_mm");
    array(w, o.centroid_mm);
    w->key("size_mm");
    array(w, o.size_mm);
    w->key("velocity_mm_s");
    array(w, t ? t->velocity_mm_s : std::array<std::int32_t, 3>{});
    w->key("points");
    w->u64(o.points);
    if (t) {
      w->key("dwell_ms");
      w->u64(t->dwell_us / 1000);
    }
    w->raw("}");
  }
  w->raw("]");
  w->key("coasting");
  w->raw("[");
  bool first = true;
  for (const Track& t : r.tracks) {
    if (t.object >= 0) continue;
    if (!first) w->raw(",");
    first = false;
    w->raw("{");
    w->key("id", true);
    w->u64(t.id);
    w->key("centroid_mm");
    array(w, t.position_mm);
    w->key("velocity_mm_s");
    array(w, t.velocity_mm_s);
    w->key("unseen_frames");
    w->u64(t.missed);
    w->raw("}");
  }
  w->raw("]}");
}

}  // namespace lxg
