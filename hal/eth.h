// Ethernet receive path from the lidar: the node's wired port (SAMA5D3 GMAC, Zynq GEM0 under
// QEMU, a frame queue in the host simulation).
//
// The node only listens on this port: the VLP-16 streams UDP data and position packets to it
// (to the broadcast address by default) and needs no replies, so the interface is receive-only.
// Frames are copied out of the driver's ring into a caller buffer: at ~754 data packets/s of
// 1248 bytes the copy costs well under 1% of the CPU, and the pipeline then owns the bytes.
//
// Threading: none of these functions is ISR-safe; call them from the main loop only. The
// drivers poll their DMA ring; no callback ever runs behind the caller's back.
#pragma once

#include "hal/types.h"

namespace hal {

struct EthConfig {
  // The node's own MAC address: unicast frames to it are accepted, as is broadcast.
  std::uint8_t mac[6] = {0x02, 0x00, 0x00, 0x00, 0x00, 0x01};
  // Accept every frame whatever its destination (debugging, or a lidar configured to a
  // multicast group). The MAC's filter does this in hardware; nothing is counted as dropped.
  bool promiscuous = false;
};

// Counters since eth_init. They only increase; a pipeline reports their deltas as faults
// ("eth: 12 frames lost to ring overrun") instead of losing packets silently.
struct EthStats {
  std::uint32_t rx_frames = 0;     // frames handed to the caller by eth_receive
  std::uint32_t rx_overrun = 0;    // frames lost because the receive ring was full
  std::uint32_t rx_oversize = 0;   // frames longer than lxg::kMaxFrameBytes, dropped by the MAC
  std::uint32_t rx_runt = 0;       // frames shorter than an Ethernet header, dropped
  std::uint32_t rx_truncated = 0;  // frames dropped because the caller's buffer was too small
};

// Brings the MAC up with its receive ring, address filter and PHY link.
// Returns:
//   kOk                  ready; frames arriving from now on are queued
//   kInvalidArgument     config.mac is multicast (bit 0 of byte 0 set) or all zero
//   kFailedPrecondition  already initialised (the ring would be reset under the caller)
//   kUnavailable         no PHY answered on MDIO, or the MAC did not come out of reset
Status eth_init(const EthConfig& config);

// Copies the oldest received frame (destination MAC first, FCS stripped) into `buf` and sets
// *len to its length in bytes. Frames shorter than 60 bytes arrive zero-padded to 60, as on
// the wire: parsers must trust the IPv4/UDP length fields, never the frame length.
// `buf` is borrowed for the call only; the HAL keeps no pointer to it. `len` must not be null.
// Returns:
//   kOk                  one frame copied; *len = its length (14..kMaxFrameBytes)
//   kUnavailable         no frame waiting (poll again later); *len = 0
//   kResourceExhausted   the oldest frame is longer than buf.size(): it is dropped, counted in
//                        rx_truncated, and *len = its true length (so the caller can say so)
//   kFailedPrecondition  eth_init has not succeeded; *len = 0
//   kInvalidArgument     len is null
Status eth_receive(MutableByteSpan buf, std::size_t* len);

// True when the PHY reports link. A cable pulled is a fault the node reports; the frames
// already in the ring can still be read.
bool eth_link_up();

// Snapshot of the counters (all zero before eth_init).
EthStats eth_stats();

}  // namespace hal
