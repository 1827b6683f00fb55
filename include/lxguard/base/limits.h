// Compile-time capacities. Every static buffer in the core is sized from here, so the
// firmware's memory use is fixed at link time and printed by `make firmware`.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lxg {

// VLP-16 data packet geometry (REFERENCE.md section 1).
inline constexpr std::size_t kVlp16PacketBytes = 1206;
inline constexpr std::size_t kVlp16PositionBytes = 512;
inline constexpr std::size_t kBlocksPerPacket = 12;
inline constexpr std::size_t kChannelsPerBlock = 32;
inline constexpr std::size_t kLasers = 16;
inline constexpr std::size_t kPointsPerPacket = kBlocksPerPacket * kChannelsPerBlock;  // 384

// Largest Ethernet frame we accept (1500 MTU + Ethernet header + one VLAN tag + FCS).
inline constexpr std::size_t kMaxFrameBytes = 1522;

// Capacities that depend on what a node must handle are build-time choices (LXG_MAX_*): the
// firmware's defaults below hold the worst case of the paper's configuration and no more, so that
// the whole node fits in 1 MiB of RAM (ARCHITECTURE.md, Memory); a board that needs more (a larger
// image, dual return over a wide FoV, more calibration sweeps) sets them in its board.mk
// (BOARD_DEFS += -DLXG_MAX_FRAME_POINTS=...). The host build (tools, tests, arm-linux tests) keeps
// the large capacities so that it handles every capture and exploration grid. Exceeding a
// capacity at run time is a reported fault (FaultCode::kOverload with its reason) and settings
// beyond one are refused by validation, naming the field.
#define LXG_STRINGIFY_(x) #x
#define LXG_STRINGIFY(x) LXG_STRINGIFY_(x)

// Points of one frame, as the sweep keeps them (point.h's Point, 12 bytes on the firmware):
// after the crop to the CR (grown by the range gate's guard band while the gate learns), before
// anything else. The frame buffer holds its bytes in one of two forms (pipeline.h, the frame
// area), so that what is kept after the crop is only what is read after it:
//   - without a range gate (golden mode, the paper's chain; learned mode without a gate) only
//     x, y and z are read after the crop: a frame that fills the buffer is packed into XyzPoints
//     (half a Point), kMaxFrameXyzPoints of them. Firmware: the whole field of view of the
//     paper's configuration may fall in the CR (a lorry next to the sensor, snow), so that
//     capacity is the FoV's worst case: 180 deg at 300 rpm in single return is 754 packets/s x
//     0.1 s = 75.4 packets = ~29,000 points; 80 packets (30,720 points) leave one partial packet
//     at each end and 5 % of rotation-speed drift.
//   - behind a range gate only its foreground is read after the crop: a frame that fills the
//     buffer is gated in place (the static points are gone, the foreground kept in order), so
//     any number of static CR points fit and kMaxFramePoints foreground points (15,360 on the
//     firmware: half the FoV's worst case in front of the static scene, which is itself an
//     alarm; more is a counted overload fault, the frame's detections still alarm).
//   - the range gate's calibration reads every point of its crop (the learner's nearest ranges,
//     the band phase's return counts): a frame of it gives the learner its points as they come,
//     before packing, so its phases hold the FoV's worst case too (the gate's first phase packs
//     its CR points to x, y, z; the band phase, behind the new gate, to the foreground).
// Dual return doubles the worst case (a board that runs dual return over 180 deg sets
// LXG_MAX_FRAME_POINTS=30720). Host: a full 360 deg turn at 300 rpm in dual return is 1508
// packets/s x 0.2 s x 384 = ~116k points.
#ifndef LXG_MAX_FRAME_POINTS
#if defined(LXG_FIRMWARE)
#define LXG_MAX_FRAME_POINTS 15360
#else
#define LXG_MAX_FRAME_POINTS 131072
#endif
#endif
inline constexpr std::size_t kMaxFramePoints = LXG_MAX_FRAME_POINTS;
// The same bytes as XyzPoints (point.h: half a Point in every build).
inline constexpr std::size_t kMaxFrameXyzPoints = 2 * kMaxFramePoints;
// Packets of one frame (same worst case, with margin for slow rotation).
inline constexpr std::size_t kMaxFramePackets = 400;

// XZ image. Firmware: the paper's 160 x 160. Host: up to 256 x 256 (exploration grids use
// 150..200). Every image buffer (raster, background, detection scratch, calibration sweeps) is
// sized from these.
#ifndef LXG_MAX_IMAGE_WIDTH
#if defined(LXG_FIRMWARE)
#define LXG_MAX_IMAGE_WIDTH 160
#else
#define LXG_MAX_IMAGE_WIDTH 256
#endif
#endif
#ifndef LXG_MAX_IMAGE_HEIGHT
#if defined(LXG_FIRMWARE)
#define LXG_MAX_IMAGE_HEIGHT 160
#else
#define LXG_MAX_IMAGE_HEIGHT 256
#endif
#endif
inline constexpr std::size_t kMaxImageWidth = LXG_MAX_IMAGE_WIDTH;
inline constexpr std::size_t kMaxImageHeight = LXG_MAX_IMAGE_HEIGHT;
inline constexpr std::size_t kMaxImagePixels = kMaxImageWidth * kMaxImageHeight;
static_assert(kMaxImageWidth >= 1 && kMaxImageWidth <= 256 && kMaxImageHeight >= 1 && kMaxImageHeight <= 256,
              "an image side is 1..256 pixels");

// Sweeps a learned background (calibrate.h) and a range gate (range_gate.h) are calibrated from,
// each phase: each sweep is kept (one smoothed image; one range per gate cell) for the median and
// the leave-one-out self-check. Firmware: the defaults' calibration_frames, 5. Host: 16.
#ifndef LXG_MAX_CALIBRATION_FRAMES
#if defined(LXG_FIRMWARE)
#define LXG_MAX_CALIBRATION_FRAMES 5
#else
#define LXG_MAX_CALIBRATION_FRAMES 16
#endif
#endif
inline constexpr std::size_t kMaxCalibrationFrames = LXG_MAX_CALIBRATION_FRAMES;

// Connected components before the min-area filter, objects after it, tracks alive at once.
inline constexpr std::size_t kMaxComponents = 256;
inline constexpr std::size_t kMaxObjects = 32;
inline constexpr std::size_t kMaxTracks = 32;

// Alert message: objects carried per message. 16 keeps the largest message (1104 bytes) in one
// unfragmented datagram on any path with the IPv6 minimum MTU (see message.h); a node with more
// objects sends the first 16 and sets the "objects truncated" flag.
inline constexpr std::size_t kMaxMessageObjects = 16;

}  // namespace lxg
