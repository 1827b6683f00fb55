// The node's settings: one struct for the whole pipeline, its validation, and the firmware's
// binary blob.
//
// The host reads the JSON config of ARCHITECTURE.md (tools/lib/config_json.h); the firmware
// reads the same settings as a blob that `lxguard config --blob` writes. Both paths end in
// validate(), so a setting the host accepts is exactly a setting the board accepts. Defaults
// are the paper's chosen values (Wisultschew et al. 2021, section VII.A: threshold 9, 13
// dilations, point colour 34, min box 1100 px^2, 160 x 160 image, background frame 5), in
// learned mode (BackgroundConfig).
//
// Field names follow the JSON ("detect.threshold"); validate() names the field it refuses.
// Units are in the member names. Angles in 0.01 deg (the JSON's rotation_deg is converted to
// centidegrees, rounded half away from zero).
//
// Firmware blob, version 8 (little-endian, 196 bytes, layout defined once in config.cpp;
// version 2 appended the background model's fields of calibrate.h, offsets 128..147, version 3
// the range gate's, 148..151, version 4 the isolated-return filter's (isolated.h), 152..159,
// version 5 the small-object rule's (objects.h) in the reserved bytes 85..87 and 158..159,
// version 6 the persistence rule's (persistence.h), 160..167, version 7 the tracker's
// learned-mode fields (tracker.h) and the segmenter's (segments.h), 168..187, version 8 the
// airborne rule's (airborne.h), 188..191; an older blob is
// refused as an unsupported version):
//
// | offset | size | field                                                 |
// |--------|------|-------------------------------------------------------|
// | 0      | 4    | magic "LXGC" (4C 58 47 43)                            |
// | 4      | 2    | version = 8                                           |
// | 6      | 2    | reserved, 0                                           |
// | 8      | 4    | total length in bytes = 196                           |
// | 12     | 4    | lidar.source_ip (a.b.c.d as a << 24 | b << 16 ...)    |
// | 16     | 2    | lidar.data_port                                       |
// | 18     | 2    | lidar.position_port                                   |
// | 20     | 12   | pose.translation_mm x, y, z (i32)                     |
// | 32     | 12   | pose.rotation_cdeg x, y, z (i32)                      |
// | 44     | 2    | fov.start_cdeg                                        |
// | 46     | 2    | fov.end_cdeg                                          |
// | 48     | 24   | cr x min, x max, y min, y max, z min, z max (i32, mm) |
// | 72     | 2    | image.width                                           |
// | 74     | 2    | image.height                                          |
// | 76     | 1    | image.point_colour                                    |
// | 77     | 1    | detect.threshold                                      |
// | 78     | 2    | detect.dilate_iterations                              |
// | 80     | 4    | detect.min_area                                       |
// | 84     | 1    | detect.area_measure (0 contour, 1 pixels, 2 box)      |
// | 85     | 1    | detect.small_points                                   |
// | 86     | 2    | detect.small_size_mm                                  |
// | 88     | 4    | background.frame                                      |
// | 92     | 4    | tracker.max_disappeared                               |
// | 96     | 4    | tracker.gate_mm                                       |
// | 100    | 4    | tracker.alpha_q15 (i32)                               |
// | 104    | 4    | tracker.beta_q15 (i32)                                |
// | 108    | 4    | tracker.max_gap_us                                    |
// | 112    | 4    | alarm.hold_off_frames                                 |
// | 116    | 4    | node.id                                               |
// | 120    | 4    | uplink.dest_ip                                        |
// | 124    | 2    | uplink.port                                           |
// | 126    | 2    | uplink.heartbeat_ms                                   |
// | 128    | 1    | background.mode (0 golden, 1 learned)                 |
// | 129    | 1    | background.tolerance_px x                             |
// | 130    | 1    | background.tolerance_px z                             |
// | 131    | 1    | background.update (0 off, 1 on)                       |
// | 132    | 2    | background.calibration_frames                         |
// | 134    | 2    | background.spread_gain_pct                            |
// | 136    | 1    | background.min_returns_pct                            |
// | 137    | 1    | background.max_unstable_pct                           |
// | 138    | 1    | background.update_step                                |
// | 139    | 1    | reserved, 0                                           |
// | 140    | 4    | background.update_quiet_s                             |
// | 144    | 4    | background.update_interval_s                          |
// | 148    | 1    | background.range_gate (0 off, 1 on)                   |
// | 149    | 1    | background.range_min_sweeps                           |
// | 150    | 2    | background.range_margin_mm                            |
// | 152    | 1    | background.isolated (0 off, 1 on)                     |
// | 153    | 1    | background.isolated_range_pct                         |
// | 154    | 2    | background.isolated_gap_cdeg                          |
// | 156    | 2    | background.isolated_range_mm                          |
// | 158    | 2    | detect.small_depth_mm                                 |
// | 160    | 1    | detect.persist_points                                 |
// | 161    | 1    | detect.persist_sweeps M                               |
// | 162    | 1    | detect.persist_sweeps N                               |
// | 163    | 1    | reserved, 0                                           |
// | 164    | 2    | detect.persist_radius_mm                              |
// | 166    | 2    | detect.persist_edge_mm                                |
// | 168    | 2    | tracker.manoeuvre_mm                                  |
// | 170    | 2    | tracker.size_change_mm                                |
// | 172    | 2    | tracker.fragment_slack_mm                             |
// | 174    | 2    | tracker.size_gate_mm                                  |
// | 176    | 2    | segments.theta_cdeg                                   |
// | 178    | 2    | segments.max_jump_mm                                  |
// | 180    | 2    | segments.max_gap_cdeg                                 |
// | 182    | 2    | segments.merge_gap_mm                                 |
// | 184    | 1    | segments.min_points                                   |
// | 185    | 1    | reserved, 0                                           |
// | 186    | 2    | segments.occluded_gap_cdeg                            |
// | 188    | 2    | detect.airborne_size_mm                               |
// | 190    | 2    | detect.airborne_height_mm                             |
// | 192    | 4    | CRC-32 (crc32.h) of bytes 0..191                      |
//
// node.key_file is a host path and is not in the blob: the node's key is provisioned into the
// board's key storage separately, never next to settings that are copied around freely.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "lxguard/track/alarm.h"
#include "lxguard/site/calibrate.h"
#include "lxguard/scene/isolated.h"
#include "lxguard/scene/objects.h"
#include "lxguard/scene/airborne.h"
#include "lxguard/scene/persistence.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/scene/segments.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/track/tracker.h"

namespace lxg {

constexpr std::uint32_t ipv4(std::uint8_t a, std::uint8_t b, std::uint8_t c, std::uint8_t d) {
  return (std::uint32_t{a} << 24) | (std::uint32_t{b} << 16) | (std::uint32_t{c} << 8) | d;
}

// Bounds validate() enforces (beyond the obvious ones stated with each field).
inline constexpr std::int32_t kMaxCoordinateMm = 100000;   // the VLP-16's 100 m range
inline constexpr std::int32_t kMaxRotationCdeg = 18000;    // +-180 deg
inline constexpr std::uint16_t kMaxDilateIterations = 255;
// Sanity bounds that catch typos (at 10 Hz, 1000 frames are 100 s); the modules accept more.
inline constexpr std::uint32_t kMaxDisappearedFrames = 1000;
inline constexpr std::uint32_t kMaxHoldOffFrames = 1000;
inline constexpr std::uint32_t kMaxBackgroundFrame = 1000000;
inline constexpr std::uint16_t kMinHeartbeatMs = 20;
inline constexpr std::size_t kMaxKeyFilePathBytes = 256;  // including the terminating NUL

struct LidarConfig {
  std::uint32_t source_ip = ipv4(192, 168, 1, 201);  // 0.0.0.0 accepts any source
  std::uint16_t data_port = 2368;
  std::uint16_t position_port = 8308;
  bool operator==(const LidarConfig&) const = default;
};

// The lidar's mounting pose; cr_mm and every output coordinate are in the frame after it.
// The order in which the three rotations apply is geom's contract.
struct PoseConfig {
  std::int32_t translation_mm[3] = {0, 0, 0};
  std::int32_t rotation_cdeg[3] = {0, 0, 0};  // about x, y, z
  bool operator==(const PoseConfig&) const = default;
};

// [start, end) azimuth in 0.01 deg, crossing 0 when start > end. end may be 36000 ([0, 36000)
// is the full circle); start == end is refused as ambiguous.
struct FovConfig {
  std::uint16_t start_cdeg = 27000;
  std::uint16_t end_cdeg = 9000;
  bool operator==(const FovConfig&) const = default;
};

struct RangeMm {
  std::int32_t min_mm = 0;
  std::int32_t max_mm = 0;
  bool operator==(const RangeMm&) const = default;
};

// The critical region: an axis-aligned box, both ends inclusive (raster_map.h).
struct CrConfig {
  RangeMm x{-12500, 12500};
  RangeMm y{3000, 14000};
  RangeMm z{-1700, 2300};
  bool operator==(const CrConfig&) const = default;
};

struct ImageConfig {
  std::uint16_t width = 160;
  std::uint16_t height = 160;
  std::uint8_t point_colour = 34;
  bool operator==(const ImageConfig&) const = default;
};

// detect.min_area and area_measure are objects.h's ObjectParams (see object_params()).
struct DetectConfig {
  std::uint8_t threshold = DetectParams{}.threshold;                  // pixel kept when |diff| > threshold
  std::uint16_t dilate_iterations = DetectParams{}.dilate_iterations; // one (2N+1) x (2N+1) dilation
  std::uint32_t min_area = ObjectParams{}.min_area;  // px^2; an object is kept when its area exceeds it
  AreaMeasure area_measure = ObjectParams{}.area_measure;
  // Small objects (objects.h): behind the range gate only (learned mode), a component under the
  // min area is kept when its foreground points lying at least small_depth_mm in front of the
  // static scene number at least small_points and span at least small_size_mm in x, y or z.
  // small_size_mm 0 turns it off (the paper's area rule alone). Not the paper's: the paper's
  // min area loses a 0.3 m object, and the paper had no foreground points to ask.
  std::uint16_t small_size_mm = ObjectParams{}.small_size_mm;
  std::uint8_t small_points = ObjectParams{}.small_points;
  std::uint16_t small_depth_mm = ObjectParams{}.small_depth_mm;
  // Persistence of weak evidence (persistence.h), behind the range gate only: an object of fewer
  // than persist_points returns alarms once seen in persist_sweeps [M, N] (M of the last N
  // sweeps) within persist_radius_mm, at once when it comes within persist_edge_mm of the CR's
  // x or y side. persist_points 0 turns it off.
  std::uint8_t persist_points = PersistenceParams{}.weak_points;
  std::uint8_t persist_sweeps[2] = {PersistenceParams{}.sweeps_m, PersistenceParams{}.sweeps_n};
  std::uint16_t persist_radius_mm = PersistenceParams{}.radius_mm;
  std::uint16_t persist_edge_mm = PersistenceParams{}.edge_mm;
  // The airborne rule (airborne.h), behind the range gate only: an object no larger than
  // airborne_size_mm on any axis, its lowest return airborne_height_mm or more over the CR floor,
  // with free space of that height under it, is weather and raises nothing. airborne_size_mm 0
  // turns it off.
  std::uint16_t airborne_size_mm = AirborneParams{}.max_size_mm;
  std::uint16_t airborne_height_mm = AirborneParams{}.min_height_mm;
  bool operator==(const DetectConfig&) const = default;
};

// The background model (calibrate.h). "golden" is the paper's: frame `frame` of the input, one
// global threshold. "learned" calibrates from `calibration_frames` sweeps starting at `frame`,
// learning a per-pixel tolerance of the site's scatter; `update` turns on the guarded slow
// update of the reference (Pipeline). Defaults: learned mode with the range gate, the isolated
// filter and the small-object rule, the settings the README's held-out figures were measured
// with (the paper's golden chain alarms on nearly every sweep of a cluttered site); "golden"
// keeps the paper's chain bit for bit. No update by default.
struct BackgroundConfig {
  std::uint32_t frame = 5;  // golden: this frame of the input, counted from 0; learned: the first
  BackgroundMode mode = BackgroundMode::kLearned;
  std::uint16_t calibration_frames = CalibrationParams{}.frames;
  std::uint8_t tolerance_px[2] = {CalibrationParams{}.tolerance_x_px, CalibrationParams{}.tolerance_z_px};
  std::uint16_t spread_gain_pct = CalibrationParams{}.spread_gain_pct;
  std::uint8_t min_returns_pct = CalibrationParams{}.min_returns_pct;
  std::uint8_t max_unstable_pct = CalibrationParams{}.max_unstable_pct;
  bool update = UpdateParams{}.enabled;
  std::uint32_t update_quiet_s = UpdateParams{}.quiet_s;
  std::uint32_t update_interval_s = UpdateParams{}.interval_s;
  std::uint8_t update_step = UpdateParams{}.step;
  // The per-ray range gate (range_gate.h), learned mode only: N sweeps learn it, then the next
  // N (gated) sweeps learn the XZ band model.
  bool range_gate = RangeGateParams{}.enabled;
  std::uint16_t range_margin_mm = RangeGateParams{}.margin_mm;
  std::uint8_t range_min_sweeps = RangeGateParams{}.min_sweeps;
  // The isolated-return filter behind the gate (isolated.h): a foreground return is kept only
  // when another one backs it up. On by default here (the filter module's own default is off):
  // the small-object rule (detect.small_size_mm) must not be fed lone rain or snow returns.
  bool isolated = true;
  std::uint16_t isolated_gap_cdeg = IsolatedParams{}.max_gap_cdeg;
  std::uint16_t isolated_range_mm = IsolatedParams{}.range_tolerance_mm;
  std::uint8_t isolated_range_pct = IsolatedParams{}.range_tolerance_pct;
  bool operator==(const BackgroundConfig&) const = default;
};

// tracker.h's TrackerParams, field for field (tracker_params()); defaults are the tracker's.
struct TrackerConfig {
  std::uint32_t max_disappeared = TrackerParams{}.max_disappeared;  // frames unseen, 0..1000
  std::uint32_t gate_mm = TrackerParams{}.match_radius_mm;  // the match radius, 1..kMaxMatchRadiusMm
  std::int32_t alpha_q15 = TrackerParams{}.alpha_q15;
  std::int32_t beta_q15 = TrackerParams{}.beta_q15;
  std::uint32_t max_gap_us = TrackerParams{}.max_gap_us;
  // Learned mode only (behind the schedule, tracker.h); each 0..10000, 0 turns the rule off.
  std::uint16_t manoeuvre_mm = TrackerParams{}.manoeuvre_mm;
  std::uint16_t size_change_mm = TrackerParams{}.size_change_mm;
  std::uint16_t fragment_slack_mm = TrackerParams{}.fragment_slack_mm;
  std::uint16_t size_gate_mm = TrackerParams{}.size_gate_mm;
  bool operator==(const TrackerConfig&) const = default;
};

// segments.h's SegmentParams (segment_params()); defaults are the segmenter's. (Whether it runs
// is not a setting: learned mode behind a range gate, the Pipeline asks.)
struct SegmentsConfig {
  std::uint16_t theta_cdeg = SegmentParams{}.theta_cdeg;
  std::uint16_t max_jump_mm = SegmentParams{}.max_jump_mm;
  std::uint16_t max_gap_cdeg = SegmentParams{}.max_gap_cdeg;
  std::uint16_t merge_gap_mm = SegmentParams{}.merge_gap_mm;
  std::uint8_t min_points = SegmentParams{}.min_points;
  std::uint16_t occluded_gap_cdeg = SegmentParams{}.occluded_gap_cdeg;
  bool operator==(const SegmentsConfig&) const = default;
};

// alarm.h's AlarmParams (alarm_params()).
struct AlarmConfig {
  std::uint32_t hold_off_frames = AlarmParams{}.hold_off_frames;  // 0..1000
  bool operator==(const AlarmConfig&) const = default;
};

struct NodeConfig {
  std::uint32_t id = 1;  // 1..2^32-1 (0 is never a node)
  char key_file[kMaxKeyFilePathBytes] = "node.key";  // host only; NUL-terminated, NUL-padded
  bool operator==(const NodeConfig&) const = default;
};

// Where and how often the node sends its alerts (message.h). The destination is site-specific:
// the default is a placeholder on a private network, not a promise.
struct UplinkConfig {
  std::uint32_t dest_ip = ipv4(192, 168, 2, 1);
  std::uint16_t port = 47800;
  std::uint16_t heartbeat_ms = 250;  // kMinHeartbeatMs..1000 (message.h kMaxHeartbeatMs)
  bool operator==(const UplinkConfig&) const = default;
};

struct Config {
  LidarConfig lidar;
  PoseConfig pose;
  FovConfig fov;
  CrConfig cr;
  ImageConfig image;
  DetectConfig detect;
  BackgroundConfig background;
  TrackerConfig tracker;
  SegmentsConfig segments;
  AlarmConfig alarm;
  NodeConfig node;
  UplinkConfig uplink;
  bool operator==(const Config&) const = default;
};

// Ok, or the first impossible setting with its field name: "detect.threshold: must be 0..254".
// Includes the tracker's own validate(TrackerParams).
Status validate(const Config& c);

// The settings each module takes, from one config.
// The range gate is learned and used only by the learned background with range_gate on.
inline bool range_gate_active(const Config& c) {
  return c.background.mode == BackgroundMode::kLearned && c.background.range_gate;
}
// As written: the small-object rule acts only behind a range gate (foreground.h
// small_object_rule_behind), which the front end applies.
inline ObjectParams object_params(const Config& c) {
  ObjectParams p;
  p.min_area = c.detect.min_area;
  p.area_measure = c.detect.area_measure;
  p.small_size_mm = c.detect.small_size_mm;
  p.small_points = c.detect.small_points;
  p.small_depth_mm = c.detect.small_depth_mm;
  return p;
}
// As written: the rule acts only behind a range gate (the Pipeline and explore apply it there).
inline PersistenceParams persistence_params(const Config& c) {
  PersistenceParams p;
  p.weak_points = c.detect.persist_points;
  p.sweeps_m = c.detect.persist_sweeps[0];
  p.sweeps_n = c.detect.persist_sweeps[1];
  p.radius_mm = c.detect.persist_radius_mm;
  p.edge_mm = c.detect.persist_edge_mm;
  return p;
}
// As written: the rule acts only behind a range gate (the Pipeline and explore apply it there).
inline AirborneParams airborne_params(const Config& c) {
  AirborneParams p;
  p.max_size_mm = c.detect.airborne_size_mm;
  p.min_height_mm = c.detect.airborne_height_mm;
  return p;
}
inline TrackerParams tracker_params(const Config& c) {
  TrackerParams p;
  p.max_disappeared = c.tracker.max_disappeared;
  p.match_radius_mm = c.tracker.gate_mm;
  p.alpha_q15 = c.tracker.alpha_q15;
  p.beta_q15 = c.tracker.beta_q15;
  p.max_gap_us = c.tracker.max_gap_us;
  p.manoeuvre_mm = c.tracker.manoeuvre_mm;
  p.size_change_mm = c.tracker.size_change_mm;
  p.fragment_slack_mm = c.tracker.fragment_slack_mm;
  p.size_gate_mm = c.tracker.size_gate_mm;
  p.cr_mm = {c.cr.x.min_mm, c.cr.y.min_mm, c.cr.z.min_mm, c.cr.x.max_mm, c.cr.y.max_mm, c.cr.z.max_mm};
  p.cr_known = true;
  return p;
}
inline SegmentParams segment_params(const Config& c) {
  SegmentParams p;
  p.theta_cdeg = c.segments.theta_cdeg;
  p.max_jump_mm = c.segments.max_jump_mm;
  p.max_gap_cdeg = c.segments.max_gap_cdeg;
  p.merge_gap_mm = c.segments.merge_gap_mm;
  p.min_points = c.segments.min_points;
  p.occluded_gap_cdeg = c.segments.occluded_gap_cdeg;
  return p;
}
inline CalibrationParams calibration_params(const Config& c) {
  CalibrationParams p;
  p.mode = c.background.mode;
  p.frames = c.background.calibration_frames;
  p.tolerance_x_px = c.background.tolerance_px[0];
  p.tolerance_z_px = c.background.tolerance_px[1];
  p.spread_gain_pct = c.background.spread_gain_pct;
  p.min_returns_pct = c.background.min_returns_pct;
  p.max_unstable_pct = c.background.max_unstable_pct;
  return p;
}
inline UpdateParams update_params(const Config& c) {
  UpdateParams p;
  p.enabled = c.background.update;
  p.quiet_s = c.background.update_quiet_s;
  p.interval_s = c.background.update_interval_s;
  p.step = c.background.update_step;
  return p;
}
inline RangeGateParams range_gate_params(const Config& c) {
  RangeGateParams p;
  p.enabled = c.background.range_gate;
  p.margin_mm = c.background.range_margin_mm;
  p.min_sweeps = c.background.range_min_sweeps;
  return p;
}
inline IsolatedParams isolated_params(const Config& c) {
  IsolatedParams p;
  p.enabled = c.background.isolated;
  p.max_gap_cdeg = c.background.isolated_gap_cdeg;
  p.range_tolerance_mm = c.background.isolated_range_mm;
  p.range_tolerance_pct = c.background.isolated_range_pct;
  return p;
}
inline AlarmParams alarm_params(const Config& c) {
  AlarmParams p;
  p.hold_off_frames = c.alarm.hold_off_frames;
  return p;
}

// Copies `path` into c->node.key_file (NUL-padded). Refuses an empty path or one that does not
// fit (kMaxKeyFilePathBytes - 1 bytes), leaving the old value.
Status set_key_file(Config* c, const char* path, std::size_t length);

inline constexpr std::uint8_t kConfigBlobMagic[4] = {'L', 'X', 'G', 'C'};
inline constexpr std::uint16_t kConfigBlobVersion = 8;
inline constexpr std::size_t kConfigBlobBytes = 196;

// The pose, FoV and CR fields (24 + 4 + 24 bytes) in the order the config blob stores them,
// and the calibration file too (calib_file.h): `c` is anything with pose, fov and cr members,
// `io` a byte_io.h FieldWriter or FieldReader (or one derived from them).
template <typename Io, typename C>
void pose_fov_cr_fields(Io& io, C& c) {
  for (auto& v : c.pose.translation_mm) io.i32(v);
  for (auto& v : c.pose.rotation_cdeg) io.i32(v);
  io.u16(c.fov.start_cdeg);
  io.u16(c.fov.end_cdeg);
  for (auto* r : {&c.cr.x, &c.cr.y, &c.cr.z}) {
    io.i32(r->min_mm);
    io.i32(r->max_mm);
  }
}

// Writes the blob of a valid config; returns its size (kConfigBlobBytes).
Result<std::size_t> encode_config_blob(const Config& c, MutableByteSpan out);
// Parses and checks a blob: size, magic, version, length, CRC, reserved bytes, then validate().
// On error the reason names what is wrong ("config blob: bad CRC", "image.width: must be ...").
// node.key_file keeps its default (it is not in the blob).
Status decode_config_blob(ByteSpan blob, Config* out);

}  // namespace lxg
