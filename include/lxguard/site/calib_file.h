// The calibration file: a background model (detect.h's Background: reference and tolerances) as
// `lxguard calibrate --out` writes it and `lxguard run --background` (or the node, from its
// storage) reads it. Portable code: the firmware reads the same bytes.
//
// A model is only meaningful for the image it was made on: the same pose, FoV, CR and image
// size and point colour. The file carries those fields and the reader refuses a file made for
// other ones, naming the field ("calibration file: made for another cr_mm.x"). Detection
// settings (threshold, dilations, area) are not part of it: the tolerances are added to the
// threshold in use (detect.h).
//
// Version 3 (version 2 is the same without the unsteady table at the end and is still read, its
// gate with every cell steady; version 1 had no range gate: header 92 bytes; refused as an
// unsupported version, so recalibrate), little-endian, 104 + 3 x W x H + 3 x G bytes, G the
// range gate's cells (0 or 16 x 1800, range_gate.h):
//
// | offset | size  | field                                                              |
// |--------|-------|--------------------------------------------------------------------|
// | 0      | 4     | magic "LXGB" (4C 58 47 42)                                         |
// | 4      | 2     | version = 3                                                        |
// | 6      | 2     | header bytes = 100 (offset of the reference plane)                 |
// | 8      | 4     | total length in bytes = 104 + 3 x W x H + 3 x G                    |
// | 12     | 2     | image.width W                                                      |
// | 14     | 2     | image.height H                                                     |
// | 16     | 1     | image.point_colour                                                 |
// | 17     | 1     | background mode (0 golden, 1 learned)                              |
// | 18     | 2     | sweeps the model was learned from                                  |
// | 20     | 12    | pose.translation_mm x, y, z (i32)                                  |
// | 32     | 12    | pose.rotation_cdeg x, y, z (i32)                                   |
// | 44     | 2     | fov start_cdeg                                                     |
// | 46     | 2     | fov end_cdeg                                                       |
// | 48     | 24    | cr x min, x max, y min, y max, z min, z max (i32, mm)              |
// | 72     | 1     | tolerance_px x                                                     |
// | 73     | 1     | tolerance_px z                                                     |
// | 74     | 2     | spread_gain_pct                                                    |
// | 76     | 1     | detect.threshold the self-checks ran at                            |
// | 77     | 1     | flags: bit 0 = some tolerance is nonzero; other bits 0             |
// | 78     | 2     | reserved, 0                                                        |
// | 80     | 4     | frame number of the first calibration sweep                        |
// | 84     | 4     | lidar time of the first calibration sweep (us past the hour)       |
// | 88     | 2     | leave-one-out margin: worst excess over the band (i16; -32768 none)|
// | 90     | 2     | reserved, 0                                                        |
// | 92     | 2     | range gate cells G: 0 (none) or 28800 (16 lasers x 1800 bins)      |
// | 94     | 2     | range gate margin_mm (the cut it decides and was learned with)     |
// | 96     | 1     | range gate min_sweeps it was learned with                          |
// | 97     | 1     | reserved, 0                                                        |
// | 98     | 2     | sweeps the range gate was learned from                             |
// | 100    | W x H | reference (smoothed background), row by row                        |
// | ...    | W x H | tolerance_up                                                       |
// | ...    | W x H | tolerance_down                                                     |
// | ...    | 2 x G | range gate: static range per cell (u16, 2 mm units, 0 = none),     |
// |        |       | laser-major: cell = laser x 1800 + azimuth_cdeg / 20               |
// | ...    | G     | range gate: unsteady table per cell (u8, range_gate.h step 5)      |
// | end-4  | 4     | CRC-32 (crc32.h) of every byte before it                           |
//
// The gate belongs to the model: the band behind it was learned on points it had gated, so a
// file's gate is used with its own margin whatever the running config says.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/site/calibrate.h"
#include "lxguard/site/config.h"
#include "lxguard/image/detect.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg {

inline constexpr std::uint8_t kCalibrationFileMagic[4] = {'L', 'X', 'G', 'B'};
inline constexpr std::uint16_t kCalibrationFileVersion = 3;
inline constexpr std::size_t kCalibrationHeaderBytes = 100;

// What the model is bound to (a model is refused for any other).
struct CalibrationGeometry {
  PoseConfig pose;
  FovConfig fov;
  CrConfig cr;
  ImageConfig image;
  bool operator==(const CalibrationGeometry&) const = default;
};
CalibrationGeometry calibration_geometry(const Config& c);

struct CalibrationFileInfo {
  CalibrationGeometry geometry;
  BackgroundMode mode = BackgroundMode::kGolden;
  std::uint16_t sweeps = 1;
  std::uint8_t tolerance_x_px = 0;
  std::uint8_t tolerance_z_px = 0;
  std::uint16_t spread_gain_pct = 0;
  std::uint8_t threshold = 9;
  bool learned = false;
  std::uint32_t first_frame = 0;
  std::uint32_t first_t_us = 0;
  std::int16_t worst_excess = INT16_MIN;
  // The range gate (encode: taken from the gate given; decode: what the file holds).
  bool range_gate = false;
  std::uint16_t range_margin_mm = 0;
  std::uint8_t range_min_sweeps = 0;
  std::uint16_t range_gate_sweeps = 0;
  std::uint32_t range_static_cells = 0;  // decode only
};

constexpr std::size_t calibration_file_bytes(std::uint16_t width, std::uint16_t height, bool range_gate = false,
                                             std::uint16_t version = kCalibrationFileVersion) {
  const std::size_t gate_bytes = version >= 3 ? 3u * kRangeGateTurnCells : 2u * kRangeGateTurnCells;  // the whole turn
  return kCalibrationHeaderBytes + 3u * width * height + (range_gate ? gate_bytes : 0u) + 4u;
}

// True when the bytes start with the calibration file's magic (to tell it from a PGM).
bool is_calibration_file(ByteSpan head);

// Writes bg with info (info.learned is taken from bg), and the range gate when `gate` is valid
// (its margin replaces info.range_margin_mm; info.range_min_sweeps and range_gate_sweeps are
// written as given). kInvalidArgument when bg is not set or its size differs from
// info.geometry.image; kResourceExhausted when `out` is too small.
Result<std::size_t> encode_calibration_file(const Background& bg, const CalibrationFileInfo& info,
                                            MutableByteSpan out, const RangeGate* gate = nullptr);

// Parses and checks a file: size, magic, version, lengths, CRC, reserved bytes, then that it was
// made for `expected` (the reason names the first field that differs). On success *bg holds the
// model (band stale), *gate (may be null when the file has none) the range gate or none
// (cleared), and *info (may be null) what the header says.
Status decode_calibration_file(ByteSpan file, const CalibrationGeometry& expected, Background* bg,
                               CalibrationFileInfo* info, RangeGate* gate = nullptr);

}  // namespace lxg
