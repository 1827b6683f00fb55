// A peripheral's receiver drained into a memory ring by one channel of the Atmel AHB DMA
// controller (the "HDMAC": Linux drivers/dma/at_hdmac.c, compatible "atmel,at91sam9g45-dma";
// the SAMA5D3's DMAC0/DMAC1). The firmware polls and keeps IRQs masked (startup.S), so a UART
// read byte by byte from its one-character holding register loses data whenever the main loop is
// away for more than a character time; with this ring the DMAC takes every byte as it arrives
// and the main loop copies what has accumulated when it gets round to it.
//
// How the ring works. The ring is `segments` contiguous buffers of `segment_bytes`, one linked
// list item (LLI) each, the last linked back to the first: a circular chain the channel follows
// for ever, peripheral to memory, source address fixed (the receive holding register),
// destination incrementing, one byte per transfer, paced by the peripheral's hardware handshake.
//   - How far the DMA has written: the channel's DADDR register, the address of its next
//     destination write. The buffers are contiguous, so DADDR - ring start is the write offset
//     (at a segment's end DADDR may read as that segment's end or the next one's start: the same
//     offset modulo the ring).
//   - Who owns a segment: the DONE bit (31) of the LLI's CTRLA, which the DMAC writes back to the
//     descriptor in memory when it has filled the segment. The channel runs with Stop On Done
//     (CFG.SOD): when it fetches a descriptor whose DONE is still set it disables itself instead
//     of writing. The reader clears DONE when it has copied a whole segment. So the DMA can never
//     lap the reader and overwrite unread bytes: a ring that fills up stops the channel.
//   - Overrun: the stopped channel is how the ring reports one. read() sees the channel
//     disabled (CHSR.ENA clear) without having disabled it, counts one overrun (stats().overruns),
//     and restarts the channel on the segment where it stopped as soon as the reader has freed
//     it. Bytes that arrive while it is stopped are lost in the peripheral (the USART's OVRE),
//     which the board counts; the ring itself never hands out overwritten data.
//   - Full versus empty: with DADDR equal to the read offset the ring is empty, unless the read
//     offset is at a segment start and that segment's DONE is set (filled and not yet read):
//     then it is full. DONE is read before DADDR, so a segment completing in between is seen as
//     data, never as a full ring.
// Capacity: the DMA may fill every segment but the one the reader is in, so at least
// (segments - 1) x segment_bytes + 1 bytes wait without loss.
//
// Seam (as in gem.h): registers through RxRingParams::regs plus an optional on_write hook, and
// bus addresses through to_bus, so tests/test_hdmac_rx.cpp runs this source against a fake DMAC
// that fetches and writes back descriptors as the hardware does. Descriptors and ring must be
// where no cache line can go stale (the boards: LXG_DMA_BUFFER, uncached).
//
// What is verified where: the index, ownership and overrun logic on the host against the fake;
// the register layout from Linux's at_hdmac_regs.h / dma-atmel.h and Atmel's SAM3X DMAC header
// (the same IP; cited per constant below). The silicon's behaviour (DONE write-back timing, Stop
// On Done on a circular chain, DADDR during a transfer, the handshake after a restart) has not
// been run here: there is no SAMA5D3 board and QEMU has no SAMA5D3 model.
//
// Threading: none; the main loop calls every member (no DMAC interrupt is enabled).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg::hdmac {

// Controller registers (Linux drivers/dma/at_hdmac_regs.h: AT_DMA_*).
inline constexpr std::uint32_t kEn = 0x04;      // EN: bit 0 enables the controller
inline constexpr std::uint32_t kEbcisr = 0x24;  // BTC 7:0, CBTC 15:8, ERR 23:16; clears on read
inline constexpr std::uint32_t kEbcidr = 0x1C;  // interrupt disable (same bits)
inline constexpr std::uint32_t kCher = 0x28;    // channel enable: ENA bit ch
inline constexpr std::uint32_t kChdr = 0x2C;    // channel disable: DIS bit ch
inline constexpr std::uint32_t kChsr = 0x30;    // channel status: ENA bit ch (1 = running)
inline constexpr std::uint32_t kRegisterBlockBytes = 0x200;  // sama5d3.dtsi: reg = <0xffffe600 0x200>
inline constexpr std::uint32_t kChannels = 8;                 // at_hdmac.c: at91sam9g45_config
// Channel ch's registers at 0x3C + 0x28 x ch (at_hdmac_regs.h ch_regs()).
inline constexpr std::uint32_t channel_base(std::uint32_t ch) { return 0x3Cu + 0x28u * ch; }
inline constexpr std::uint32_t kSaddr = 0x00, kDaddr = 0x04, kDscr = 0x08, kCtrla = 0x0C, kCtrlb = 0x10, kCfg = 0x14;
inline constexpr std::uint32_t kEbcErrShift = 16;

// CTRLA (at_hdmac_regs.h): BTSIZE 15:0 (transfers of SRC_WIDTH), SRC_WIDTH 25:24 and DST_WIDTH
// 29:28 (0 = byte), SCSIZE 18:16 / DCSIZE 22:20 (0 = chunks of 1), DONE bit 31 (written back to
// the descriptor when the buffer is complete).
inline constexpr std::uint32_t kCtrlaBtsizeMax = 0xFFFFu;
inline constexpr std::uint32_t kCtrlaDone = 1u << 31;
// CTRLB (at_hdmac_regs.h): SIF 1:0 and DIF 5:4 (AHB-Lite interface of source / destination),
// SRC_DSCR 16 / DST_DSCR 20 (1 = no descriptor fetch), FC 23:21 (2 = peripheral to memory, DMAC
// is flow controller), SRC_INCR 25:24 (2 = fixed), DST_INCR 29:28 (0 = incrementing), IEN bit 30
// (active low: 1 = no buffer-complete interrupt).
inline constexpr std::uint32_t kCtrlbFcPer2Mem = 2u << 21;
inline constexpr std::uint32_t kCtrlbSrcFixed = 2u << 24;
inline constexpr std::uint32_t kCtrlbDstIncr = 0u << 28;
inline constexpr std::uint32_t kCtrlbIenOff = 1u << 30;
inline constexpr std::uint32_t ctrlb_sif(std::uint32_t i) { return i & 3u; }
inline constexpr std::uint32_t ctrlb_dif(std::uint32_t i) { return (i & 3u) << 4; }
// CFG (Linux include/linux/platform_data/dma-atmel.h, now at_hdmac.c): SRC_PER 3:0 with its
// MSBs at 11:10 (handshake interface of the source), SRC_H2SEL bit 9 (1 = hardware handshake),
// SOD bit 16 (Stop On Done: "the DMAC module is automatically disabled if DONE field is set to
// 1", Atmel SAM3X component/dmac.h DMAC_CFG_SOD_ENABLE), FIFOCFG 29:28 (2 = as soon as there is
// room for one access: what Linux sets for the USART's AT91_DMA_CFG_FIFOCFG_ASAP).
inline constexpr std::uint32_t kCfgSrcH2selHw = 1u << 9;
inline constexpr std::uint32_t kCfgSod = 1u << 16;
inline constexpr std::uint32_t kCfgFifoAsap = 2u << 28;
inline constexpr std::uint32_t cfg_src_per(std::uint32_t id) { return (id & 0xFu) | (((id >> 4) & 3u) << 10); }

// A linked list item as the DMAC fetches it (at_hdmac_regs.h struct at_lli): five words, word
// aligned; DSCR's low two bits select the AHB-Lite interface the next item is fetched through.
struct Lli {
  std::uint32_t saddr;
  std::uint32_t daddr;
  std::uint32_t ctrla;  // the word the DMAC writes back (DONE)
  std::uint32_t ctrlb;
  std::uint32_t dscr;
};
static_assert(sizeof(Lli) == 20, "the DMAC reads five 32-bit words per descriptor");

struct RxRingParams {
  volatile std::uint32_t* regs = nullptr;  // the controller's register block (kRegisterBlockBytes)
  // Test seam: called after every register write with its offset and value (null on boards).
  void (*on_write)(void* context, std::uint32_t offset, std::uint32_t value) = nullptr;
  void* on_write_context = nullptr;
  // Bus address of CPU memory for the DMAC; null = identity (the boards map memory flat).
  std::uint32_t (*to_bus)(const void* p) = nullptr;
  std::uint32_t channel = 0;         // 0..kChannels-1
  std::uint32_t source_address = 0;  // the peripheral's receive holding register (bus address)
  std::uint32_t handshake_id = 0;    // the peripheral's hardware handshaking interface, 0..63
  std::uint32_t peripheral_if = 0;   // AHB-Lite interface the peripheral sits on (0..3)
  std::uint32_t memory_if = 0;       // AHB-Lite interface to the ring and descriptors (0..3)
  // Owned by the board (static, uncached): `segments` descriptors, and the ring of
  // segments x segment_bytes contiguous bytes.
  Lli* descriptors = nullptr;
  std::size_t segments = 0;           // 2..kMaxSegments
  std::uint8_t* ring = nullptr;
  std::uint32_t segment_bytes = 0;    // 1..kCtrlaBtsizeMax
  // Called before the channel restarts after an overrun: the board clears the peripheral's
  // overrun state there (e.g. discards a stale character), so the handshake starts clean.
  void (*before_restart)(void* context) = nullptr;
  void* before_restart_context = nullptr;
};

struct RxRingStats {
  std::uint64_t bytes = 0;       // handed to read()'s callers
  std::uint32_t overruns = 0;    // times the DMA found the ring full and stopped (bytes lost after)
  std::uint32_t restarts = 0;    // channel restarts after an overrun
  std::uint32_t bus_errors = 0;  // the DMAC reported an AHB error on the channel (EBCISR.ERR)
};

class RxRing {
 public:
  static constexpr std::size_t kMaxSegments = 16;

  RxRing() = default;
  RxRing(const RxRing&) = delete;
  RxRing& operator=(const RxRing&) = delete;

  // Builds the circular chain, programs the channel (PER2MEM, fixed source, incrementing
  // destination, bytes, hardware handshake, Stop On Done) and starts it at segment 0.
  // kInvalidArgument for params the DMAC cannot use (no registers, channel > 7, segments out of
  // 2..kMaxSegments, segment size 0 or > 65535, misaligned descriptors, id > 63). Restarts a
  // running ring (data in it is dropped, counters kept).
  Status init(const RxRingParams& params);
  // Copies up to buf.size() received bytes, oldest first; returns how many (0: none). Never
  // waits. Frees each segment it has read completely and restarts a channel an overrun stopped.
  std::size_t read(MutableByteSpan buf);
  // Bytes waiting now (what a read of unlimited size would return).
  std::size_t available();
  RxRingStats stats() const { return stats_; }
  bool initialised() const { return initialised_; }

 private:
  std::uint32_t reg(std::uint32_t offset) const { return p_.regs[offset / 4]; }
  void write(std::uint32_t offset, std::uint32_t value);
  std::uint32_t ch(std::uint32_t offset) const { return channel_base(p_.channel) + offset; }
  std::uint32_t bus(const void* p) const;
  std::size_t ring_bytes() const { return p_.segments * p_.segment_bytes; }
  std::size_t write_offset() const;  // from DADDR, in [0, ring_bytes)
  bool segment_done(std::size_t s) const;
  void release(std::size_t s);
  void start(std::size_t s);
  void check_stopped();

  RxRingParams p_;
  bool initialised_ = false;
  bool stopped_ = false;     // the channel was found stopped and not yet restarted
  std::size_t read_ = 0;     // read offset in [0, ring_bytes)
  RxRingStats stats_;
};

}  // namespace lxg::hdmac
