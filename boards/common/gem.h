// The Cadence GEM Ethernet MAC's receive path: one driver for the SAMA5D3's GMAC (0xF0028000)
// and the Zynq's GEM0 (0xE000B000, what QEMU's xilinx-zynq-a9 emulates), which are the same
// IP with the same register map from 0x000 to 0x1B0 (BOARDS.md). The board passes what differs
// as GemParams; boards/common/eth_gem.cpp turns one GemDriver into hal/eth.h.
//
// Seam: every register access goes through GemParams::regs, a base pointer to the register
// block, so the same source runs on the boards (the MMIO address) and in the host unit tests
// (tests/test_gem.cpp: an array plus a fake MAC that writes descriptors like the hardware).
// A register write also calls GemParams::on_write when set: that is how the fake models the
// side effects of a write (an MDIO operation, RX enable). The boards leave it null.
//
// Memory the MAC writes behind the CPU (descriptors and buffers) must be where no cache line
// can go stale: the boards put both in the .dma section (LXG_DMA_BUFFER), which mmu.cpp maps
// Normal non-cacheable; see GemParams::invalidate for a board that cannot.
//
// Threading: none; call from the main loop only (the driver polls, no interrupt is enabled).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/eth.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg::gem {

// Register offsets (Zynq-7000 TRM UG585 B.18 "Gigabit Ethernet Controller"; SAMA5D3 datasheet
// "Gigabit Ethernet MAC (GMAC)", same layout; BOARDS.md).
inline constexpr std::uint32_t kNcr = 0x000;    // network control
inline constexpr std::uint32_t kNcfgr = 0x004;  // network configuration
inline constexpr std::uint32_t kNsr = 0x008;    // network status: MDIO idle bit 2
inline constexpr std::uint32_t kUsrio = 0x00C;  // user I/O (SAMA5D3: RGMII select bit 0)
inline constexpr std::uint32_t kDmacr = 0x010;  // DMA configuration: RX buffer size 23:16
inline constexpr std::uint32_t kRsr = 0x020;    // receive status (write 1 to clear)
inline constexpr std::uint32_t kIsr = 0x024;    // interrupt status (clear on read)
inline constexpr std::uint32_t kIdr = 0x02C;    // interrupt disable
inline constexpr std::uint32_t kRxqbase = 0x018;
inline constexpr std::uint32_t kMan = 0x034;    // PHY maintenance (MDIO)
inline constexpr std::uint32_t kHrb = 0x080;    // hash bottom
inline constexpr std::uint32_t kHrt = 0x084;    // hash top
inline constexpr std::uint32_t kSa1b = 0x088;   // specific address 1, bytes 0..3
inline constexpr std::uint32_t kSa1t = 0x08C;   // bytes 4..5; writing it activates the filter
inline constexpr std::uint32_t kMid = 0x0FC;    // module id
// Receive statistics (UG585 B.18: "rx_undersize_cnt" ...; the GMAC's GMAC_UFR/OFR/RRE/ROE).
inline constexpr std::uint32_t kStatUndersize = 0x184;
inline constexpr std::uint32_t kStatOversize = 0x188;
inline constexpr std::uint32_t kStatJabber = 0x18C;
inline constexpr std::uint32_t kStatResourceErrors = 0x1A0;  // no free descriptor: ring full
inline constexpr std::uint32_t kStatOverrun = 0x1A4;         // RX DMA could not keep up
inline constexpr std::uint32_t kRegisterBlockBytes = 0x1B4;

inline constexpr std::uint32_t kNcrRe = 1u << 2;       // receive enable
inline constexpr std::uint32_t kNcrMpe = 1u << 4;      // management port (MDIO) enable
inline constexpr std::uint32_t kNcrClrStat = 1u << 5;  // clear statistics
inline constexpr std::uint32_t kNcfgrSpeed100 = 1u << 0;
inline constexpr std::uint32_t kNcfgrFullDuplex = 1u << 1;
inline constexpr std::uint32_t kNcfgrCopyAll = 1u << 4;  // promiscuous
inline constexpr std::uint32_t kNcfgrRx1536 = 1u << 8;   // accept frames up to 1536 bytes (VLAN)
inline constexpr std::uint32_t kNcfgrStripFcs = 1u << 17;
inline constexpr std::uint32_t kNcfgrMdcShift = 18;      // 3 bits: /8 /16 /32 /48 /64 /96 /128 /224
inline constexpr std::uint32_t kNcfgrDbwShift = 21;      // data bus width: 0 = 32 bit, 1 = 64 bit
inline constexpr std::uint32_t kNsrMdioIdle = 1u << 2;
inline constexpr std::uint32_t kRsrBufferNotAvailable = 1u << 0;  // the MAC met a used descriptor
inline constexpr std::uint32_t kRsrAll = 0xFu;
inline constexpr std::uint32_t kDmacrRxBufShift = 16;
inline constexpr std::uint32_t kDmacrRxBufMask = 0xFFu << kDmacrRxBufShift;
inline constexpr std::uint32_t kAllInterrupts = 0x07FFFFFFu;

// MAN (UG585 B.18 phy_management): SOF 01 (clause 22) at 31:30, op 29:28 (10 read, 01 write),
// PHY address 27:23, register 22:18, must-be-10 at 17:16, data 15:0.
inline constexpr std::uint32_t kManClause22 = 1u << 30;
inline constexpr std::uint32_t kManRead = 2u << 28;
inline constexpr std::uint32_t kManWrite = 1u << 28;
inline constexpr std::uint32_t kManCode = 2u << 16;
inline constexpr std::uint32_t kManPhyShift = 23;
inline constexpr std::uint32_t kManRegShift = 18;
// IEEE 802.3 clause 22 registers: BMSR bit 2 = link (latched low), PHYID1/2 = the PHY's id.
inline constexpr std::uint32_t kPhyBmsr = 1;
inline constexpr std::uint32_t kPhyId1 = 2;
inline constexpr std::uint32_t kBmsrLinkUp = 1u << 2;

// RX descriptor (BOARDS.md; UG585 16.3.2): word0 = buffer address | wrap (bit 1) | used (bit 0,
// set by the MAC when it has filled the buffer); word1 = status: length (params' mask) on the
// frame's last buffer, SOF bit 14, EOF bit 15, broadcast bit 31.
struct RxDescriptor {
  std::uint32_t addr;
  std::uint32_t status;
};
static_assert(sizeof(RxDescriptor) == 8, "the MAC reads two 32-bit words per descriptor");
inline constexpr std::uint32_t kRxUsed = 1u << 0;
inline constexpr std::uint32_t kRxWrap = 1u << 1;
inline constexpr std::uint32_t kRxAddrMask = ~3u;
inline constexpr std::uint32_t kRxSof = 1u << 14;
inline constexpr std::uint32_t kRxEof = 1u << 15;

struct GemParams {
  volatile std::uint32_t* regs = nullptr;  // the register block (kRegisterBlockBytes)
  // Test seam: called after every register write with its offset and value (null on boards).
  void (*on_write)(void* context, std::uint32_t offset, std::uint32_t value) = nullptr;
  void* on_write_context = nullptr;
  // Receive ring and its buffers, owned by the board (static, in the .dma section). The ring
  // needs 8-byte alignment, each buffer 4-byte (the low address bits are flags).
  RxDescriptor* ring = nullptr;
  std::size_t ring_size = 0;       // descriptors, at least 2
  std::uint8_t* buffers = nullptr; // ring_size x buffer_bytes
  std::uint32_t buffer_bytes = 0;  // per descriptor: a multiple of 64, 64..16320 (DMACR field)
  std::uint32_t bus_clock_hz = 0;  // the clock MDC is divided from (SAMA5D3: MCK; Zynq: cpu_1x)
  std::uint8_t phy_address = 0;    // MDIO address of the PHY (QEMU's Zynq: 7)
  bool write_usrio = false;        // SAMA5D3: select the PHY interface in USRIO
  std::uint32_t usrio = 0;
  std::uint32_t data_bus_width = 0;        // NCFGR DBW: 0 = 32 bit (SAMA5D3), 1 = 64 bit (Zynq)
  std::uint32_t rx_length_mask = 0x1FFFu;  // word1 length bits: 0x1FFF (13 bits), or 0xFFF
  // Statistics registers clear when read on the silicon (UG585 B.18, SAMA5D3 GMAC "Statistics
  // registers"); QEMU 7.2 keeps them running. The driver adds reads or deltas accordingly.
  bool stats_clear_on_read = true;
  // Cache maintenance for buffers in cacheable memory: invalidate [p, p + n) before the CPU
  // reads what the MAC wrote. Null when the buffers are non-cacheable (both boards).
  void (*invalidate)(const void* p, std::size_t n) = nullptr;
};

// The MDC divider (NCFGR 20:18) that keeps MDC at or under 2.5 MHz (IEEE 802.3 22.2.2.13)
// for a bus clock; 7 (/224) for clocks faster than 224 x 2.5 MHz.
std::uint32_t mdc_divider_field(std::uint32_t bus_clock_hz);

class GemDriver {
 public:
  GemDriver() = default;
  GemDriver(const GemDriver&) = delete;
  GemDriver& operator=(const GemDriver&) = delete;

  // hal::eth_init's contract (hal/eth.h), plus kInvalidArgument for params the MAC cannot use
  // (no register block, ring < 2, buffer size not a multiple of 64, misaligned memory).
  // Order matters on QEMU (BOARDS.md): RXQBASE and DMACR are written before RX is enabled.
  Status init(const GemParams& params, const hal::EthConfig& config);
  // hal::eth_receive's contract. Malformed ring contents (a fragment without its first or last
  // buffer, left by an overrun mid-frame) are dropped and counted in rx_overrun.
  Status receive(MutableByteSpan buf, std::size_t* len);
  // PHY link over MDIO (BMSR, read twice: the link bit latches low). False before init or
  // when MDIO does not answer.
  bool link_up();
  // Software counters plus the MAC's statistics registers (ring full, DMA overrun, oversize,
  // undersize), read now.
  hal::EthStats stats();
  bool initialised() const { return initialised_; }
  // Times the MAC reported it had found the ring full (RSR.BNA) since init: on the silicon each
  // also drops frames (counted in rx_overrun); under QEMU the frames wait in QEMU's queue and
  // its socket instead, so this is the only sign there that the main loop fell behind.
  std::uint32_t ring_full_events() const { return ring_full_events_; }

 private:
  std::uint32_t read(std::uint32_t offset) const { return p_.regs[offset / 4]; }
  void write(std::uint32_t offset, std::uint32_t value);
  bool mdio_read(std::uint32_t phy_reg, std::uint16_t* value);
  void collect_hw_stats();
  std::uint32_t hw_counter(std::uint32_t offset, std::uint32_t* last);
  // Hands descriptors [first, first + count) (mod ring) back to the MAC.
  void release(std::size_t first, std::size_t count);
  std::size_t next(std::size_t i) const { return i + 1 == p_.ring_size ? 0 : i + 1; }

  GemParams p_;
  bool initialised_ = false;
  std::size_t head_ = 0;  // the oldest descriptor not yet handed to the caller
  hal::EthStats sw_;      // what the driver counts itself
  std::uint32_t ring_full_events_ = 0;
  std::uint32_t hw_overrun_ = 0, hw_oversize_ = 0, hw_runt_ = 0;  // accumulated MAC counts
  std::uint32_t last_[5] = {};  // previous raw values (stats that do not clear on read)
};

}  // namespace lxg::gem

namespace lxg::fw {
// What each board tells boards/common/eth_gem.cpp (hal/eth.h over one GemDriver): its GEM's
// register block, clocks, PHY and quirks. The ring and buffers are eth_gem.cpp's (left null).
gem::GemParams board_gem_params();
// The board GEM's GemDriver::ring_full_events() (eth_gem.cpp).
std::uint32_t eth_ring_full_events();
}  // namespace lxg::fw
