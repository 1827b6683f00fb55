#include "lxguard/calib_file.h"

#include <cstring>
#include <initializer_list>

#include "lxguard/byte_io.h"
#include "lxguard/crc32.h"

namespace lxg {
namespace {

constexpr std::uint8_t kFlagLearned = 1;

// Header fields after magic, version, header size and length: the one description of the
// layout (calib_file.h table), for writing (values) and reading (references).
template <typename Io, typename G, typename I>
void header_fields(Io& io, G& g, I& info, std::uint8_t& mode, std::uint8_t& flags) {
  io.u16(g.image.width);
  io.u16(g.image.height);
  io.u8(g.image.point_colour);
  io.u8(mode);
  io.u16(info.sweeps);
  for (auto& v : g.pose.translation_mm) io.i32(v);
  for (auto& v : g.pose.rotation_cdeg) io.i32(v);
  io.u16(g.fov.start_cdeg);
  io.u16(g.fov.end_cdeg);
  for (auto* r : {&g.cr.x, &g.cr.y, &g.cr.z}) {
    io.i32(r->min_mm);
    io.i32(r->max_mm);
  }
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
}

struct Writer {
  ByteWriter w;
  void u8(std::uint8_t v) { w.u8(v); }
  void u16(std::uint16_t v) { w.u16(v); }
  void u32(std::uint32_t v) { w.u32(v); }
  void i32(std::int32_t v) { w.i32(v); }
  void i16(std::int16_t v) { w.u16(static_cast<std::uint16_t>(v)); }
  void reserved16() { w.u16(0); }
};

struct Reader {
  ByteReader r;
  bool reserved_clear = true;
  void u8(std::uint8_t& v) { v = r.u8(); }
  void u16(std::uint16_t& v) { v = r.u16(); }
  void u32(std::uint32_t& v) { v = r.u32(); }
  void i32(std::int32_t& v) { v = r.i32(); }
  void i16(std::int16_t& v) { v = static_cast<std::int16_t>(r.u16()); }
  void reserved16() {
    const bool zero = r.u16() == 0;  // read first: a short-circuit would shift later fields
    reserved_clear = reserved_clear && zero;
  }
};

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

Result<std::size_t> encode_calibration_file(const Background& bg, const CalibrationFileInfo& info,
                                            MutableByteSpan out) {
  const CalibrationGeometry& g = info.geometry;
  if (!bg.valid() || bg.width != g.image.width || bg.height != g.image.height)
    return Status(StatusCode::kInvalidArgument, "calibration file: background not set or not the image size");
  const std::size_t plane = static_cast<std::size_t>(bg.width) * bg.height;
  const std::size_t total = calibration_file_bytes(bg.width, bg.height);
  if (out.size() < total) return Status(StatusCode::kResourceExhausted, "calibration file: output buffer too small");
  Writer io{ByteWriter(out)};
  io.w.bytes(kCalibrationFileMagic, sizeof kCalibrationFileMagic);
  io.w.u16(kCalibrationFileVersion);
  io.w.u16(static_cast<std::uint16_t>(kCalibrationHeaderBytes));
  io.w.u32(static_cast<std::uint32_t>(total));
  std::uint8_t mode = static_cast<std::uint8_t>(info.mode);
  std::uint8_t flags = bg.learned ? kFlagLearned : 0;
  header_fields(io, g, info, mode, flags);
  if (!io.w.ok() || io.w.size() != kCalibrationHeaderBytes)
    return Status(StatusCode::kInternal, "calibration file: layout mismatch");
  io.w.bytes(bg.smoothed, plane);
  io.w.bytes(bg.tolerance_up, plane);
  io.w.bytes(bg.tolerance_down, plane);
  io.w.u32(crc32(ByteSpan(out.data(), total - 4)));
  if (!io.w.ok()) return Status(StatusCode::kInternal, "calibration file: layout mismatch");
  return total;
}

Status decode_calibration_file(ByteSpan file, const CalibrationGeometry& expected, Background* bg,
                               CalibrationFileInfo* info_out) {
  if (bg == nullptr) return Status(StatusCode::kInvalidArgument, "calibration file: no output");
  if (file.size() < kCalibrationHeaderBytes + 4) return malformed("calibration file: truncated header");
  if (!is_calibration_file(file)) return malformed("calibration file: bad magic (not an lxguard calibration)");
  if (load_le16(file.data() + 4) != kCalibrationFileVersion)
    return Status(StatusCode::kUnsupported, "calibration file: unsupported version");
  if (load_le16(file.data() + 6) != kCalibrationHeaderBytes)
    return malformed("calibration file: wrong header size for version 1");
  const std::uint32_t length = load_le32(file.data() + 8);
  if (length != file.size()) return malformed("calibration file: length field disagrees with the file size");
  if (crc32(file.first(file.size() - 4)) != load_le32(file.data() + file.size() - 4))
    return Status(StatusCode::kDataLoss, "calibration file: bad CRC (corrupted)");

  CalibrationFileInfo info;
  std::uint8_t mode = 0, flags = 0;
  Reader io{ByteReader(file.subspan(12, kCalibrationHeaderBytes - 12))};
  header_fields(io, info.geometry, info, mode, flags);
  if (!io.r.ok() || io.r.remaining() != 0) return Status(StatusCode::kInternal, "calibration file: layout mismatch");
  if (!io.reserved_clear || (flags & ~kFlagLearned) != 0)
    return malformed("calibration file: reserved bytes not zero");
  const CalibrationGeometry& g = info.geometry;
  if (g.image.width == 0 || g.image.width > kMaxImageWidth || g.image.height == 0 ||
      g.image.height > kMaxImageHeight)
    return malformed("calibration file: image size outside 1..256 x 1..256");
  if (length != calibration_file_bytes(g.image.width, g.image.height))
    return malformed("calibration file: length does not match the image size");
  if (mode > static_cast<std::uint8_t>(BackgroundMode::kLearned)) return malformed("calibration file: unknown mode");
  info.mode = static_cast<BackgroundMode>(mode);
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
    return malformed("calibration file: learned flag disagrees with the tolerances");
  }
  if (info_out) *info_out = info;
  return Status::ok();
}

}  // namespace lxg
