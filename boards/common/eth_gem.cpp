// The boards' Ethernet: one GemDriver (gem.h) over the board's GEM (board_gem_params), with the
// receive ring and buffers in the DMA window. hal/eth.h is each board's (sama5d3: these alone;
// zynq-qemu: these, or its emulated crossing's synthetic lidar, by the command line).
//
// Why the DMA window (Normal non-cacheable, mmu.cpp) and not cache maintenance: descriptors are
// 8 bytes, four to a 32-byte L1 line; the CPU returns one while the MAC writes its neighbour, so
// cleaning or invalidating that line would lose one side's write. Uncached descriptors have no
// such line. The buffers are uncached too: one 1248-byte copy per packet is cheap next to the
// pipeline, and an invalidate per buffer would buy little (gem.h's invalidate hook remains for a
// board that must place them in cacheable memory).
#include <cstdint>

#include "boards/common/gem.h"
#include "boards/common/mmu.h"
#include "boards/common/eth_gem.h"

namespace {

// Buffers of 1280 bytes: a VLP-16 packet (1248 bytes on the wire without FCS) fills one, a
// larger frame (1522 bytes with a VLAN tag) spans two. SAMA5D3: 64 of them, 85 ms of the
// VLP-16's single-return rate (754 packets/s) and 42 ms of dual return (1508/s) that the main
// loop may be away: its worst step is the pipeline's sweep (README, "Ethernet": at most 5.7
// million instructions under -icount, about 16 ms at 528 MHz). zynq-qemu: 256, because the
// emulated CPU shares the host's cores with the replay and everything else and can stall far
// longer than the real board (the qemu-eth suite tests the driver, not the emulator's speed);
// its RAM is no memory target. A full ring is counted (ring_full_events), never silent.
#if defined(LXG_BOARD_ZYNQ_QEMU)
constexpr std::size_t kRingSize = 256;
#else
constexpr std::size_t kRingSize = 64;
#endif
constexpr std::uint32_t kBufferBytes = 1280;

lxg::gem::RxDescriptor g_ring[kRingSize] LXG_DMA_BUFFER;
std::uint8_t g_buffers[kRingSize * kBufferBytes] LXG_DMA_BUFFER;
lxg::gem::GemDriver g_gem;

}  // namespace

std::uint32_t lxg::fw::eth_ring_full_events() { return g_gem.ring_full_events(); }

namespace lxg::fw {

hal::Status gem_eth_init(const hal::EthConfig& config) {
  if (g_gem.initialised()) return hal::Status(hal::StatusCode::kFailedPrecondition, "eth: already initialised");
  lxg::gem::GemParams p = lxg::fw::board_gem_params();
  p.ring = g_ring;
  p.ring_size = kRingSize;
  p.buffers = g_buffers;
  p.buffer_bytes = kBufferBytes;
  return g_gem.init(p, config);
}

hal::Status gem_eth_receive(hal::MutableByteSpan buf, std::size_t* len) { return g_gem.receive(buf, len); }

bool gem_eth_link_up() { return g_gem.link_up(); }

hal::EthStats gem_eth_stats() { return g_gem.stats(); }

}  // namespace lxg::fw
