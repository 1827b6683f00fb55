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
// Version 1, little-endian, 96 + 3 x W x H bytes:
//
// | offset | size  | field                                                              |
// |--------|-------|--------------------------------------------------------------------|
// | 0      | 4     | magic "LXGB" (4C 58 47 42)                                         |
// | 4      | 2     | version = 1                                                        |
// | 6      | 2     | header bytes = 92 (offset of the reference plane)                  |
// | 8      | 4     | total length in bytes = 96 + 3 x W x H                             |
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
// | 92     | W x H | reference (smoothed background), row by row                        |
// | ...    | W x H | tolerance_up                                                       |
// | ...    | W x H | tolerance_down                                                     |
// | end-4  | 4     | CRC-32 (crc32.h) of every byte before it                           |
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/calibrate.h"
#include "lxguard/config.h"
#include "lxguard/detect.h"
#include "lxguard/span.h"
#include "lxguard/status.h"

namespace lxg {

inline constexpr std::uint8_t kCalibrationFileMagic[4] = {'L', 'X', 'G', 'B'};
inline constexpr std::uint16_t kCalibrationFileVersion = 1;
inline constexpr std::size_t kCalibrationHeaderBytes = 92;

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
};

constexpr std::size_t calibration_file_bytes(std::uint16_t width, std::uint16_t height) {
  return kCalibrationHeaderBytes + 3u * width * height + 4u;
}

// True when the bytes start with the calibration file's magic (to tell it from a PGM).
bool is_calibration_file(ByteSpan head);

// Writes bg with info (info.learned is taken from bg). kInvalidArgument when bg is not set or
// its size differs from info.geometry.image; kResourceExhausted when `out` is too small.
Result<std::size_t> encode_calibration_file(const Background& bg, const CalibrationFileInfo& info,
                                            MutableByteSpan out);

// Parses and checks a file: size, magic, version, lengths, CRC, reserved bytes, then that it was
// made for `expected` (the reason names the first field that differs). On success *bg holds the
// model (band stale) and *info (may be null) what the header says.
Status decode_calibration_file(ByteSpan file, const CalibrationGeometry& expected, Background* bg,
                               CalibrationFileInfo* info);

}  // namespace lxg
