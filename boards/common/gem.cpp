#include "boards/common/gem.h"

#include <cstring>

#include "boards/common/dma_barrier.h"

#include "lxguard/base/limits.h"

namespace lxg::gem {
namespace {

constexpr std::size_t kEthHeaderBytes = 14;
// NSR polls before an MDIO operation counts as hung: a clause 22 frame is 64 MDC cycles
// (25.6 us at 2.5 MHz) and one poll is at least a bus cycle, so this is well over a millisecond.
constexpr std::uint32_t kMdioPolls = 200000;
constexpr std::uint32_t kMdcMaxHz = 2500000;  // IEEE 802.3 22.2.2.13
constexpr std::uint32_t kMdcDividers[8] = {8, 16, 32, 48, 64, 96, 128, 224};

using lxg::fw::dma_barrier;  // boards/common/dma_barrier.h

// The MAC sees 32-bit bus addresses; on the boards memory is identity-mapped (mmu.cpp). On a
// 64-bit host the fake MAC finds buffers by index, so the truncation is harmless there.
std::uint32_t bus_address(const void* p) {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace

std::uint32_t mdc_divider_field(std::uint32_t bus_clock_hz) {
  for (std::uint32_t i = 0; i < 8; ++i)
    if (bus_clock_hz / kMdcDividers[i] + (bus_clock_hz % kMdcDividers[i] != 0) <= kMdcMaxHz) return i;
  return 7;
}

void GemDriver::write(std::uint32_t offset, std::uint32_t value) {
  p_.regs[offset / 4] = value;
  if (p_.on_write != nullptr) p_.on_write(p_.on_write_context, offset, value);
}

bool GemDriver::mdio_read(std::uint32_t phy_reg, std::uint16_t* value) {
  const auto idle = [this] {
    for (std::uint32_t n = 0; n < kMdioPolls; ++n)
      if (read(kNsr) & kNsrMdioIdle) return true;
    return false;
  };
  if (!idle()) return false;
  write(kMan, kManClause22 | kManRead | (static_cast<std::uint32_t>(p_.phy_address & 0x1Fu) << kManPhyShift) |
                  ((phy_reg & 0x1Fu) << kManRegShift) | kManCode);
  if (!idle()) return false;
  *value = static_cast<std::uint16_t>(read(kMan) & 0xFFFFu);
  return true;
}

Status GemDriver::init(const GemParams& params, const hal::EthConfig& config) {
  if (initialised_) return Status(StatusCode::kFailedPrecondition, "eth: already initialised");
  bool all_zero = true;
  for (std::uint8_t b : config.mac) all_zero = all_zero && b == 0;
  if ((config.mac[0] & 1u) != 0 || all_zero)
    return Status(StatusCode::kInvalidArgument, "eth: node MAC must be a non-zero unicast address");
  if (params.regs == nullptr || params.ring == nullptr || params.buffers == nullptr || params.ring_size < 2)
    return Status(StatusCode::kInvalidArgument, "eth: GEM needs registers, a ring of 2+ descriptors and buffers");
  if (params.buffer_bytes < 64 || params.buffer_bytes > 255u * 64u || params.buffer_bytes % 64 != 0)
    return Status(StatusCode::kInvalidArgument, "eth: GEM buffer size must be a multiple of 64, 64..16320");
  if ((reinterpret_cast<std::uintptr_t>(params.ring) & 7u) != 0 || (reinterpret_cast<std::uintptr_t>(params.buffers) & 3u) != 0)
    return Status(StatusCode::kInvalidArgument, "eth: GEM ring must be 8-byte and buffers 4-byte aligned");
  p_ = params;

  // Quiet the MAC while it is configured: RX and TX off, interrupts masked (the driver polls),
  // stale status cleared, statistics zeroed.
  write(kNcr, 0);
  write(kIdr, kAllInterrupts);
  (void)read(kIsr);
  write(kRsr, kRsrAll);
  // 100 Mbit/s full duplex: the VLP-16's port is 100BASE-TX (its manual), so no link-speed
  // follow-up is needed on this receive-only node. FCS stripped (hal/eth.h); frames up to 1536
  // bytes accepted so that a VLAN-tagged 1522-byte frame is not lost in the MAC.
  std::uint32_t ncfgr = (mdc_divider_field(p_.bus_clock_hz) << kNcfgrMdcShift) |
                        ((p_.data_bus_width & 3u) << kNcfgrDbwShift) | kNcfgrStripFcs | kNcfgrRx1536 |
                        kNcfgrSpeed100 | kNcfgrFullDuplex;
  if (config.promiscuous) ncfgr |= kNcfgrCopyAll;
  write(kNcfgr, ncfgr);
  if (p_.write_usrio) write(kUsrio, p_.usrio);
  write(kNcr, kNcrMpe | kNcrClrStat);

  const std::uint32_t mid = read(kMid);
  if (mid == 0 || mid == 0xFFFFFFFFu)
    return Status(StatusCode::kUnavailable, "eth: GEM module id reads 0: MAC clock off or still in reset");
  std::uint16_t id1 = 0;
  if (!mdio_read(kPhyId1, &id1)) return Status(StatusCode::kUnavailable, "eth: MDIO never went idle");
  if (id1 == 0xFFFFu || id1 == 0) return Status(StatusCode::kUnavailable, "eth: no PHY answered on MDIO");

  // Every descriptor owned by the MAC (used = 0), the last one wrapping (UG585 16.3.2).
  volatile RxDescriptor* ring = p_.ring;
  for (std::size_t i = 0; i < p_.ring_size; ++i) {
    ring[i].status = 0;
    ring[i].addr = (bus_address(p_.buffers + i * p_.buffer_bytes) & kRxAddrMask) | (i + 1 == p_.ring_size ? kRxWrap : 0u);
  }
  dma_barrier();
  // QEMU's DMACR resets to 128-byte buffers (BOARDS.md): always program the size.
  write(kDmacr, (read(kDmacr) & ~kDmacrRxBufMask) | ((p_.buffer_bytes / 64u) << kDmacrRxBufShift));
  write(kHrb, 0);
  write(kHrt, 0);
  // Specific address 1, little-endian byte order; SA1T last, as writing it enables the match.
  write(kSa1b, static_cast<std::uint32_t>(config.mac[0]) | static_cast<std::uint32_t>(config.mac[1]) << 8 |
                   static_cast<std::uint32_t>(config.mac[2]) << 16 | static_cast<std::uint32_t>(config.mac[3]) << 24);
  write(kSa1t, static_cast<std::uint32_t>(config.mac[4]) | static_cast<std::uint32_t>(config.mac[5]) << 8);
  // RXQBASE before RX enable: the MAC latches its queue pointer from it (BOARDS.md, QEMU).
  write(kRxqbase, bus_address(p_.ring));

  // Counters start from here: a baseline for MACs whose statistics keep running.
  for (std::uint32_t& v : last_) v = 0;
  hw_overrun_ = hw_oversize_ = hw_runt_ = 0;
  collect_hw_stats();
  hw_overrun_ = hw_oversize_ = hw_runt_ = 0;
  sw_ = hal::EthStats{};
  ring_full_events_ = 0;
  head_ = 0;

  dma_barrier();
  write(kNcr, kNcrMpe | kNcrRe);
  initialised_ = true;
  return Status::ok();
}

void GemDriver::release(std::size_t first, std::size_t count) {
  volatile RxDescriptor* ring = p_.ring;
  std::size_t i = first;
  for (std::size_t n = 0; n < count; ++n, i = next(i)) {
    ring[i].status = 0;
    // The address is rewritten from the driver's own layout, never trusted from the ring.
    ring[i].addr = (bus_address(p_.buffers + i * p_.buffer_bytes) & kRxAddrMask) | (i + 1 == p_.ring_size ? kRxWrap : 0u);
  }
  dma_barrier();
  // A MAC that met a used descriptor (ring full) stalls; QEMU looks at the ring again only when
  // NCR is written (BOARDS.md), the silicon on the next frame. Either way: clear, rewrite NCR.
  if (read(kRsr) & kRsrBufferNotAvailable) {
    ++ring_full_events_;
    write(kRsr, kRsrBufferNotAvailable);
    write(kNcr, kNcrMpe | kNcrRe);
  }
}

Status GemDriver::receive(MutableByteSpan buf, std::size_t* len) {
  if (len == nullptr) return Status(StatusCode::kInvalidArgument, "eth: len is null");
  *len = 0;
  if (!initialised_) return Status(StatusCode::kFailedPrecondition, "eth: not initialised");
  volatile RxDescriptor* ring = p_.ring;
  // Each pass either returns or hands at least one descriptor back, so ring_size + 1 passes
  // bound the work of one call even on a ring full of fragments.
  for (std::size_t pass = 0; pass <= p_.ring_size; ++pass) {
    const std::size_t first = head_;
    if ((ring[first].addr & kRxUsed) == 0) return Status(StatusCode::kUnavailable, "eth: no frame waiting");
    dma_barrier();  // the status word and the data were written before the used bit
    std::uint32_t status = ring[first].status;
    if ((status & kRxSof) == 0) {  // the tail of a frame whose start was lost
      release(first, 1);
      head_ = next(first);
      ++sw_.rx_overrun;
      continue;
    }
    // Find the frame's last buffer: SOF .. EOF over used descriptors.
    std::size_t last = first, count = 1;
    bool complete = (status & kRxEof) != 0, restarted = false;
    while (!complete && count < p_.ring_size) {
      const std::size_t j = next(last);
      if ((ring[j].addr & kRxUsed) == 0) break;  // still arriving
      dma_barrier();
      const std::uint32_t s = ring[j].status;
      if (s & kRxSof) {  // a new frame began: the one before lost its end
        restarted = true;
        break;
      }
      last = j;
      ++count;
      status = s;
      complete = (s & kRxEof) != 0;
    }
    if (restarted || (!complete && count == p_.ring_size)) {
      release(first, count);
      head_ = next(last);
      ++sw_.rx_overrun;
      continue;
    }
    if (!complete) return Status(StatusCode::kUnavailable, "eth: frame still arriving");

    const std::size_t frame_bytes = status & p_.rx_length_mask;
    const std::size_t capacity = count * p_.buffer_bytes;
    const auto drop = [&](std::uint32_t* counter) {
      release(first, count);
      head_ = next(last);
      ++*counter;
    };
    if (frame_bytes < kEthHeaderBytes) {
      drop(&sw_.rx_runt);
      continue;
    }
    if (frame_bytes > kMaxFrameBytes) {
      drop(&sw_.rx_oversize);
      continue;
    }
    if (frame_bytes > capacity || frame_bytes + p_.buffer_bytes <= capacity) {
      drop(&sw_.rx_overrun);  // length and buffer count disagree: a corrupted descriptor
      continue;
    }
    if (frame_bytes > buf.size()) {
      drop(&sw_.rx_truncated);
      *len = frame_bytes;
      return Status(StatusCode::kResourceExhausted, "eth: frame longer than the receive buffer, dropped");
    }
    std::size_t copied = 0, i = first;
    for (std::size_t n = 0; n < count; ++n, i = next(i)) {
      const std::size_t part = frame_bytes - copied < p_.buffer_bytes ? frame_bytes - copied : p_.buffer_bytes;
      const std::uint8_t* src = p_.buffers + i * p_.buffer_bytes;
      if (p_.invalidate != nullptr) p_.invalidate(src, part);
      std::memcpy(buf.data() + copied, src, part);
      copied += part;
    }
    release(first, count);
    head_ = next(last);
    ++sw_.rx_frames;
    *len = frame_bytes;
    return Status::ok();
  }
  return Status(StatusCode::kUnavailable, "eth: no frame waiting");
}

bool GemDriver::link_up() {
  if (!initialised_) return false;
  std::uint16_t bmsr = 0;
  // The first read returns (and clears) a latched link loss; the second the state now.
  if (!mdio_read(kPhyBmsr, &bmsr) || !mdio_read(kPhyBmsr, &bmsr)) return false;
  // An MDIO bus with nothing on it reads all ones (pull-up): that is no PHY, not a link.
  return bmsr != 0xFFFFu && (bmsr & kBmsrLinkUp) != 0;
}

std::uint32_t GemDriver::hw_counter(std::uint32_t offset, std::uint32_t* last) {
  const std::uint32_t v = read(offset);
  if (p_.stats_clear_on_read) return v;
  const std::uint32_t delta = v - *last;  // modulo 2^32: a counter that wraps still adds up
  *last = v;
  return delta;
}

void GemDriver::collect_hw_stats() {
  hw_overrun_ += hw_counter(kStatResourceErrors, &last_[0]);
  hw_overrun_ += hw_counter(kStatOverrun, &last_[1]);
  hw_oversize_ += hw_counter(kStatOversize, &last_[2]);
  hw_oversize_ += hw_counter(kStatJabber, &last_[3]);
  hw_runt_ += hw_counter(kStatUndersize, &last_[4]);
}

hal::EthStats GemDriver::stats() {
  if (!initialised_) return hal::EthStats{};
  collect_hw_stats();
  hal::EthStats s = sw_;
  s.rx_overrun += hw_overrun_;
  s.rx_oversize += hw_oversize_;
  s.rx_runt += hw_runt_;
  return s;
}

}  // namespace lxg::gem
