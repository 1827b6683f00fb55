// A synthetic VLP-16 stream as Ethernet frames, for the firmware's power-on self-test
// (boards/common/pipeline_check.h), the zynq-qemu board's stand-in for a NIC until the GEM
// driver lands, and the node application's host tests. Test equipment, not a simulator: the
// scene is fixed and exact (lxguard sim is the simulator).
//
// The scene: fence posts at 12 m every 20 degrees across +-70 deg of the default field of view
// (lasers -7, -5 and -3 deg), and, when asked, a person-sized target at 6 m from -5 to -0.5 deg
// (every laser at or below -1 deg: 1.75 m tall from the road). Stream: 600 rpm-like, 40 cdeg
// per block (two 16-laser sequences 20 cdeg apart), single return, 75 packets per rotation,
// packets kSyntheticPacketNs apart in lidar time, starting at start_cdeg (default 260 deg,
// outside the default FoV [270, 90) so that the first FoV frame is whole). Frames: Ethernet II
// broadcast from 60:76:88:00:00:01, IPv4 192.168.1.201 -> 255.255.255.255 (checksummed), UDP
// 2368 -> 2368 without checksum: what a VLP-16 sends.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/limits.h"
#include "lxguard/base/span.h"

namespace lxg {

inline constexpr std::size_t kSyntheticHeaderBytes = 14 + 20 + 8;
inline constexpr std::size_t kSyntheticFrameBytes = kSyntheticHeaderBytes + kVlp16PacketBytes;
inline constexpr std::uint32_t kSyntheticPacketNs = 1327104;  // 24 firing sequences of 55.296 us
inline constexpr std::uint32_t kSyntheticBlockCdeg = 40;
inline constexpr std::uint32_t kSyntheticPacketsPerTurn = 36000 / (kSyntheticBlockCdeg * kBlocksPerPacket);
inline constexpr std::uint32_t kSyntheticPostRangeMm = 12000;
inline constexpr std::uint32_t kSyntheticTargetRangeMm = 6000;
// Returns nearer than this are the target's (the posts are at 12 m).
inline constexpr std::uint32_t kSyntheticTargetMaxRangeMm = 9000;

class SyntheticLidar {
 public:
  // aim_cdeg turns the sensor on its mount (a knocked sensor): the scene appears that much
  // further along the rotation.
  explicit SyntheticLidar(std::uint32_t start_t_us = 1000000000u, std::uint32_t start_cdeg = 26000,
                          std::uint32_t aim_cdeg = 0);

  // Writes packet `p` of the stream (its azimuth and lidar time follow from p) as a whole
  // Ethernet frame into `frame` (at least kSyntheticFrameBytes), the target in the scene or
  // not. Returns the number of target returns the packet holds.
  std::uint32_t write_frame(std::uint32_t p, bool target, MutableByteSpan frame) const;

  // Lidar time of packet p (microseconds past the hour).
  std::uint32_t packet_t_us(std::uint32_t p) const;

 private:
  std::uint32_t start_t_us_;
  std::uint32_t start_cdeg_;
  std::uint32_t aim_cdeg_;
  std::uint16_t post_[kLasers] = {};    // 2 mm units for the post range, 0: no post return
  std::uint16_t target_[kLasers] = {};  // likewise for the target
};

}  // namespace lxg
