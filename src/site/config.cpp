#include "lxguard/site/config.h"

#include <cstring>

#include "lxguard/base/byte_io.h"
#include "lxguard/base/crc32.h"
#include "lxguard/base/limits.h"
#include "lxguard/link/message.h"

namespace lxg {
namespace {

Status bad(const char* reason) { return Status(StatusCode::kInvalidArgument, reason); }

bool within(std::int32_t v, std::int32_t limit) { return v >= -limit && v <= limit; }

// The CR's reach: the VLP-16's on the host; in a build with 16-bit points (point.h) the crop box,
// the CR grown by the range gate's guard band, must fit their coordinates.
#if LXG_WIDE_POINTS
constexpr std::int32_t kMaxCrMm = kMaxCoordinateMm;
#define LXG_CR_LIMIT "+-100000 mm"
#else
constexpr std::int32_t kMaxCrMm = kMaxPointCoordMm - kRangeGateGuardMm;
static_assert(kMaxCrMm == 32267, "the message below");
#define LXG_CR_LIMIT "+-32267 mm in this build (16-bit points, the range gate's guard band; LXG_WIDE_POINTS=1 for more)"
#endif

Status check_range(const RangeMm& r, const char* not_ordered, const char* too_far) {
  if (!within(r.min_mm, kMaxCrMm) || !within(r.max_mm, kMaxCrMm)) return bad(too_far);
  if (r.min_mm >= r.max_mm) return bad(not_ordered);
  return Status::ok();
}

// The one description of the blob layout (config.h table), used for writing and for reading:
// `Io` is a writer taking values or a reader filling references. Reserved fields go through
// `reserved` so the reader can insist on zeros.
// The tracker's learned-mode distances (tracker.h) in the blob's 16-bit fields.
constexpr std::uint16_t kMaxTrackerRuleMm = 10000;

template <typename Io, typename C>
void blob_fields(Io& io, C& c) {
  io.u32(c.lidar.source_ip);
  io.u16(c.lidar.data_port);
  io.u16(c.lidar.position_port);
  pose_fov_cr_fields(io, c);
  io.u16(c.image.width);
  io.u16(c.image.height);
  io.u8(c.image.point_colour);
  io.u8(c.detect.threshold);
  io.u16(c.detect.dilate_iterations);
  io.u32(c.detect.min_area);
  io.area(c.detect.area_measure);
  io.u8(c.detect.small_points);
  io.u16(c.detect.small_size_mm);
  io.u32(c.background.frame);
  io.u32(c.tracker.max_disappeared);
  io.u32(c.tracker.gate_mm);
  io.i32(c.tracker.alpha_q15);
  io.i32(c.tracker.beta_q15);
  io.u32(c.tracker.max_gap_us);
  io.u32(c.alarm.hold_off_frames);
  io.u32(c.node.id);
  io.u32(c.uplink.dest_ip);
  io.u16(c.uplink.port);
  io.u16(c.uplink.heartbeat_ms);
  io.mode(c.background.mode);
  io.u8(c.background.tolerance_px[0]);
  io.u8(c.background.tolerance_px[1]);
  io.flag(c.background.update);
  io.u16(c.background.calibration_frames);
  io.u16(c.background.spread_gain_pct);
  io.u8(c.background.min_returns_pct);
  io.u8(c.background.max_unstable_pct);
  io.u8(c.background.update_step);
  io.reserved8();
  io.u32(c.background.update_quiet_s);
  io.u32(c.background.update_interval_s);
  io.flag(c.background.range_gate);
  io.u8(c.background.range_min_sweeps);
  io.u16(c.background.range_margin_mm);
  io.flag(c.background.isolated);
  io.u8(c.background.isolated_range_pct);
  io.u16(c.background.isolated_gap_cdeg);
  io.u16(c.background.isolated_range_mm);
  io.u16(c.detect.small_depth_mm);
  io.u8(c.detect.persist_points);
  io.u8(c.detect.persist_sweeps[0]);
  io.u8(c.detect.persist_sweeps[1]);
  io.reserved8();
  io.u16(c.detect.persist_radius_mm);
  io.u16(c.detect.persist_edge_mm);
  io.u16(c.tracker.manoeuvre_mm);
  io.u16(c.tracker.size_change_mm);
  io.u16(c.tracker.fragment_slack_mm);
  io.u16(c.tracker.size_gate_mm);
  io.u16(c.segments.theta_cdeg);
  io.u16(c.segments.max_jump_mm);
  io.u16(c.segments.max_gap_cdeg);
  io.u16(c.segments.merge_gap_mm);
  io.u8(c.segments.min_points);
  io.reserved8();
  io.u16(c.segments.occluded_gap_cdeg);
  io.u16(c.detect.airborne_size_mm);
  io.u16(c.detect.airborne_height_mm);
}

struct BlobWriter : FieldWriter {
  void area(AreaMeasure m) { w.u8(static_cast<std::uint8_t>(m)); }
  void mode(BackgroundMode m) { w.u8(static_cast<std::uint8_t>(m)); }
  void flag(bool v) { w.u8(v ? 1 : 0); }
};

struct BlobReader : FieldReader {
  bool flags_clear = true;  // booleans are 0 or 1
  void area(AreaMeasure& m) { m = static_cast<AreaMeasure>(r.u8()); }  // validate() judges it
  void mode(BackgroundMode& m) { m = static_cast<BackgroundMode>(r.u8()); }  // so does this
  void flag(bool& v) {
    const std::uint8_t b = r.u8();
    v = b != 0;
    flags_clear = flags_clear && b <= 1;
  }
};

constexpr std::size_t kBlobHeaderBytes = 12;
constexpr std::size_t kBlobCrcBytes = 4;

}  // namespace

Status validate(const Config& c) {
  if (c.lidar.data_port == 0) return bad("lidar.data_port: must be 1..65535");
  if (c.lidar.position_port == 0) return bad("lidar.position_port: must be 1..65535");
  if (c.lidar.position_port == c.lidar.data_port)
    return bad("lidar.position_port: must differ from lidar.data_port");

  for (std::int32_t v : c.pose.translation_mm)
    if (!within(v, kMaxCoordinateMm)) return bad("pose.translation_mm: each must be within +-100000 mm");
  for (std::int32_t v : c.pose.rotation_cdeg)
    if (!within(v, kMaxRotationCdeg)) return bad("pose.rotation_deg: each must be within +-180 deg");

  if (c.fov.start_cdeg > 35999) return bad("fov_cdeg: start must be 0..35999");
  if (c.fov.end_cdeg > 36000) return bad("fov_cdeg: end must be 0..36000");
  if (c.fov.start_cdeg == c.fov.end_cdeg)
    return bad("fov_cdeg: start and end must differ ([0, 36000] is the full circle)");

  LXG_TRY(check_range(c.cr.x, "cr_mm.x: min must be below max", "cr_mm.x: must be within " LXG_CR_LIMIT));
  LXG_TRY(check_range(c.cr.y, "cr_mm.y: min must be below max", "cr_mm.y: must be within " LXG_CR_LIMIT));
  LXG_TRY(check_range(c.cr.z, "cr_mm.z: min must be below max", "cr_mm.z: must be within " LXG_CR_LIMIT));

  if (c.image.width == 0 || c.image.width > kMaxImageWidth) return bad("image.width: must be 1.." LXG_STRINGIFY(LXG_MAX_IMAGE_WIDTH));
  if (c.image.height == 0 || c.image.height > kMaxImageHeight) return bad("image.height: must be 1.." LXG_STRINGIFY(LXG_MAX_IMAGE_HEIGHT));
  static_assert(kMaxImageWidth == LXG_MAX_IMAGE_WIDTH && kMaxImageHeight == LXG_MAX_IMAGE_HEIGHT);
  if (c.image.point_colour == 0) return bad("image.point_colour: must be 1..255 (0 draws nothing)");

  if (c.detect.threshold == 255)
    return bad("detect.threshold: must be 0..254 (nothing is above 255)");
  if (c.detect.dilate_iterations > kMaxDilateIterations)
    return bad("detect.dilate_iterations: must be 0..255");
  if (c.detect.area_measure != AreaMeasure::kContour && c.detect.area_measure != AreaMeasure::kPixels &&
      c.detect.area_measure != AreaMeasure::kBox)
    return bad("detect.area_measure: must be contour, pixels or box");
  // An object is kept when its area exceeds min_area: a limit at or above the largest area the
  // image can produce would make every crossing look empty.
  const std::uint32_t w = c.image.width, h = c.image.height;
  const std::uint32_t largest = c.detect.area_measure == AreaMeasure::kContour ? (w - 1) * (h - 1) : w * h;
  if (c.detect.min_area >= largest)
    return bad("detect.min_area: must be below the largest area the image allows");

  if (c.background.frame > kMaxBackgroundFrame) return bad("background.frame: must be 0..1000000");
  LXG_TRY(validate(calibration_params(c)));  // mode, calibration_frames, tolerance_px, ...
  LXG_TRY(validate(update_params(c)));
  LXG_TRY(validate(range_gate_params(c)));
  LXG_TRY(validate(isolated_params(c)));
  LXG_TRY(validate(object_params(c)));  // judged as written, whether or not a range gate makes it act
  LXG_TRY(validate(persistence_params(c)));  // so is this
  LXG_TRY(validate(airborne_params(c)));     // and this
  if (range_gate_active(c)) {
    LXG_TRY(validate_gate_sweeps(range_gate_params(c), c.background.calibration_frames));
    // The gate's tables hold the FoV's window of a build's capacity (range_gate.h).
    const std::uint32_t start = c.fov.start_cdeg, end = c.fov.end_cdeg % 36000u;
    RangeGateWindow window;
    LXG_TRY(RangeGateWindow::for_fov(start, end == start ? 36000u : (end + 36000u - start) % 36000u, &window));
  }
  if (c.tracker.max_disappeared > kMaxDisappearedFrames)
    return bad("tracker.max_disappeared: must be 0..1000");
  if (c.tracker.manoeuvre_mm > kMaxTrackerRuleMm) return bad("tracker.manoeuvre_mm: must be 0..10000");
  if (c.tracker.size_change_mm > kMaxTrackerRuleMm) return bad("tracker.size_change_mm: must be 0..10000");
  if (c.tracker.fragment_slack_mm > kMaxTrackerRuleMm) return bad("tracker.fragment_slack_mm: must be 0..10000");
  if (c.tracker.size_gate_mm > kMaxTrackerRuleMm) return bad("tracker.size_gate_mm: must be 0..10000");
  LXG_TRY(validate(tracker_params(c)));  // gate, gains, gap: the tracker's own rules
  LXG_TRY(validate(segment_params(c)));   // the segmenter's, named "segments.*"
  if (c.alarm.hold_off_frames > kMaxHoldOffFrames) return bad("alarm.hold_off_frames: must be 0..1000");

  if (c.node.id == 0) return bad("node.id: must be 1..4294967295");
  if (c.node.key_file[0] == '\0' || std::memchr(c.node.key_file, 0, kMaxKeyFilePathBytes) == nullptr)
    return bad("node.key_file: must be a non-empty path");

  if (c.uplink.dest_ip == 0) return bad("uplink.dest_ip: must not be 0.0.0.0");
  if (c.uplink.port == 0) return bad("uplink.port: must be 1..65535");
  if (c.uplink.heartbeat_ms < kMinHeartbeatMs || c.uplink.heartbeat_ms > kMaxHeartbeatMs)
    return bad("uplink.heartbeat_ms: must be 20..1000");
  return Status::ok();
}

Status set_key_file(Config* c, const char* path, std::size_t length) {
  if (length == 0) return bad("node.key_file: must be a non-empty path");
  if (length >= kMaxKeyFilePathBytes) return bad("node.key_file: longer than 255 bytes");
  if (std::memchr(path, 0, length) != nullptr) return bad("node.key_file: contains a NUL byte");
  std::memset(c->node.key_file, 0, kMaxKeyFilePathBytes);
  std::memcpy(c->node.key_file, path, length);
  return Status::ok();
}

Result<std::size_t> encode_config_blob(const Config& c, MutableByteSpan out) {
  LXG_TRY(validate(c));
  if (out.size() < kConfigBlobBytes)
    return Status(StatusCode::kResourceExhausted, "config blob: output buffer too small");
  BlobWriter io{{ByteWriter(out)}};
  io.w.bytes(kConfigBlobMagic, sizeof(kConfigBlobMagic));
  io.w.u16(kConfigBlobVersion);
  io.w.u16(0);
  io.w.u32(static_cast<std::uint32_t>(kConfigBlobBytes));
  blob_fields(io, c);
  const std::size_t body = kConfigBlobBytes - kBlobCrcBytes;
  if (!io.w.ok() || io.w.size() != body)
    return Status(StatusCode::kInternal, "config blob: layout mismatch");
  io.w.u32(crc32(ByteSpan(out.data(), body)));
  return kConfigBlobBytes;
}

Status decode_config_blob(ByteSpan blob, Config* out) {
  if (blob.size() < kBlobHeaderBytes + kBlobCrcBytes)
    return Status(StatusCode::kMalformed, "config blob: truncated header");
  if (std::memcmp(blob.data(), kConfigBlobMagic, sizeof(kConfigBlobMagic)) != 0)
    return Status(StatusCode::kMalformed, "config blob: bad magic (not an lxguard config)");
  const std::uint16_t version = load_le16(blob.data() + 4);
  if (version != kConfigBlobVersion)
    return Status(StatusCode::kUnsupported, "config blob: unsupported version");
  if (load_le16(blob.data() + 6) != 0)
    return Status(StatusCode::kMalformed, "config blob: reserved header bytes not zero");
  const std::uint32_t length = load_le32(blob.data() + 8);
  if (length != blob.size())
    return Status(StatusCode::kMalformed, "config blob: length field disagrees with the blob size");
  if (length != kConfigBlobBytes)
    return Status(StatusCode::kMalformed, "config blob: wrong length for its version");
  const std::size_t body = kConfigBlobBytes - kBlobCrcBytes;
  if (crc32(blob.first(body)) != load_le32(blob.data() + body))
    return Status(StatusCode::kDataLoss, "config blob: bad CRC (corrupted)");

  Config c;  // defaults, for the fields the blob does not carry (node.key_file)
  BlobReader io{{ByteReader(blob.subspan(kBlobHeaderBytes, body - kBlobHeaderBytes))}};
  blob_fields(io, c);
  if (!io.r.ok() || io.r.remaining() != 0)
    return Status(StatusCode::kInternal, "config blob: layout mismatch");
  if (!io.reserved_clear) return Status(StatusCode::kMalformed, "config blob: reserved bytes not zero");
  if (!io.flags_clear) return Status(StatusCode::kMalformed, "config blob: a flag byte is not 0 or 1");
  LXG_TRY(validate(c));
  *out = c;
  return Status::ok();
}

}  // namespace lxg
