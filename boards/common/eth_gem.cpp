// hal/eth.h on the boards: one GemDriver (gem.h) over the board's GEM (board_gem_params), with
// the receive ring and buffers in the DMA window.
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
#include "hal/eth.h"

namespace {

// 256 x 1536 bytes: a buffer per frame (a 1248-byte VLP-16 packet, or a 1522-byte VLAN frame)
// and 170 ms of the VLP-16's dual-return rate (1508 packets/s) if the main loop is late.
constexpr std::size_t kRingSize = 256;
constexpr std::uint32_t kBufferBytes = 1536;

lxg::gem::RxDescriptor g_ring[kRingSize] LXG_DMA_BUFFER;
std::uint8_t g_buffers[kRingSize * kBufferBytes] LXG_DMA_BUFFER;
lxg::gem::GemDriver g_gem;

}  // namespace

std::uint32_t lxg::fw::eth_ring_full_events() { return g_gem.ring_full_events(); }

namespace hal {

Status eth_init(const EthConfig& config) {
  if (g_gem.initialised()) return Status(StatusCode::kFailedPrecondition, "eth: already initialised");
  lxg::gem::GemParams p = lxg::fw::board_gem_params();
  p.ring = g_ring;
  p.ring_size = kRingSize;
  p.buffers = g_buffers;
  p.buffer_bytes = kBufferBytes;
  return g_gem.init(p, config);
}

Status eth_receive(MutableByteSpan buf, std::size_t* len) { return g_gem.receive(buf, len); }

bool eth_link_up() { return g_gem.link_up(); }

EthStats eth_stats() { return g_gem.stats(); }

}  // namespace hal
