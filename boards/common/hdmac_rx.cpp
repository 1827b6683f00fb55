#include "boards/common/hdmac_rx.h"

#include <cstring>

namespace lxg::hdmac {
namespace {

// Orders the CPU's accesses to descriptors and ring against the DMAC's (another bus master) and
// against the register writes that start it: Normal non-cacheable memory is weakly ordered
// (ARM ARM A3.8), so a cleared DONE could otherwise reach memory before the reads of the data it
// hands back, or a descriptor after the channel enable that fetches it.
inline void dma_barrier() {
#if defined(__arm__)
  asm volatile("dsb" ::: "memory");
#else
  __atomic_thread_fence(__ATOMIC_SEQ_CST);
#endif
}

std::uint32_t identity_bus(const void* p) {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(p));
}

// CHDR takes effect after the channel's current single transfer: a few bus cycles. Polls before
// init gives up (far more than that, far less than a main-loop step).
constexpr std::uint32_t kDisablePolls = 100000;

}  // namespace

void RxRing::write(std::uint32_t offset, std::uint32_t value) {
  p_.regs[offset / 4] = value;
  if (p_.on_write) p_.on_write(p_.on_write_context, offset, value);
}

std::uint32_t RxRing::bus(const void* p) const { return p_.to_bus ? p_.to_bus(p) : identity_bus(p); }

Status RxRing::init(const RxRingParams& params) {
  if (params.regs == nullptr) return Status(StatusCode::kInvalidArgument, "dma rx: no register block");
  if (params.channel >= kChannels) return Status(StatusCode::kInvalidArgument, "dma rx: channel must be 0..7");
  if (params.segments < 2 || params.segments > kMaxSegments)
    return Status(StatusCode::kInvalidArgument, "dma rx: segments must be 2..16");
  if (params.segment_bytes == 0 || params.segment_bytes > kCtrlaBtsizeMax)
    return Status(StatusCode::kInvalidArgument, "dma rx: segment_bytes must be 1..65535 (CTRLA.BTSIZE)");
  if (params.descriptors == nullptr || params.ring == nullptr)
    return Status(StatusCode::kInvalidArgument, "dma rx: descriptors and ring are required");
  if ((reinterpret_cast<std::uintptr_t>(params.descriptors) & 3u) != 0)
    return Status(StatusCode::kInvalidArgument, "dma rx: descriptors must be word aligned (DSCR 1:0 is the interface)");
  if (params.handshake_id > 63) return Status(StatusCode::kInvalidArgument, "dma rx: handshake_id must be 0..63");
  if (params.peripheral_if > 3 || params.memory_if > 3)
    return Status(StatusCode::kInvalidArgument, "dma rx: AHB-Lite interfaces are 0..3");

  p_ = params;
  initialised_ = false;
  const std::uint32_t mask = 1u << p_.channel;
  write(kChdr, mask);
  std::uint32_t polls = 0;
  while ((reg(kChsr) & mask) != 0)
    if (++polls == kDisablePolls) return Status(StatusCode::kUnavailable, "dma rx: channel does not stop");
  // No interrupt of this channel (the firmware polls); reading EBCISR clears stale flags. It
  // clears every channel's: nothing else on this controller uses it.
  write(kEbcidr, (mask | (mask << 8) | (mask << kEbcErrShift)));
  (void)reg(kEbcisr);
  write(kEn, 1u);

  const std::uint32_t ctrla = p_.segment_bytes;  // byte widths, chunks of 1, DONE clear: all zero bits
  const std::uint32_t ctrlb = ctrlb_sif(p_.peripheral_if) | ctrlb_dif(p_.memory_if) | kCtrlbFcPer2Mem |
                              kCtrlbSrcFixed | kCtrlbDstIncr | kCtrlbIenOff;
  for (std::size_t i = 0; i < p_.segments; ++i) {
    Lli& d = p_.descriptors[i];
    d.saddr = p_.source_address;
    d.daddr = bus(p_.ring + i * p_.segment_bytes);
    d.ctrla = ctrla;
    d.ctrlb = ctrlb;
    d.dscr = bus(&p_.descriptors[i + 1 == p_.segments ? 0 : i + 1]) | (p_.memory_if & 3u);
  }
  write(ch(kCfg), cfg_src_per(p_.handshake_id) | kCfgSrcH2selHw | kCfgSod | kCfgFifoAsap);
  read_ = 0;
  stopped_ = false;
  start(0);
  initialised_ = true;
  return Status();
}

// As Linux's atc_dostart / atc_resume_cyclic: CTRLA and CTRLB zero (descriptor fetch enabled
// for source and destination), DSCR = the first item, then CHER; the DMAC loads the item. DADDR
// is preset to the segment's start (Linux writes 0) so that a read() before the fetch completes
// sees no new data rather than an address outside the ring.
void RxRing::start(std::size_t s) {
  write(ch(kSaddr), 0);
  write(ch(kDaddr), bus(p_.ring + s * p_.segment_bytes));
  write(ch(kCtrla), 0);
  write(ch(kCtrlb), 0);
  write(ch(kDscr), bus(&p_.descriptors[s]) | (p_.memory_if & 3u));
  dma_barrier();
  write(kCher, 1u << p_.channel);
}

std::size_t RxRing::write_offset() const {
  const std::uint32_t daddr = reg(ch(kDaddr));
  const std::uint32_t off = daddr - bus(p_.ring);  // unsigned: below the ring wraps to huge
  if (off == ring_bytes()) return 0;               // the end of the last segment = offset 0
  if (off > ring_bytes()) return read_;            // not (yet) an address in the ring: nothing new
  return off;
}

bool RxRing::segment_done(std::size_t s) const {
  const volatile std::uint32_t* ctrla = &p_.descriptors[s].ctrla;
  return (*ctrla & kCtrlaDone) != 0;
}

void RxRing::release(std::size_t s) {
  dma_barrier();  // every read of the segment's bytes before the DMAC may refill it
  volatile std::uint32_t* ctrla = &p_.descriptors[s].ctrla;
  *ctrla = *ctrla & ~kCtrlaDone;
}

std::size_t RxRing::available() {
  if (!initialised_) return 0;
  const std::size_t seg = p_.segment_bytes;
  // DONE first, then DADDR (see the header): a segment filled in between reads as data.
  const bool full_if_equal = read_ % seg == 0 && segment_done(read_ / seg);
  dma_barrier();
  const std::size_t w = write_offset();
  if (w == read_) return full_if_equal ? ring_bytes() : 0;
  return (w + ring_bytes() - read_) % ring_bytes();
}

std::size_t RxRing::read(MutableByteSpan buf) {
  if (!initialised_) return 0;
  std::size_t left = available();
  if (left > buf.size()) left = buf.size();
  dma_barrier();  // the bytes below DADDR are in memory before they are copied
  std::size_t n = 0;
  while (left > 0) {
    const std::size_t seg_end = (read_ / p_.segment_bytes + 1) * p_.segment_bytes;
    const std::size_t step = left < seg_end - read_ ? left : seg_end - read_;
    std::memcpy(buf.data() + n, p_.ring + read_, step);
    n += step;
    left -= step;
    read_ += step;
    if (read_ == seg_end) {
      release(seg_end / p_.segment_bytes - 1);
      if (read_ == ring_bytes()) read_ = 0;
    }
  }
  stats_.bytes += n;
  check_stopped();
  return n;
}

// A channel found disabled that this driver did not disable has stopped on a descriptor whose
// DONE was set (the ring was full: an overrun), or on an AHB error.
void RxRing::check_stopped() {
  const std::uint32_t mask = 1u << p_.channel;
  if ((reg(kChsr) & mask) != 0) return;
  if (!stopped_) {
    stopped_ = true;
    ++stats_.overruns;
    if ((reg(kEbcisr) & (mask << kEbcErrShift)) != 0) ++stats_.bus_errors;
  }
  const std::size_t w = write_offset();
  if (w % p_.segment_bytes != 0) {
    // Stopped inside a segment: not Stop On Done, an error. The chain cannot resume there
    // without rewriting bytes that may be unread, so the ring starts over (its data dropped).
    for (std::size_t i = 0; i < p_.segments; ++i) release(i);
    read_ = 0;
    if (p_.before_restart) p_.before_restart(p_.before_restart_context);
    start(0);
    stopped_ = false;
    ++stats_.restarts;
    return;
  }
  const std::size_t s = w / p_.segment_bytes;
  if (segment_done(s)) return;  // the reader has not freed it yet: restart on a later read()
  if (p_.before_restart) p_.before_restart(p_.before_restart_context);
  start(s);
  stopped_ = false;
  ++stats_.restarts;
}

}  // namespace lxg::hdmac
