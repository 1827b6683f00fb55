// The JSON config of ARCHITECTURE.md, read into lxg::Config, and the node key file.
//
// Every field is optional and starts from the paper's defaults (config.h). Refused, with the
// field named: unknown fields ("detect.treshold: unknown field"), duplicate fields, wrong types
// ("cr_mm.x: expected [min, max] integers"), values that do not fit the field's type, then
// whatever validate() refuses ("detect.threshold: must be 0..254 ..."). A config that loads here
// is therefore one the board accepts. IPv4 addresses are dotted-quad strings; rotation_deg takes
// any numbers (rounded to the nearest 0.01 deg); area_measure is "contour", "pixels" or "box".
// Beyond ARCHITECTURE.md's fields: tracker.alpha_q15, beta_q15, max_gap_us (tracker.h),
// uplink.dest_ip, port, heartbeat_ms (config.h, message.h), and the background model's
// (calibrate.h): background.mode ("learned", the default, or "golden", the paper's chain),
// calibration_frames (1..16), tolerance_px ([x, z], 0..4 each), spread_gain_pct (0..1000),
// min_returns_pct (0..100), max_unstable_pct (1..100), update (true/false), update_quiet_s
// (0..86400), update_interval_s (1..86400), update_step (1..255).
//
// Key file (node.key_file, `lxguard listen --key`): either
//   - hex text: only hex digits, optionally surrounded by whitespace (a trailing newline), at
//     least 64 digits (32 bytes), an even count; or
//   - raw bytes: anything else, at least 32 bytes, used as is.
// A file of 32+ raw bytes that happens to be all hex digits is read as hex; make binary keys
// from a random source (`head -c 32 /dev/urandom > node.key`) and this cannot matter. Keys of
// one repeated byte (all zeros, a file of spaces) are refused, and so are files over 4 KiB: a
// key is not that big, and the limit catches a mistyped path to some other file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/site/config.h"

namespace lxg::tools {

// Parses JSON text into *out (from defaults) and validates it. On failure returns false with
// *error a one-line reason naming the field; *out is then unchanged. `sets_source_ip` (may be
// null) says whether the text names lidar.source_ip: a capture replayed with a config that does
// not may take the capture's one lidar source (run_setup.h).
bool parse_config_json(const std::string& text, Config* out, std::string* error,
                       bool* sets_source_ip = nullptr);
// Reads and parses a file; errors start with the path ("site.json: detect.threshold: ...").
bool load_config_file(const std::string& path, Config* out, std::string* error,
                      bool* sets_source_ip = nullptr);

// The effective config as JSON, every field, in the order of ARCHITECTURE.md; parsing the text
// gives the same Config back. indent < 0 writes one line.
std::string config_to_json(const Config& c, int indent = 2);

// node.key_file as a path: absolute ones as they are, relative ones against the directory of
// the config file that named them (so a config and its key can move together).
std::string resolve_key_file(const std::string& config_path, const Config& c);

inline constexpr std::size_t kMaxKeyFileBytes = 4096;
bool read_key_file(const std::string& path, std::vector<std::uint8_t>* key, std::string* error);

}  // namespace lxg::tools
