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

// Points of one frame kept after the CR crop. A full 360 deg rotation at 300 rpm in dual
// return mode is 1508 packets/s x 0.2 s x 384 = ~116k points; the CR holds a fraction.
inline constexpr std::size_t kMaxFramePoints = 131072;
// Packets of one frame (same worst case, with margin for slow rotation).
inline constexpr std::size_t kMaxFramePackets = 400;

// XZ image (paper: 160 x 160; exploration 150..200; we allow up to 256 x 256).
inline constexpr std::size_t kMaxImageWidth = 256;
inline constexpr std::size_t kMaxImageHeight = 256;
inline constexpr std::size_t kMaxImagePixels = kMaxImageWidth * kMaxImageHeight;

// Sweeps a learned background is calibrated from (calibrate.h): each is kept smoothed, one image
// each (64 KB at the largest image), for the median and the leave-one-out self-check.
inline constexpr std::size_t kMaxCalibrationFrames = 16;

// Connected components before the min-area filter, objects after it, tracks alive at once.
inline constexpr std::size_t kMaxComponents = 256;
inline constexpr std::size_t kMaxObjects = 32;
inline constexpr std::size_t kMaxTracks = 32;

// Alert message: objects carried per message. 16 keeps the largest message (1096 bytes) in one
// unfragmented datagram on any path with the IPv6 minimum MTU (see message.h); a node with more
// objects sends the first 16 and sets the "objects truncated" flag.
inline constexpr std::size_t kMaxMessageObjects = 16;

}  // namespace lxg
