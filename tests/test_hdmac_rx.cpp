// The DMAC receive ring (boards/common/hdmac_rx.h) against a fake Atmel AHB DMA controller and
// a fake USART receiver: a small model of what the hardware does with a linked list (fetch an
// item on enable and at each buffer's end, write DONE back into the item's CTRLA, stop when Stop
// On Done meets a DONE item) and of a one-character holding register that overruns while the
// channel is stopped. The same driver source the SAMA5D3 firmware runs.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "boards/common/hdmac_rx.h"

using namespace lxg::hdmac;
using lxg::StatusCode;

namespace {

constexpr std::uint32_t kBusBase = 0x20100000u;  // where the fake puts its memory on the bus
constexpr std::uint32_t kRhr = 0xF0020018u;      // USART1 RHR, as the board passes it
constexpr std::uint32_t kHandshake = 6;          // USART1 RX (sama5d3.dtsi)
constexpr std::uint32_t kChannel = 3;

std::uint8_t* g_arena = nullptr;  // to_bus has no context: the live fake's memory
std::uint32_t to_bus(const void* p) {
  return kBusBase + static_cast<std::uint32_t>(static_cast<const std::uint8_t*>(p) - g_arena);
}

class FakeDmac {
 public:
  FakeDmac(std::size_t segments, std::uint32_t segment_bytes)
      : arena_(4096 + segments * segment_bytes), segments_(segments), segment_bytes_(segment_bytes) {
    g_arena = arena_.data();
  }
  ~FakeDmac() { g_arena = nullptr; }

  RxRingParams params() {
    RxRingParams p;
    p.regs = regs_;
    p.on_write = [](void* self, std::uint32_t offset, std::uint32_t value) {
      static_cast<FakeDmac*>(self)->on_write(offset, value);
    };
    p.on_write_context = this;
    p.to_bus = to_bus;
    p.channel = kChannel;
    p.source_address = kRhr;
    p.handshake_id = kHandshake;
    p.peripheral_if = 2;
    p.memory_if = 0;
    p.descriptors = reinterpret_cast<Lli*>(arena_.data());
    p.segments = segments_;
    p.ring = arena_.data() + 4096;
    p.segment_bytes = segment_bytes_;
    p.before_restart = [](void* self) { static_cast<FakeDmac*>(self)->discard_rhr(); };
    p.before_restart_context = this;
    return p;
  }

  // One character off the wire: into memory when the channel runs, else into the USART's
  // holding register, which overruns (OVRE) when the previous one is still there.
  void receive(std::uint8_t b) {
    if (running()) return transfer(b);
    if (rhr_full_) {
      ++usart_overruns;
      rhr_ = b;
    } else {
      rhr_full_ = true;
      rhr_ = b;
    }
  }
  void receive(const std::vector<std::uint8_t>& bytes) {
    for (auto b : bytes) receive(b);
  }
  // An AHB error in the middle of a buffer: the channel stops there, ERR set.
  void bus_error() {
    regs_[kChsr / 4] &= ~(1u << kChannel);
    regs_[kEbcisr / 4] |= 1u << (kEbcErrShift + kChannel);
  }

  bool running() const { return (regs_[kChsr / 4] & (1u << kChannel)) != 0; }
  std::uint32_t reg(std::uint32_t offset) const { return regs_[offset / 4]; }
  std::uint32_t chreg(std::uint32_t offset) const { return regs_[(channel_base(kChannel) + offset) / 4]; }
  Lli* lli(std::uint32_t bus) {
    REQUIRE(bus >= kBusBase);
    REQUIRE(bus - kBusBase + sizeof(Lli) <= 4096);
    return reinterpret_cast<Lli*>(arena_.data() + (bus - kBusBase));
  }
  std::uint32_t usart_overruns = 0;
  std::uint32_t restarts_seen = 0;  // before_restart calls
  std::uint32_t fetches = 0;
  bool bad_descriptor = false;      // an item the hardware would not run as a USART RX ring

 private:
  std::uint32_t& chr(std::uint32_t offset) { return regs_[(channel_base(kChannel) + offset) / 4]; }

  void on_write(std::uint32_t offset, std::uint32_t value) {
    if (offset == kCher && (value & (1u << kChannel))) {
      // The DMAC fetches the item DSCR points to (CTRLB's fetch bits are 0: both enabled).
      REQUIRE((chr(kCtrlb) & ((1u << 16) | (1u << 20))) == 0);
      fetch(chr(kDscr));
      if (running() && rhr_full_) {  // a character already waiting: the handshake is pending
        rhr_full_ = false;
        transfer(rhr_);
      }
    } else if (offset == kChdr && (value & (1u << kChannel))) {
      regs_[kChsr / 4] &= ~(1u << kChannel);
    }
  }

  void fetch(std::uint32_t dscr) {
    ++fetches;
    current_ = dscr & ~3u;
    if ((dscr & 3u) != 0) bad_descriptor = true;  // the board's memory is on interface 0
    const Lli* l = lli(current_);
    chr(kSaddr) = l->saddr;
    chr(kDaddr) = l->daddr;
    chr(kCtrla) = l->ctrla;
    chr(kCtrlb) = l->ctrlb;
    chr(kDscr) = l->dscr;
    const std::uint32_t cfg = chr(kCfg);
    const std::uint32_t want_ctrlb = ctrlb_sif(2) | ctrlb_dif(0) | kCtrlbFcPer2Mem | kCtrlbSrcFixed | kCtrlbDstIncr;
    if (l->saddr != kRhr || (l->ctrlb & ~kCtrlbIenOff) != want_ctrlb || (l->ctrla & 0x33770000u) != 0 ||
        cfg != (cfg_src_per(kHandshake) | kCfgSrcH2selHw | kCfgSod | kCfgFifoAsap))
      bad_descriptor = true;
    left_ = l->ctrla & kCtrlaBtsizeMax;
    if ((cfg & kCfgSod) && (l->ctrla & kCtrlaDone)) {
      regs_[kChsr / 4] &= ~(1u << kChannel);  // Stop On Done
      return;
    }
    regs_[kChsr / 4] |= 1u << kChannel;
  }

  void transfer(std::uint8_t b) {
    const std::uint32_t daddr = chr(kDaddr);
    REQUIRE(daddr >= kBusBase + 4096);
    REQUIRE(daddr < kBusBase + 4096 + segments_ * segment_bytes_);
    arena_[daddr - kBusBase] = b;
    chr(kDaddr) = daddr + 1;
    if (--left_ > 0) return;
    lli(current_)->ctrla |= kCtrlaDone;  // written back at the buffer's end
    if (chr(kCtrlb) & ((1u << 16) | (1u << 20))) {
      regs_[kChsr / 4] &= ~(1u << kChannel);  // end of a non-circular chain
      return;
    }
    fetch(chr(kDscr));
  }

  void discard_rhr() {
    ++restarts_seen;
    rhr_full_ = false;
  }

  std::uint32_t regs_[kRegisterBlockBytes / 4] = {};
  std::vector<std::uint8_t> arena_;
  std::size_t segments_;
  std::uint32_t segment_bytes_;
  std::uint32_t current_ = 0;
  std::uint32_t left_ = 0;
  bool rhr_full_ = false;
  std::uint8_t rhr_ = 0;
};

std::vector<std::uint8_t> pattern(std::size_t n, std::size_t from = 0) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>((from + i) * 7 + (from + i) / 251);
  return v;
}

std::vector<std::uint8_t> read_all(RxRing& ring, std::size_t chunk) {
  std::vector<std::uint8_t> out, buf(chunk);
  for (;;) {
    const std::size_t n = ring.read(lxg::MutableByteSpan(buf.data(), buf.size()));
    if (n == 0) return out;
    out.insert(out.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  }
}

}  // namespace

TEST_CASE("hdmac rx: init builds a circular chain of USART-to-memory items and starts it", "[hdmac]") {
  FakeDmac dmac(4, 64);
  RxRing ring;
  RxRingParams p = dmac.params();
  REQUIRE(ring.init(p).is_ok());
  CHECK(dmac.running());
  CHECK(dmac.reg(kEn) == 1u);
  CHECK(dmac.chreg(kCfg) == (cfg_src_per(kHandshake) | kCfgSrcH2selHw | kCfgSod | kCfgFifoAsap));
  for (std::size_t i = 0; i < 4; ++i) {
    const Lli& d = p.descriptors[i];
    CHECK(d.saddr == kRhr);
    CHECK(d.daddr == to_bus(p.ring + i * 64));
    CHECK(d.ctrla == 64u);  // BTSIZE 64 bytes, byte widths, DONE clear
    CHECK(d.dscr == to_bus(&p.descriptors[(i + 1) % 4]));
  }
  CHECK(dmac.chreg(kDaddr) == to_bus(p.ring));  // loaded from item 0
  CHECK_FALSE(dmac.bad_descriptor);
  // The handshake id's two high bits go to SRC_PER_MSB (11:10).
  CHECK(cfg_src_per(0x2Bu) == (0xBu | (2u << 10)));
}

TEST_CASE("hdmac rx: init refuses what the DMAC cannot run", "[hdmac]") {
  FakeDmac dmac(4, 64);
  RxRing ring;
  auto refused = [&](auto edit) {
    RxRingParams p = dmac.params();
    edit(p);
    const auto s = ring.init(p);
    return s.code() == StatusCode::kInvalidArgument;
  };
  CHECK(refused([](RxRingParams& p) { p.regs = nullptr; }));
  CHECK(refused([](RxRingParams& p) { p.channel = 8; }));
  CHECK(refused([](RxRingParams& p) { p.segments = 1; }));
  CHECK(refused([](RxRingParams& p) { p.segments = 17; }));
  CHECK(refused([](RxRingParams& p) { p.segment_bytes = 0; }));
  CHECK(refused([](RxRingParams& p) { p.segment_bytes = 65536; }));
  CHECK(refused([](RxRingParams& p) { p.descriptors = reinterpret_cast<Lli*>(reinterpret_cast<std::uint8_t*>(p.descriptors) + 2); }));
  CHECK(refused([](RxRingParams& p) { p.handshake_id = 64; }));
  CHECK(refused([](RxRingParams& p) { p.ring = nullptr; }));
  CHECK_FALSE(ring.initialised());
  std::uint8_t buf[8];
  CHECK(ring.read(buf) == 0);  // never initialised: nothing, and no register touched
}

TEST_CASE("hdmac rx: empty reads return nothing and leave the channel running", "[hdmac]") {
  FakeDmac dmac(4, 64);
  RxRing ring;
  REQUIRE(ring.init(dmac.params()).is_ok());
  std::uint8_t buf[16];
  for (int i = 0; i < 3; ++i) CHECK(ring.read(buf) == 0);
  CHECK(ring.available() == 0);
  dmac.receive(pattern(5));
  CHECK(ring.read(lxg::MutableByteSpan(buf, 0)) == 0);  // an empty buffer takes nothing
  CHECK(ring.available() == 5);
  CHECK(dmac.running());
  CHECK(ring.stats().overruns == 0);
}

TEST_CASE("hdmac rx: partial reads across segment ends and the ring's wrap keep every byte in order", "[hdmac]") {
  FakeDmac dmac(4, 64);  // 256-byte ring
  RxRing ring;
  REQUIRE(ring.init(dmac.params()).is_ok());
  std::vector<std::uint8_t> sent, got;
  std::size_t next = 0;
  // Bursts of every size up to the capacity the ring guarantees ((4 - 1) x 64 + 1), read back
  // in chunks of 1..9 bytes: ten laps of the ring.
  const std::size_t bursts[] = {1, 63, 64, 65, 100, 193, 2, 128, 150, 190, 17, 191, 64, 129};
  std::size_t chunk = 1;
  while (next < 2560) {
    for (std::size_t burst : bursts) {
      const auto data = pattern(burst, next);
      next += burst;
      dmac.receive(data);
      sent.insert(sent.end(), data.begin(), data.end());
      REQUIRE(ring.available() == burst);
      const auto part = read_all(ring, chunk);
      got.insert(got.end(), part.begin(), part.end());
      chunk = chunk % 9 + 1;
    }
  }
  CHECK(got == sent);
  CHECK(ring.stats().bytes == sent.size());
  CHECK(ring.stats().overruns == 0);
  CHECK(dmac.usart_overruns == 0);
  CHECK_FALSE(dmac.bad_descriptor);
}

TEST_CASE("hdmac rx: a read that stops mid-segment resumes there; the DMA writes on meanwhile", "[hdmac]") {
  FakeDmac dmac(2, 8);
  RxRing ring;
  REQUIRE(ring.init(dmac.params()).is_ok());
  dmac.receive(pattern(6));
  std::uint8_t buf[4];
  REQUIRE(ring.read(buf) == 4);
  CHECK(std::vector<std::uint8_t>(buf, buf + 4) == pattern(4));
  dmac.receive(pattern(7, 6));  // into the rest of segment 0 and on into segment 1
  const auto rest = read_all(ring, 3);
  CHECK(rest == pattern(9, 4));
  CHECK(ring.stats().overruns == 0);
}

TEST_CASE("hdmac rx: a full ring stops the DMA instead of lapping the reader; counted once, then it resumes", "[hdmac]") {
  FakeDmac dmac(4, 64);
  RxRing ring;
  REQUIRE(ring.init(dmac.params()).is_ok());
  // The main loop away for longer than the ring holds: 256 bytes fit (the reader is at a
  // segment start), 50 more arrive while the channel is stopped.
  dmac.receive(pattern(256 + 50));
  CHECK_FALSE(dmac.running());
  CHECK(dmac.usart_overruns == 49);  // one waits in the holding register, the rest overrun it
  CHECK(ring.available() == 256);    // DADDR = the read offset, DONE set: full, not empty
  std::uint8_t buf[16];
  for (int i = 0; i < 3; ++i) {      // the stop is seen (and counted) once, not once per read
    REQUIRE(ring.read(buf) == 16);
    CHECK_FALSE(dmac.running());     // segment 0 not yet freed: the DMA stays stopped
  }
  CHECK(ring.stats().overruns == 1);
  CHECK(ring.stats().restarts == 0);
  REQUIRE(ring.read(buf) == 16);     // the 64th byte frees segment 0: the channel restarts on it
  CHECK(dmac.running());
  CHECK(ring.stats().restarts == 1);
  CHECK(dmac.restarts_seen == 1);
  // What was delivered is exactly the first 256 bytes; nothing overwritten.
  std::vector<std::uint8_t> got = pattern(64);
  const auto rest = read_all(ring, 40);
  got.insert(got.end(), rest.begin(), rest.end());
  CHECK(got == pattern(256));
  // The stream goes on after the gap.
  dmac.receive(pattern(100, 1000));
  CHECK(read_all(ring, 64) == pattern(100, 1000));
  CHECK(ring.stats().overruns == 1);
  CHECK_FALSE(dmac.bad_descriptor);
}

TEST_CASE("hdmac rx: with the reader inside a segment the DMA stops at that segment's start", "[hdmac]") {
  FakeDmac dmac(4, 64);
  RxRing ring;
  REQUIRE(ring.init(dmac.params()).is_ok());
  dmac.receive(pattern(10));
  std::uint8_t buf[10];
  REQUIRE(ring.read(buf) == 10);
  dmac.receive(pattern(400, 10));  // 246 fit: the rest of segment 0 and segments 1..3
  CHECK_FALSE(dmac.running());
  CHECK(ring.available() == 246);
  const auto got = read_all(ring, 50);
  CHECK(got == pattern(246, 10));
  CHECK(ring.stats().overruns == 1);
  CHECK(dmac.running());           // restarted once segment 0 was freed
  dmac.receive(pattern(300, 5000));
  CHECK(read_all(ring, 300).size() == 256);  // a second overrun, counted
  CHECK(ring.stats().overruns == 2);
}

TEST_CASE("hdmac rx: 50 ms of 115200 baud between polls fits the firmware's ring with no loss", "[hdmac]") {
  // The SAMA5D3's ring (wifi_usart.cpp): 4 x 512 bytes. A 50 ms main-loop step at 115200 baud
  // (11520 characters/s) is 576 characters; a 1472-byte datagram's +IPD is ~1485.
  FakeDmac dmac(4, 512);
  RxRing ring;
  REQUIRE(ring.init(dmac.params()).is_ok());
  std::vector<std::uint8_t> sent, got;
  std::size_t next = 0;
  for (int step = 0; step < 20; ++step) {
    const std::size_t n = step % 5 == 4 ? 1537 : 576;  // the guaranteed capacity, now and then
    const auto data = pattern(n, next);
    next += n;
    dmac.receive(data);
    sent.insert(sent.end(), data.begin(), data.end());
    const auto part = read_all(ring, 4096);  // EspAt::kPollReadBytes
    got.insert(got.end(), part.begin(), part.end());
    // A reader left mid-segment keeps the worst case honest: take 1 byte more next time.
    if (step % 3 == 0) {
      dmac.receive(pattern(1, next));
      sent.push_back(pattern(1, next)[0]);
      ++next;
      std::uint8_t one[1];
      REQUIRE(ring.read(one) == 1);
      got.push_back(one[0]);
    }
  }
  CHECK(got == sent);
  CHECK(ring.stats().overruns == 0);
  CHECK(dmac.usart_overruns == 0);
}

TEST_CASE("hdmac rx: a channel stopped by a bus error mid-segment is counted and the ring starts over", "[hdmac]") {
  FakeDmac dmac(4, 64);
  RxRing ring;
  REQUIRE(ring.init(dmac.params()).is_ok());
  dmac.receive(pattern(30));
  dmac.bus_error();
  std::uint8_t buf[64];
  const std::size_t n = ring.read(buf);
  CHECK(n == 30);  // what was written before the error is still delivered
  CHECK(ring.stats().overruns == 1);
  CHECK(ring.stats().bus_errors == 1);
  CHECK(dmac.running());
  dmac.receive(pattern(70, 100));
  CHECK(read_all(ring, 64) == pattern(70, 100));
}
