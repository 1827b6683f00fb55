#include "lxguard/site/calib_file.h"

#include <cstring>

#include "lxguard/base/byte_io.h"
#include "lxguard/base/crc32.h"

namespace lxg {
namespace {

constexpr std::uint8_t kFlagLearned = 1;

// Header fields after magic, version, header size and length: the one description of the
// layout (calib_file.h table), for writing (values) and reading (references).
template <typename Io, typename G, typename I>
void header_fields(Io& io, G& g, I& info, std::uint8_t& mode, std::uint8_t& flags, std::uint16_t& gate_cells) {
  io.u16(g.image.width);
  io.u16(g.image.height);
  io.u8(g.image.point_colour);
  io.u8(mode);
  io.u16(info.sweeps);
  pose_fov_cr_fields(io, g);
  io.u8(info.tolerance_x_px);
  io.u8(info.tolerance_z_px);
  io.u16(info.spread_gain_pct);
  io.u8(info.threshold);
  io.u8(flags);
  io.reserved16();
  io.u32(info.first_frame);
  io.u32(info.first_t_us);
  io.i16(info.worst_excess);
  io.reserved16();
  io.u16(gate_cells);
  io.u16(info.range_margin_mm);
  io.u8(info.range_min_sweeps);
  io.reserved8();
  io.u16(info.range_gate_sweeps);
}

Status malformed(const char* reason) { return Status(StatusCode::kMalformed, reason); }
Status mismatch(const char* reason) { return Status(StatusCode::kFailedPrecondition, reason); }

// The first field of the geometry that differs, named as the config names it.
Status check_geometry(const CalibrationGeometry& got, const CalibrationGeometry& want) {
  if (got.image.width != want.image.width) return mismatch("calibration file: made for another image.width");
  if (got.image.height != want.image.height) return mismatch("calibration file: made for another image.height");
  if (got.image.point_colour != want.image.point_colour)
    return mismatch("calibration file: made for another image.point_colour");
  if (!(got.cr.x == want.cr.x)) return mismatch("calibration file: made for another cr_mm.x");
  if (!(got.cr.y == want.cr.y)) return mismatch("calibration file: made for another cr_mm.y");
  if (!(got.cr.z == want.cr.z)) return mismatch("calibration file: made for another cr_mm.z");
  if (!(got.fov == want.fov)) return mismatch("calibration file: made for another fov_cdeg");
  for (int i = 0; i < 3; ++i)
    if (got.pose.translation_mm[i] != want.pose.translation_mm[i])
      return mismatch("calibration file: made for another pose.translation_mm");
  for (int i = 0; i < 3; ++i)
    if (got.pose.rotation_cdeg[i] != want.pose.rotation_cdeg[i])
      return mismatch("calibration file: made for another pose.rotation_deg");
  return Status::ok();
}

}  // namespace

CalibrationGeometry calibration_geometry(const Config& c) {
  CalibrationGeometry g;
  g.pose = c.pose;
  g.fov = c.fov;
  g.cr = c.cr;
  g.image = c.image;
  return g;
}

bool is_calibration_file(ByteSpan head) {
  return head.size() >= sizeof kCalibrationFileMagic &&
         std::memcmp(head.data(), kCalibrationFileMagic, sizeof kCalibrationFileMagic) == 0;
}

Result<std::size_t> encode_calibration_file(const Background& bg, const CalibrationFileInfo& info_in,
                                            MutableByteSpan out, const RangeGate* gate) {
  const CalibrationGeometry& g = info_in.geometry;
  if (!bg.valid() || bg.width != g.image.width || bg.height != g.image.height)
    return Status(StatusCode::kInvalidArgument, "calibration file: background not set or not the image size");
  const bool has_gate = gate != nullptr && gate->valid();
  CalibrationFileInfo info = info_in;
  if (has_gate) {
    info.range_margin_mm = gate->margin_mm();
  } else {
    info.range_margin_mm = 0;
    info.range_min_sweeps = 0;
    info.range_gate_sweeps = 0;
  }
  std::uint16_t gate_cells = has_gate ? static_cast<std::uint16_t>(kRangeGateTurnCells) : 0;
  const std::size_t plane = static_cast<std::size_t>(bg.width) * bg.height;
  const std::size_t total = calibration_file_bytes(bg.width, bg.height, has_gate);
  if (out.size() < total) return Status(StatusCode::kResourceExhausted, "calibration file: output buffer too small");
  FieldWriter io{ByteWriter(out)};
  io.w.bytes(kCalibrationFileMagic, sizeof kCalibrationFileMagic);
  io.w.u16(kCalibrationFileVersion);
  io.w.u16(static_cast<std::uint16_t>(kCalibrationHeaderBytes));
  io.w.u32(static_cast<std::uint32_t>(total));
  std::uint8_t mode = static_cast<std::uint8_t>(info.mode);
  std::uint8_t flags = bg.learned ? kFlagLearned : 0;
  header_fields(io, g, info, mode, flags, gate_cells);
  if (!io.w.ok() || io.w.size() != kCalibrationHeaderBytes)
    return Status(StatusCode::kInternal, "calibration file: layout mismatch");
  io.w.bytes(bg.smoothed, plane);
  io.w.bytes(bg.tolerance_up, plane);
  io.w.bytes(bg.tolerance_down, plane);
  if (has_gate) {  // the whole turn, whatever window the gate's tables cover (range_gate.h)
    const RangeGateWindow& w = gate->window();
    for (std::size_t t = 0; t < kRangeGateTurnCells; ++t) {
      const std::int32_t c = w.cell_of_turn(t);
      io.w.u16(c < 0 ? std::uint16_t{0} : gate->table()[static_cast<std::size_t>(c)]);
    }
    for (std::size_t t = 0; t < kRangeGateTurnCells; ++t) {
      const std::int32_t c = w.cell_of_turn(t);
      io.w.u8(c < 0 ? std::uint8_t{0} : gate->unsteady()[static_cast<std::size_t>(c)]);
    }
  }
  io.w.u32(crc32(ByteSpan(out.data(), total - 4)));
  if (!io.w.ok()) return Status(StatusCode::kInternal, "calibration file: layout mismatch");
  return total;
}

Status decode_calibration_file(ByteSpan file, const CalibrationGeometry& expected, Background* bg,
                               CalibrationFileInfo* info_out, RangeGate* gate) {
  if (bg == nullptr) return Status(StatusCode::kInvalidArgument, "calibration file: no output");
  if (file.size() < kCalibrationHeaderBytes + 4) return malformed("calibration file: truncated header");
  if (!is_calibration_file(file)) return malformed("calibration file: bad magic (not an lxguard calibration)");
  const std::uint16_t version = load_le16(file.data() + 4);
  if (version == 1)
    return Status(StatusCode::kUnsupported,
                  "calibration file: version 1 (before the range gate) is no longer read: run lxguard calibrate again");
  if (version != kCalibrationFileVersion && version != 2)
    return Status(StatusCode::kUnsupported, "calibration file: unsupported version");
  if (load_le16(file.data() + 6) != kCalibrationHeaderBytes)
    return malformed("calibration file: wrong header size for version 2 or 3");
  const std::uint32_t length = load_le32(file.data() + 8);
  if (length != file.size()) return malformed("calibration file: length field disagrees with the file size");
  if (crc32(file.first(file.size() - 4)) != load_le32(file.data() + file.size() - 4))
    return Status(StatusCode::kDataLoss, "calibration file: bad CRC (corrupted)");

  CalibrationFileInfo info;
  std::uint8_t mode = 0, flags = 0;
  std::uint16_t gate_cells = 0;
  FieldReader io{ByteReader(file.subspan(12, kCalibrationHeaderBytes - 12))};
  header_fields(io, info.geometry, info, mode, flags, gate_cells);
  if (!io.r.ok() || io.r.remaining() != 0) return Status(StatusCode::kInternal, "calibration file: layout mismatch");
  if (!io.reserved_clear || (flags & ~kFlagLearned) != 0)
    return malformed("calibration file: reserved bytes not zero");
  const CalibrationGeometry& g = info.geometry;
  if (g.image.width == 0 || g.image.width > kMaxImageWidth || g.image.height == 0 ||
      g.image.height > kMaxImageHeight)
    return malformed("calibration file: image size outside 1..256 x 1..256");
  if (gate_cells != 0 && gate_cells != kRangeGateTurnCells)
    return malformed("calibration file: range gate is not 16 lasers x 1800 bins");
  const bool has_gate = gate_cells != 0;
  if (length != calibration_file_bytes(g.image.width, g.image.height, has_gate, version))
    return malformed("calibration file: length does not match the image size");
  if (has_gate && (info.range_margin_mm > kMaxRangeMarginMm || info.range_min_sweeps == 0 ||
                   info.range_min_sweeps > info.range_gate_sweeps || info.range_gate_sweeps > kMaxCalibrationFrames))
    return malformed("calibration file: range gate margin or sweeps out of range");
  if (!has_gate && (info.range_margin_mm != 0 || info.range_min_sweeps != 0 || info.range_gate_sweeps != 0))
    return malformed("calibration file: range gate fields set without a range gate");
  if (has_gate && gate == nullptr)
    return Status(StatusCode::kInvalidArgument, "calibration file: holds a range gate and the reader takes none");

  if (mode > static_cast<std::uint8_t>(BackgroundMode::kLearned)) return malformed("calibration file: unknown mode");
  info.mode = static_cast<BackgroundMode>(mode);
  if (has_gate && info.mode != BackgroundMode::kLearned)
    return malformed("calibration file: a range gate with a golden background");
  LXG_TRY(check_geometry(g, expected));

  const std::size_t plane = static_cast<std::size_t>(g.image.width) * g.image.height;
  const std::uint8_t* p = file.data() + kCalibrationHeaderBytes;
  bg->width = g.image.width;
  bg->height = g.image.height;
  std::memcpy(bg->smoothed, p, plane);
  std::memcpy(bg->tolerance_up, p + plane, plane);
  std::memcpy(bg->tolerance_down, p + 2 * plane, plane);
  background_changed(bg);
  info.learned = bg->learned;
  if (info.learned != ((flags & kFlagLearned) != 0)) {
    bg->width = bg->height = 0;
    if (gate) gate->clear();
    return malformed("calibration file: learned flag disagrees with the tolerances");
  }
  info.range_gate = has_gate;
  if (gate) {
    gate->clear();
    if (has_gate) {
      // Into the window the reader's gate has (the Pipeline's: its FoV's).
      LXG_TRY(gate->set_turn_le16(ByteSpan(p + 3 * plane, 2 * kRangeGateTurnCells), info.range_margin_mm, gate->window()));
      if (version >= 3)
        LXG_TRY(gate->set_turn_unsteady(ByteSpan(p + 3 * plane + 2 * kRangeGateTurnCells, kRangeGateTurnCells)));
      info.range_static_cells = gate->static_cells();
    }
  }
  if (info_out) *info_out = info;
  return Status::ok();
}

}  // namespace lxg
