#include "tools/lib/config_json.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "lxguard/link/message.h"
#include "tools/lib/ipv4_addr.h"

namespace lxg::tools {
namespace {

using json = nlohmann::json;

// Thrown inside the parser, caught at its entry: the message is the one-line reason.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ConfigError(path + ": " + what);
}

std::string join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// The object at `path` with only the given keys; calls `field(key, value)` for each present.
template <typename F>
void walk(const json& j, const std::string& path, std::initializer_list<const char*> keys, F field) {
  if (!j.is_object()) fail(path, "expected an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const bool known = std::any_of(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; });
    if (!known) fail(join(path, it.key()), "unknown field");
    field(it.key(), it.value());
  }
}

// An integer that fits T, or nothing.
template <typename T>
bool as_int(const json& j, T* out) {
  if (!j.is_number_integer()) return false;
  if (j.is_number_unsigned()) {
    const std::uint64_t v = j.get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) return false;
    *out = static_cast<T>(v);
    return true;
  }
  const std::int64_t v = j.get<std::int64_t>();
  if (v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
      (v > 0 && static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(std::numeric_limits<T>::max())))
    return false;
  *out = static_cast<T>(v);
  return true;
}

template <typename T>
void read_int(const json& j, const std::string& path, T* out) {
  if (!as_int(j, out))
    fail(path, "expected an integer in " + std::to_string(+std::numeric_limits<T>::min()) + ".." +
                   std::to_string(+std::numeric_limits<T>::max()));
}

// A JSON array of exactly n integers fitting T; `shape` names them for the error ("[min, max]").
template <typename T>
void read_ints(const json& j, const std::string& path, std::size_t n, const char* shape, T* out) {
  bool ok = j.is_array() && j.size() == n;
  for (std::size_t i = 0; ok && i < n; ++i) ok = as_int(j[i], &out[i]);
  if (!ok) fail(path, std::string("expected ") + shape + " integers");
}

void read_ip(const json& j, const std::string& path, std::uint32_t* out) {
  if (!j.is_string() || !parse_ipv4(j.get<std::string>(), out))
    fail(path, "expected an IPv4 address \"a.b.c.d\"");
}

void read_range(const json& j, const std::string& path, RangeMm* r) {
  std::int32_t v[2];
  read_ints(j, path, 2, "[min, max]", v);
  r->min_mm = v[0];
  r->max_mm = v[1];
}

void read_rotation(const json& j, Config* c) {
  const std::string path = "pose.rotation_deg";
  if (!j.is_array() || j.size() != 3) fail(path, "expected [x, y, z] numbers");
  for (std::size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number()) fail(path, "expected [x, y, z] numbers");
    const double deg = j[i].get<double>();
    // Out-of-range values are refused here, before the conversion could overflow.
    if (!(std::fabs(deg) <= 180.0)) fail(path, "each must be within +-180 deg");
    c->pose.rotation_cdeg[i] = static_cast<std::int32_t>(std::lround(deg * 100.0));
  }
}

void read_config(const json& root, Config* c) {
  walk(root, "", {"lidar", "pose", "fov_cdeg", "cr_mm", "image", "detect", "background", "tracker", "segments",
                  "alarm", "node", "uplink"},
       [&](const std::string& section, const json& v) {
    const std::string& p = section;
    if (section == "lidar") {
      walk(v, p, {"source_ip", "data_port", "position_port"}, [&](const std::string& k, const json& f) {
        if (k == "source_ip") read_ip(f, join(p, k), &c->lidar.source_ip);
        if (k == "data_port") read_int(f, join(p, k), &c->lidar.data_port);
        if (k == "position_port") read_int(f, join(p, k), &c->lidar.position_port);
      });
    } else if (section == "pose") {
      walk(v, p, {"translation_mm", "rotation_deg"}, [&](const std::string& k, const json& f) {
        if (k == "translation_mm") read_ints(f, join(p, k), 3, "[x, y, z]", c->pose.translation_mm);
        if (k == "rotation_deg") read_rotation(f, c);
      });
    } else if (section == "fov_cdeg") {
      std::uint16_t fov[2];
      read_ints(v, p, 2, "[start, end]", fov);
      c->fov = {fov[0], fov[1]};
    } else if (section == "cr_mm") {
      walk(v, p, {"x", "y", "z"}, [&](const std::string& k, const json& f) {
        read_range(f, join(p, k), k == "x" ? &c->cr.x : k == "y" ? &c->cr.y : &c->cr.z);
      });
    } else if (section == "image") {
      walk(v, p, {"width", "height", "point_colour"}, [&](const std::string& k, const json& f) {
        if (k == "width") read_int(f, join(p, k), &c->image.width);
        if (k == "height") read_int(f, join(p, k), &c->image.height);
        if (k == "point_colour") read_int(f, join(p, k), &c->image.point_colour);
      });
    } else if (section == "detect") {
      walk(v, p, {"threshold", "dilate_iterations", "min_area", "area_measure", "small_size_mm", "small_points",
                  "small_depth_mm", "persist_points", "persist_sweeps", "persist_radius_mm", "persist_edge_mm",
                  "airborne_size_mm", "airborne_height_mm"},
           [&](const std::string& k, const json& f) {
        if (k == "threshold") read_int(f, join(p, k), &c->detect.threshold);
        if (k == "dilate_iterations") read_int(f, join(p, k), &c->detect.dilate_iterations);
        if (k == "min_area") read_int(f, join(p, k), &c->detect.min_area);
        if (k == "small_size_mm") read_int(f, join(p, k), &c->detect.small_size_mm);
        if (k == "small_points") read_int(f, join(p, k), &c->detect.small_points);
        if (k == "small_depth_mm") read_int(f, join(p, k), &c->detect.small_depth_mm);
        if (k == "persist_points") read_int(f, join(p, k), &c->detect.persist_points);
        if (k == "persist_sweeps") read_ints(f, join(p, k), 2, "[M, N]", c->detect.persist_sweeps);
        if (k == "persist_radius_mm") read_int(f, join(p, k), &c->detect.persist_radius_mm);
        if (k == "persist_edge_mm") read_int(f, join(p, k), &c->detect.persist_edge_mm);
        if (k == "airborne_size_mm") read_int(f, join(p, k), &c->detect.airborne_size_mm);
        if (k == "airborne_height_mm") read_int(f, join(p, k), &c->detect.airborne_height_mm);
        if (k == "area_measure" &&
            !(f.is_string() && parse_area_measure(f.get<std::string>().c_str(), &c->detect.area_measure)))
          fail(join(p, k), "expected \"contour\", \"pixels\" or \"box\"");
      });
    } else if (section == "background") {
      BackgroundConfig& b = c->background;
      walk(v, p, {"frame", "mode", "calibration_frames", "tolerance_px", "spread_gain_pct",
                  "min_returns_pct", "max_unstable_pct", "update", "update_quiet_s",
                  "update_interval_s", "update_step", "range_gate", "range_margin_mm",
                  "range_min_sweeps", "isolated", "isolated_gap_cdeg", "isolated_range_mm",
                  "isolated_range_pct"},
           [&](const std::string& k, const json& f) {
        const std::string path = join(p, k);
        if (k == "frame") read_int(f, path, &b.frame);
        if (k == "mode" && !(f.is_string() && parse_background_mode(f.get<std::string>().c_str(), &b.mode)))
          fail(path, "expected \"golden\" or \"learned\"");
        if (k == "calibration_frames") read_int(f, path, &b.calibration_frames);
        if (k == "tolerance_px") read_ints(f, path, 2, "[x, z]", b.tolerance_px);
        if (k == "spread_gain_pct") read_int(f, path, &b.spread_gain_pct);
        if (k == "min_returns_pct") read_int(f, path, &b.min_returns_pct);
        if (k == "max_unstable_pct") read_int(f, path, &b.max_unstable_pct);
        if (k == "update" || k == "range_gate" || k == "isolated") {
          if (!f.is_boolean()) fail(path, "expected true or false");
          (k == "update" ? b.update : k == "range_gate" ? b.range_gate : b.isolated) = f.get<bool>();
        }
        if (k == "update_quiet_s") read_int(f, path, &b.update_quiet_s);
        if (k == "update_interval_s") read_int(f, path, &b.update_interval_s);
        if (k == "update_step") read_int(f, path, &b.update_step);
        if (k == "range_margin_mm") read_int(f, path, &b.range_margin_mm);
        if (k == "range_min_sweeps") read_int(f, path, &b.range_min_sweeps);
        if (k == "isolated_gap_cdeg") read_int(f, path, &b.isolated_gap_cdeg);
        if (k == "isolated_range_mm") read_int(f, path, &b.isolated_range_mm);
        if (k == "isolated_range_pct") read_int(f, path, &b.isolated_range_pct);
      });
    } else if (section == "tracker") {
      walk(v, p, {"max_disappeared", "gate_mm", "alpha_q15", "beta_q15", "max_gap_us", "manoeuvre_mm",
                  "size_change_mm", "fragment_slack_mm", "size_gate_mm"},
           [&](const std::string& k, const json& f) {
        if (k == "manoeuvre_mm") read_int(f, join(p, k), &c->tracker.manoeuvre_mm);
        if (k == "size_change_mm") read_int(f, join(p, k), &c->tracker.size_change_mm);
        if (k == "fragment_slack_mm") read_int(f, join(p, k), &c->tracker.fragment_slack_mm);
        if (k == "size_gate_mm") read_int(f, join(p, k), &c->tracker.size_gate_mm);
        if (k == "max_disappeared") read_int(f, join(p, k), &c->tracker.max_disappeared);
        if (k == "gate_mm") read_int(f, join(p, k), &c->tracker.gate_mm);
        if (k == "alpha_q15") read_int(f, join(p, k), &c->tracker.alpha_q15);
        if (k == "beta_q15") read_int(f, join(p, k), &c->tracker.beta_q15);
        if (k == "max_gap_us") read_int(f, join(p, k), &c->tracker.max_gap_us);
      });
    } else if (section == "segments") {
      walk(v, p, {"theta_cdeg", "max_jump_mm", "max_gap_cdeg", "merge_gap_mm", "min_points", "occluded_gap_cdeg"},
           [&](const std::string& k, const json& f) {
        if (k == "theta_cdeg") read_int(f, join(p, k), &c->segments.theta_cdeg);
        if (k == "max_jump_mm") read_int(f, join(p, k), &c->segments.max_jump_mm);
        if (k == "max_gap_cdeg") read_int(f, join(p, k), &c->segments.max_gap_cdeg);
        if (k == "merge_gap_mm") read_int(f, join(p, k), &c->segments.merge_gap_mm);
        if (k == "min_points") read_int(f, join(p, k), &c->segments.min_points);
        if (k == "occluded_gap_cdeg") read_int(f, join(p, k), &c->segments.occluded_gap_cdeg);
      });
    } else if (section == "alarm") {
      walk(v, p, {"hold_off_frames"}, [&](const std::string& k, const json& f) {
        read_int(f, join(p, k), &c->alarm.hold_off_frames);
      });
    } else if (section == "node") {
      walk(v, p, {"id", "key_file"}, [&](const std::string& k, const json& f) {
        if (k == "id") read_int(f, join(p, k), &c->node.id);
        if (k == "key_file") {
          if (!f.is_string()) fail(join(p, k), "expected a path string");
          const std::string s = f.get<std::string>();
          const Status st = set_key_file(c, s.data(), s.size());
          if (!st.is_ok()) throw ConfigError(st.reason());
        }
      });
    } else if (section == "uplink") {
      walk(v, p, {"dest_ip", "port", "heartbeat_ms"}, [&](const std::string& k, const json& f) {
        if (k == "dest_ip") read_ip(f, join(p, k), &c->uplink.dest_ip);
        if (k == "port") read_int(f, join(p, k), &c->uplink.port);
        if (k == "heartbeat_ms") read_int(f, join(p, k), &c->uplink.heartbeat_ms);
      });
    }
  });
}

// nlohmann keeps the last of two equal keys without a word; a config that says a field twice
// is a mistake we refuse. The parser callback sees every key; a stack holds each open object's.
struct DuplicateKeyCheck {
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string last;
  };
  std::vector<Frame> stack;

  std::string path() const {
    std::string p;
    for (const auto& f : stack)
      if (f.object && !f.last.empty()) p = join(p, f.last);
    return p;
  }
  bool operator()(int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: stack.push_back({true, {}, {}}); break;
      case json::parse_event_t::array_start: stack.push_back({false, {}, {}}); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case json::parse_event_t::key: {
        Frame& f = stack.back();
        f.last = parsed.get<std::string>();
        if (!f.keys.insert(f.last).second) throw ConfigError(path() + ": duplicate field");
        break;
      }
      case json::parse_event_t::value: break;
    }
    return true;
  }
};

std::string syntax_error(const json::parse_error& e) {
  // "[json.exception.parse_error.101] parse error at line 3, column 1: syntax error ..." ->
  // "JSON syntax error at line 3, column 1: syntax error ..."
  std::string what = e.what();
  const auto at = what.find(" at line");
  if (at != std::string::npos) return "JSON syntax error" + what.substr(at);
  return "JSON syntax error at byte " + std::to_string(e.byte);
}

bool read_file(const std::string& path, std::size_t limit, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot read: " + std::strerror(errno);
    return false;
  }
  std::string data(limit + 1, '\0');
  in.read(data.data(), static_cast<std::streamsize>(data.size()));
  data.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) {
    *error = path + ": read error";
    return false;
  }
  *text = std::move(data);
  return true;
}

int hex_digit(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
  if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
  return -1;
}

// Compact JSON with a space after ',' and ':' ({"x": [-12500, 12500], "y": ...}).
std::string spaced(const nlohmann::ordered_json& j) {
  std::string out;
  if (j.is_object()) {
    out = "{";
    for (auto it = j.begin(); it != j.end(); ++it)
      out += (it == j.begin() ? "" : ", ") + nlohmann::ordered_json(it.key()).dump() + ": " + spaced(it.value());
    return out + "}";
  }
  if (j.is_array()) {
    out = "[";
    for (std::size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + spaced(j[i]);
    return out + "]";
  }
  return j.dump();
}

}  // namespace

bool parse_config_json(const std::string& text, Config* out, std::string* error, bool* sets_source_ip) {
  try {
    const json root = json::parse(text, DuplicateKeyCheck{});
    if (!root.is_object()) {
      *error = "config: expected a JSON object at the top level";
      return false;
    }
    Config c;
    read_config(root, &c);
    const Status st = validate(c);
    if (!st.is_ok()) {
      *error = st.reason();
      return false;
    }
    *out = c;
    if (sets_source_ip) {
      const auto lidar = root.find("lidar");
      *sets_source_ip = lidar != root.end() && lidar->contains("source_ip");
    }
    return true;
  } catch (const json::parse_error& e) {
    *error = syntax_error(e);
  } catch (const ConfigError& e) {
    *error = e.what();
  } catch (const json::exception& e) {
    *error = std::string("config: ") + e.what();
  }
  return false;
}

bool load_config_file(const std::string& path, Config* out, std::string* error, bool* sets_source_ip) {
  std::string text;
  constexpr std::size_t kMaxConfigBytes = 1 << 20;
  if (!read_file(path, kMaxConfigBytes, &text, error)) return false;
  if (text.size() > kMaxConfigBytes) {
    *error = path + ": larger than 1 MiB (not a config file?)";
    return false;
  }
  if (!parse_config_json(text, out, error, sets_source_ip)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

std::string config_to_json(const Config& c, int indent) {
  using ojson = nlohmann::ordered_json;
  auto range = [](const RangeMm& r) { return ojson::array({r.min_mm, r.max_mm}); };
  ojson rotation = ojson::array();
  for (std::int32_t v : c.pose.rotation_cdeg) {
    if (v % 100 == 0) rotation.push_back(v / 100);  // whole degrees print as integers
    else rotation.push_back(v / 100.0);
  }
  const auto& t = c.pose.translation_mm;
  ojson j = {
      {"lidar", {{"source_ip", format_ipv4(c.lidar.source_ip)},
                 {"data_port", c.lidar.data_port},
                 {"position_port", c.lidar.position_port}}},
      {"pose", {{"translation_mm", ojson::array({t[0], t[1], t[2]})}, {"rotation_deg", rotation}}},
      {"fov_cdeg", ojson::array({c.fov.start_cdeg, c.fov.end_cdeg})},
      {"cr_mm", {{"x", range(c.cr.x)}, {"y", range(c.cr.y)}, {"z", range(c.cr.z)}}},
      {"image", {{"width", c.image.width},
                 {"height", c.image.height},
                 {"point_colour", c.image.point_colour}}},
      {"detect", {{"threshold", c.detect.threshold},
                  {"dilate_iterations", c.detect.dilate_iterations},
                  {"min_area", c.detect.min_area},
                  {"area_measure", area_measure_name(c.detect.area_measure)},
                  {"small_size_mm", c.detect.small_size_mm},
                  {"small_points", c.detect.small_points},
                  {"small_depth_mm", c.detect.small_depth_mm},
                  {"persist_points", c.detect.persist_points},
                  {"persist_sweeps", ojson::array({c.detect.persist_sweeps[0], c.detect.persist_sweeps[1]})},
                  {"persist_radius_mm", c.detect.persist_radius_mm},
                  {"persist_edge_mm", c.detect.persist_edge_mm},
                  {"airborne_size_mm", c.detect.airborne_size_mm},
                  {"airborne_height_mm", c.detect.airborne_height_mm}}},
      {"background", {{"frame", c.background.frame},
                      {"mode", background_mode_name(c.background.mode)},
                      {"calibration_frames", c.background.calibration_frames},
                      {"tolerance_px", ojson::array({c.background.tolerance_px[0], c.background.tolerance_px[1]})},
                      {"spread_gain_pct", c.background.spread_gain_pct},
                      {"min_returns_pct", c.background.min_returns_pct},
                      {"max_unstable_pct", c.background.max_unstable_pct},
                      {"update", c.background.update},
                      {"update_quiet_s", c.background.update_quiet_s},
                      {"update_interval_s", c.background.update_interval_s},
                      {"update_step", c.background.update_step},
                      {"range_gate", c.background.range_gate},
                      {"range_margin_mm", c.background.range_margin_mm},
                      {"range_min_sweeps", c.background.range_min_sweeps},
                      {"isolated", c.background.isolated},
                      {"isolated_gap_cdeg", c.background.isolated_gap_cdeg},
                      {"isolated_range_mm", c.background.isolated_range_mm},
                      {"isolated_range_pct", c.background.isolated_range_pct}}},
      {"tracker", {{"max_disappeared", c.tracker.max_disappeared},
                   {"gate_mm", c.tracker.gate_mm},
                   {"alpha_q15", c.tracker.alpha_q15},
                   {"beta_q15", c.tracker.beta_q15},
                   {"max_gap_us", c.tracker.max_gap_us},
                   {"manoeuvre_mm", c.tracker.manoeuvre_mm},
                   {"size_change_mm", c.tracker.size_change_mm},
                   {"fragment_slack_mm", c.tracker.fragment_slack_mm},
                   {"size_gate_mm", c.tracker.size_gate_mm}}},
      {"segments", {{"theta_cdeg", c.segments.theta_cdeg},
                    {"max_jump_mm", c.segments.max_jump_mm},
                    {"max_gap_cdeg", c.segments.max_gap_cdeg},
                    {"merge_gap_mm", c.segments.merge_gap_mm},
                    {"min_points", c.segments.min_points},
                    {"occluded_gap_cdeg", c.segments.occluded_gap_cdeg}}},
      {"alarm", {{"hold_off_frames", c.alarm.hold_off_frames}}},
      {"node", {{"id", c.node.id}, {"key_file", std::string(c.node.key_file)}}},
      {"uplink", {{"dest_ip", format_ipv4(c.uplink.dest_ip)},
                  {"port", c.uplink.port},
                  {"heartbeat_ms", c.uplink.heartbeat_ms}}},
  };
  if (indent < 0) return j.dump();
  // One section per line, as ARCHITECTURE.md writes it: easier to read and to diff than
  // nlohmann's one-number-per-line layout.
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  std::string out = "{\n";
  std::size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i)
    out += pad + ojson(it.key()).dump() + ": " + spaced(it.value()) + (i + 1 < j.size() ? ",\n" : "\n");
  return out + "}";
}

std::string resolve_key_file(const std::string& config_path, const Config& c) {
  const std::filesystem::path key(c.node.key_file);
  if (key.is_absolute()) return key.string();
  return (std::filesystem::path(config_path).parent_path() / key).string();
}

bool read_key_file(const std::string& path, std::vector<std::uint8_t>* key, std::string* error) {
  std::string data;
  if (!read_file(path, kMaxKeyFileBytes, &data, error)) {
    *error = "key file " + *error;
    return false;
  }
  auto refuse = [&](const std::string& why) {
    *error = "key file " + path + ": " + why;
    return false;
  };
  if (data.size() > kMaxKeyFileBytes) return refuse("larger than 4096 bytes (not a key file?)");

  const auto is_space = [](char ch) { return ch == ' ' || ch == '\n' || ch == '\r' || ch == '\t'; };
  std::size_t b = 0, e = data.size();
  while (b < e && is_space(data[b])) ++b;
  while (e > b && is_space(data[e - 1])) --e;
  const bool hex = e > b && std::all_of(data.begin() + static_cast<std::ptrdiff_t>(b),
                                        data.begin() + static_cast<std::ptrdiff_t>(e),
                                        [](char ch) { return hex_digit(ch) >= 0; });
  std::vector<std::uint8_t> k;
  if (hex) {
    if ((e - b) % 2 != 0) return refuse("odd number of hex digits");
    for (std::size_t i = b; i < e; i += 2)
      k.push_back(static_cast<std::uint8_t>(hex_digit(data[i]) * 16 + hex_digit(data[i + 1])));
    if (k.size() < kMinKeyBytes)
      return refuse(std::to_string(e - b) + " hex digits, need at least 64 (32 bytes)");
  } else {
    k.assign(data.begin(), data.end());
    if (k.size() < kMinKeyBytes)
      return refuse(std::to_string(k.size()) + " bytes, need at least 32 (or 64 hex digits)");
  }
  if (std::all_of(k.begin(), k.end(), [&](std::uint8_t v) { return v == k[0]; }))
    return refuse("every byte is the same (not a random key)");
  *key = std::move(k);
  std::fill(data.begin(), data.end(), '\0');
  return true;
}

}  // namespace lxg::tools
