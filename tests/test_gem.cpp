// The Cadence GEM driver (boards/common/gem.h) against a fake register block and descriptor
// memory: a small model of the MAC's receive DMA (UG585 16.3.2) that fills descriptors as the
// hardware does, plus an MDIO PHY. The same driver source the firmware runs.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "boards/common/gem.h"
#include "lxguard/base/limits.h"

using namespace lxg::gem;
using lxg::StatusCode;

namespace {

constexpr std::uint8_t kMac[6] = {0x02, 0x11, 0x22, 0x33, 0x44, 0x55};

class FakeGem {
 public:
  FakeGem(std::size_t ring_size, std::uint32_t buffer_bytes)
      : ring_(ring_size), buffers_(ring_size * buffer_bytes), buffer_bytes_(buffer_bytes) {
    regs_[kMid / 4] = 0x00020118u;   // QEMU's and the Zynq's module id
    regs_[kNsr / 4] = kNsrMdioIdle;  // MDIO idle: operations complete at once
    regs_[kDmacr / 4] = 0x00020784u; // reset value: 128-byte RX buffers (BOARDS.md)
    phy_[kPhyBmsr] = 0x7969 | kBmsrLinkUp;
    phy_[kPhyId1] = 0x0141;
  }

  GemParams params() {
    GemParams p;
    p.regs = regs_;
    p.on_write = [](void* self, std::uint32_t offset, std::uint32_t value) {
      static_cast<FakeGem*>(self)->on_write(offset, value);
    };
    p.on_write_context = this;
    p.ring = ring_.data();
    p.ring_size = ring_.size();
    p.buffers = buffers_.data();
    p.buffer_bytes = buffer_bytes_;
    p.bus_clock_hz = 111'000'000;
    p.phy_address = 7;
    p.stats_clear_on_read = false;
    return p;
  }

  // One frame from the wire, as the MAC handles it: address filter, size limits, padding to
  // 60 bytes, then buffers from the current descriptor on. Returns false when dropped.
  bool arrive(const std::vector<std::uint8_t>& frame_in) {
    if (!(regs_[kNcr / 4] & kNcrRe)) return false;
    std::vector<std::uint8_t> frame = frame_in;
    const bool broadcast = frame.size() >= 6 && std::all_of(frame.begin(), frame.begin() + 6, [](auto b) { return b == 0xFF; });
    const bool ours = frame.size() >= 6 && sa1_active_ && std::memcmp(frame.data(), sa1(), 6) == 0;
    if (!broadcast && !ours && !(regs_[kNcfgr / 4] & kNcfgrCopyAll)) return false;
    const std::size_t max = (regs_[kNcfgr / 4] & kNcfgrRx1536) ? 1536 : 1518;
    if (frame.size() > max) {
      ++regs_[kStatOversize / 4];
      return false;
    }
    if (frame.size() < 60) frame.resize(60, 0);
    return place(frame, frame.size(), true);
  }

  // Writes buffers without the MAC's checks: a frame with any length field, or a fragment
  // (missing SOF or EOF), as a corrupted or interrupted DMA would leave it.
  bool place(const std::vector<std::uint8_t>& data, std::size_t length_field, bool sof, bool eof = true) {
    const std::uint32_t bufsize = ((regs_[kDmacr / 4] & kDmacrRxBufMask) >> kDmacrRxBufShift) * 64u;
    const std::size_t needed = data.empty() ? 1 : (data.size() + bufsize - 1) / bufsize;
    // The silicon drops a frame it has no room for and counts a resource error (rewinding to
    // the frame's first descriptor); so does this model.
    std::size_t i = index_;
    for (std::size_t n = 0; n < needed; ++n) {
      if (ring_[i].addr & kRxUsed) {
        ++regs_[kStatResourceErrors / 4];
        regs_[kRsr / 4] |= kRsrBufferNotAvailable;
        return false;
      }
      i = (ring_[i].addr & kRxWrap) ? 0 : i + 1;
    }
    std::size_t done = 0;
    for (std::size_t n = 0; n < needed; ++n) {
      RxDescriptor& d = ring_[index_];
      const std::size_t slot = index_;
      REQUIRE((d.addr & kRxAddrMask) == (static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(buffers_.data() + slot * buffer_bytes_)) & kRxAddrMask));
      const std::size_t part = std::min<std::size_t>(bufsize, data.size() - done);
      REQUIRE(part <= buffer_bytes_);
      std::memcpy(buffers_.data() + slot * buffer_bytes_, data.data() + done, part);
      done += part;
      d.status = 0;
      if (n == 0 && sof) d.status |= kRxSof;
      if (n + 1 == needed && eof) d.status |= kRxEof | static_cast<std::uint32_t>(length_field);
      d.addr |= kRxUsed;
      index_ = (d.addr & kRxWrap) ? 0 : index_ + 1;
    }
    return true;
  }

  void set_link(bool up) {
    if (up) {
      phy_[kPhyBmsr] |= kBmsrLinkUp;
    } else {
      phy_[kPhyBmsr] &= ~kBmsrLinkUp;
      latched_down_ = true;
    }
  }

  std::uint32_t reg(std::uint32_t offset) const { return regs_[offset / 4]; }
  void set_reg(std::uint32_t offset, std::uint32_t v) { regs_[offset / 4] = v; }
  bool phy_present = true;
  std::vector<std::uint32_t> write_log;     // offsets in write order
  std::uint32_t ncr_writes_after_bna = 0;   // NCR rewritten while the MAC had stalled
  std::vector<RxDescriptor>& ring() { return ring_; }

 private:
  const std::uint8_t* sa1() const { return reinterpret_cast<const std::uint8_t*>(&regs_[kSa1b / 4]); }

  void on_write(std::uint32_t offset, std::uint32_t value) {
    write_log.push_back(offset);
    switch (offset) {
      case kNcr:
        if (value & kNcrClrStat)
          for (std::uint32_t o = 0x100; o < kRegisterBlockBytes; o += 4) regs_[o / 4] = 0;
        if (bna_seen_ && (value & kNcrRe)) ++ncr_writes_after_bna;
        bna_seen_ = false;
        break;
      case kRsr:
        if (value & kRsrBufferNotAvailable) bna_seen_ = true;
        regs_[kRsr / 4] = 0;
        break;
      case kRxqbase: index_ = 0; break;
      case kSa1b: sa1_active_ = false; break;
      case kSa1t: sa1_active_ = true; break;
      case kMan: {
        const std::uint32_t phy = (value >> kManPhyShift) & 0x1F, r = (value >> kManRegShift) & 0x1F;
        if ((value & (3u << 28)) == kManRead) {
          std::uint16_t data = 0xFFFF;
          if (phy_present && phy == 7) {
            data = phy_[r];
            if (r == kPhyBmsr && latched_down_) {
              data &= static_cast<std::uint16_t>(~kBmsrLinkUp);
              latched_down_ = false;
            }
          }
          regs_[kMan / 4] = (value & 0xFFFF0000u) | data;
        }
        break;
      }
      default: break;
    }
  }

  std::uint32_t regs_[0x200 / 4] = {};
  std::uint16_t phy_[32] = {};
  bool latched_down_ = false;
  bool sa1_active_ = false;
  bool bna_seen_ = false;
  std::vector<RxDescriptor> ring_;
  std::vector<std::uint8_t> buffers_;
  std::uint32_t buffer_bytes_;
  std::size_t index_ = 0;
};

hal::EthConfig config() {
  hal::EthConfig c;
  std::memcpy(c.mac, kMac, 6);
  return c;
}

// A broadcast frame of `size` bytes whose payload encodes `tag`.
std::vector<std::uint8_t> frame(std::size_t size, std::uint32_t tag) {
  std::vector<std::uint8_t> f(size);
  for (std::size_t i = 0; i < size; ++i) f[i] = static_cast<std::uint8_t>(i * 7 + tag);
  std::memset(f.data(), 0xFF, std::min<std::size_t>(6, size));
  if (size >= 18) std::memcpy(f.data() + 14, &tag, 4);
  return f;
}

struct Rx {
  lxg::Status status;
  std::vector<std::uint8_t> bytes;
  std::size_t len = 0;
};

Rx receive(GemDriver& d, std::size_t cap = lxg::kMaxFrameBytes) {
  std::vector<std::uint8_t> buf(cap);
  std::size_t len = 99;
  Rx r{d.receive(lxg::MutableByteSpan(buf.data(), buf.size()), &len), {}, 0};
  r.len = len;
  if (r.status.is_ok()) r.bytes.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(len));
  return r;
}

}  // namespace

TEST_CASE("gem: init programs the MAC in the order the hardware needs", "[gem]") {
  FakeGem fake(8, 1536);
  GemDriver d;
  GemParams p = fake.params();
  p.write_usrio = true;
  p.usrio = 1;
  p.data_bus_width = 1;
  REQUIRE(d.init(p, config()).is_ok());
  CHECK(fake.reg(kSa1b) == 0x33221102u);
  CHECK(fake.reg(kSa1t) == 0x5544u);
  CHECK(fake.reg(kUsrio) == 1u);
  const std::uint32_t ncfgr = fake.reg(kNcfgr);
  CHECK(((ncfgr >> kNcfgrMdcShift) & 7u) == 3u);  // 111 MHz / 48 = 2.3 MHz <= 2.5 MHz
  CHECK(((ncfgr >> kNcfgrDbwShift) & 3u) == 1u);
  CHECK((ncfgr & kNcfgrStripFcs) != 0);
  CHECK((ncfgr & kNcfgrCopyAll) == 0);
  CHECK(((fake.reg(kDmacr) & kDmacrRxBufMask) >> kDmacrRxBufShift) == 1536u / 64u);
  CHECK((fake.reg(kDmacr) & ~kDmacrRxBufMask) == (0x00020784u & ~kDmacrRxBufMask));  // rest kept
  CHECK(fake.reg(kRxqbase) == static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(fake.ring().data())));
  CHECK((fake.reg(kNcr) & kNcrRe) != 0);
  // RXQBASE and DMACR before the write that enables RX, which is the last one.
  const auto& log = fake.write_log;
  const auto pos = [&](std::uint32_t off) { return std::find(log.rbegin(), log.rend(), off).base() - log.begin(); };
  CHECK(pos(kRxqbase) < static_cast<std::ptrdiff_t>(log.size()));
  CHECK(pos(kDmacr) < pos(kRxqbase));
  CHECK(log.back() == kNcr);
  for (std::size_t i = 0; i < 8; ++i) {
    CHECK((fake.ring()[i].addr & kRxUsed) == 0);
    CHECK(((fake.ring()[i].addr & kRxWrap) != 0) == (i == 7));
  }
  CHECK(d.link_up());
  CHECK(d.init(p, config()).code() == StatusCode::kFailedPrecondition);
}

TEST_CASE("gem: MDC divider from the bus clock stays at or under 2.5 MHz", "[gem]") {
  CHECK(mdc_divider_field(20'000'000) == 0);   // /8
  CHECK(mdc_divider_field(40'000'000) == 1);   // /16
  CHECK(mdc_divider_field(80'000'000) == 2);   // /32
  CHECK(mdc_divider_field(120'000'000) == 3);  // /48
  CHECK(mdc_divider_field(132'000'000) == 4);  // SAMA5D3 MCK: /64 = 2.06 MHz
  CHECK(mdc_divider_field(166'000'000) == 5);  // /96
  CHECK(mdc_divider_field(600'000'000) == 7);
}

TEST_CASE("gem: init refuses what the contract refuses", "[gem]") {
  FakeGem fake(8, 1536);
  GemDriver d;
  hal::EthConfig c = config();
  c.mac[0] = 0x01;  // multicast
  CHECK(d.init(fake.params(), c).code() == StatusCode::kInvalidArgument);
  std::memset(c.mac, 0, 6);
  CHECK(d.init(fake.params(), c).code() == StatusCode::kInvalidArgument);
  GemParams p = fake.params();
  p.buffer_bytes = 100;
  CHECK(d.init(p, config()).code() == StatusCode::kInvalidArgument);
  p = fake.params();
  p.ring_size = 1;
  CHECK(d.init(p, config()).code() == StatusCode::kInvalidArgument);
  fake.phy_present = false;
  const lxg::Status s = d.init(fake.params(), config());
  CHECK(s.code() == StatusCode::kUnavailable);
  CHECK(std::strstr(s.reason(), "PHY") != nullptr);
  CHECK_FALSE(d.initialised());
  fake.phy_present = true;
  fake.set_reg(kMid, 0);
  CHECK(d.init(fake.params(), config()).code() == StatusCode::kUnavailable);
  // Before init: receive and stats say so.
  std::uint8_t buf[64];
  std::size_t len = 5;
  CHECK(d.receive(lxg::MutableByteSpan(buf, sizeof buf), &len).code() == StatusCode::kFailedPrecondition);
  CHECK(len == 0);
  CHECK(d.receive(lxg::MutableByteSpan(buf, sizeof buf), nullptr).code() == StatusCode::kInvalidArgument);
  CHECK(d.stats().rx_frames == 0);
  CHECK_FALSE(d.link_up());
}

TEST_CASE("gem: frames arrive in order, padded to 60, and the ring wraps", "[gem]") {
  FakeGem fake(4, 1536);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  Rx none = receive(d);
  CHECK(none.status.code() == StatusCode::kUnavailable);
  CHECK(none.len == 0);
  for (std::uint32_t round = 0; round < 5; ++round) {  // 15 frames through 4 descriptors
    for (std::uint32_t k = 0; k < 3; ++k) REQUIRE(fake.arrive(frame(1248, round * 3 + k)));
    for (std::uint32_t k = 0; k < 3; ++k) {
      Rx r = receive(d);
      REQUIRE(r.status.is_ok());
      CHECK(r.bytes == frame(1248, round * 3 + k));
    }
  }
  REQUIRE(fake.arrive(frame(42, 99)));
  Rx small = receive(d);
  REQUIRE(small.status.is_ok());
  CHECK(small.len == 60);
  std::vector<std::uint8_t> padded = frame(42, 99);
  padded.resize(60, 0);
  CHECK(small.bytes == padded);
  // Unicast to the node is accepted once SA1 is written; to someone else it is not.
  std::vector<std::uint8_t> uni = frame(100, 5);
  std::memcpy(uni.data(), kMac, 6);
  CHECK(fake.arrive(uni));
  uni[5] ^= 1;
  CHECK_FALSE(fake.arrive(uni));
  CHECK(receive(d).status.is_ok());
  const hal::EthStats s = d.stats();
  CHECK(s.rx_frames == 17);
  CHECK(s.rx_overrun == 0);
  CHECK(fake.ring()[3].addr & kRxWrap);
}

TEST_CASE("gem: a frame split over several buffers comes out whole", "[gem]") {
  FakeGem fake(16, 128);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  for (std::uint32_t k = 0; k < 6; ++k) {  // 10 buffers each: wraps inside frames
    REQUIRE(fake.arrive(frame(1248, k)));
    Rx r = receive(d);
    REQUIRE(r.status.is_ok());
    CHECK(r.bytes == frame(1248, k));
  }
  // Half a frame in the ring: not handed out until its last buffer is there.
  FakeGem f2(16, 128);
  GemDriver d2;
  REQUIRE(d2.init(f2.params(), config()).is_ok());
  std::vector<std::uint8_t> big = frame(300, 1);
  REQUIRE(f2.place(std::vector<std::uint8_t>(big.begin(), big.begin() + 256), 0, true, false));
  CHECK(receive(d2).status.code() == StatusCode::kUnavailable);
  REQUIRE(f2.place(std::vector<std::uint8_t>(big.begin() + 256, big.end()), 300, false, true));
  Rx r = receive(d2);
  REQUIRE(r.status.is_ok());
  CHECK(r.bytes == big);
}

TEST_CASE("gem: a full ring drops frames, counts them as overrun, and recovers", "[gem]") {
  FakeGem fake(4, 1536);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  int accepted = 0;
  for (std::uint32_t k = 0; k < 7; ++k) accepted += fake.arrive(frame(1248, k));
  CHECK(accepted == 4);
  CHECK(d.stats().rx_overrun == 3);
  for (std::uint32_t k = 0; k < 4; ++k) {
    Rx r = receive(d);
    REQUIRE(r.status.is_ok());
    CHECK(r.bytes == frame(1248, k));
  }
  CHECK(fake.ncr_writes_after_bna >= 1);  // QEMU needs NCR rewritten to look at the ring again
  CHECK(d.ring_full_events() >= 1);
  REQUIRE(fake.arrive(frame(1248, 50)));
  Rx r = receive(d);
  REQUIRE(r.status.is_ok());
  CHECK(r.bytes == frame(1248, 50));
  hal::EthStats s = d.stats();
  CHECK(s.rx_frames == 5);
  CHECK(s.rx_overrun == 3);
  CHECK(d.stats().rx_overrun == 3);  // reading again does not count twice (running counters)
}

TEST_CASE("gem: statistics that clear on read are added up", "[gem]") {
  FakeGem fake(4, 1536);
  GemDriver d;
  GemParams p = fake.params();
  p.stats_clear_on_read = true;
  REQUIRE(d.init(p, config()).is_ok());
  fake.set_reg(kStatResourceErrors, 2);
  CHECK(d.stats().rx_overrun == 2);
  fake.set_reg(kStatResourceErrors, 0);  // what the silicon does after the read
  fake.set_reg(kStatOverrun, 1);
  CHECK(d.stats().rx_overrun == 3);
}

TEST_CASE("gem: oversize frames are dropped and counted, by the MAC or the driver", "[gem]") {
  FakeGem fake(8, 512);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  CHECK_FALSE(fake.arrive(frame(1600, 1)));  // over the MAC's 1536: its counter
  REQUIRE(fake.arrive(frame(1530, 2)));      // the MAC takes it, over kMaxFrameBytes: ours
  REQUIRE(fake.arrive(frame(1248, 3)));
  Rx r = receive(d);
  REQUIRE(r.status.is_ok());
  CHECK(r.bytes == frame(1248, 3));
  const hal::EthStats s = d.stats();
  CHECK(s.rx_oversize == 2);
  CHECK(s.rx_frames == 1);
}

TEST_CASE("gem: runts are dropped and counted", "[gem]") {
  FakeGem fake(8, 1536);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  REQUIRE(fake.place(frame(10, 1), 10, true));  // a length no Ethernet frame has
  fake.set_reg(kStatUndersize, 1);              // and one the MAC itself dropped
  REQUIRE(fake.arrive(frame(200, 2)));
  Rx r = receive(d);
  REQUIRE(r.status.is_ok());
  CHECK(r.bytes == frame(200, 2));
  CHECK(d.stats().rx_runt == 2);
}

TEST_CASE("gem: a frame longer than the caller's buffer is dropped with its length", "[gem]") {
  FakeGem fake(8, 256);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  REQUIRE(fake.arrive(frame(1248, 1)));
  REQUIRE(fake.arrive(frame(100, 2)));
  Rx r = receive(d, 1000);
  CHECK(r.status.code() == StatusCode::kResourceExhausted);
  CHECK(r.len == 1248);
  Rx next = receive(d, 1000);
  REQUIRE(next.status.is_ok());
  CHECK(next.bytes == frame(100, 2));
  const hal::EthStats s = d.stats();
  CHECK(s.rx_truncated == 1);
  CHECK(s.rx_frames == 1);
}

TEST_CASE("gem: fragments left by an interrupted frame are dropped and counted", "[gem]") {
  FakeGem fake(16, 128);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  std::vector<std::uint8_t> part = frame(256, 1);
  REQUIRE(fake.place(part, 0, true, false));   // start without an end...
  REQUIRE(fake.arrive(frame(300, 2)));         // ...then a new frame begins
  REQUIRE(fake.place(part, 256, false, true)); // an end without a start
  REQUIRE(fake.place(frame(200, 3), 999, true)); // length disagrees with its buffers
  REQUIRE(fake.arrive(frame(64, 4)));
  Rx a = receive(d);
  REQUIRE(a.status.is_ok());
  CHECK(a.bytes == frame(300, 2));
  Rx b = receive(d);
  REQUIRE(b.status.is_ok());
  CHECK(b.bytes == frame(64, 4));
  CHECK(receive(d).status.code() == StatusCode::kUnavailable);
  const hal::EthStats s = d.stats();
  CHECK(s.rx_overrun == 4);  // the headless start, the two buffers of the tail, the bad length
  CHECK(s.rx_frames == 2);
}

TEST_CASE("gem: link loss is reported over MDIO and frames already queued stay readable", "[gem]") {
  FakeGem fake(8, 1536);
  GemDriver d;
  REQUIRE(d.init(fake.params(), config()).is_ok());
  CHECK(d.link_up());
  REQUIRE(fake.arrive(frame(500, 1)));
  fake.set_link(false);
  CHECK_FALSE(d.link_up());
  Rx r = receive(d);
  REQUIRE(r.status.is_ok());
  CHECK(r.bytes == frame(500, 1));
  // A loss that is over by the time the node looks still shows once (BMSR latches low)...
  fake.set_link(true);
  fake.set_link(false);
  fake.set_link(true);
  CHECK(d.link_up());  // ...and the driver reads twice, so it reports the link as it is now
  fake.phy_present = false;
  CHECK_FALSE(d.link_up());  // MDIO silent: no link claimed
}

namespace {
std::size_t g_invalidated_bytes = 0;
const void* g_first_invalidated = nullptr;
}  // namespace

TEST_CASE("gem: buffers in cacheable memory are invalidated before they are read", "[gem]") {
  FakeGem fake(16, 128);
  GemDriver d;
  GemParams p = fake.params();
  g_invalidated_bytes = 0;
  g_first_invalidated = nullptr;
  p.invalidate = [](const void* q, std::size_t n) {
    if (g_first_invalidated == nullptr) g_first_invalidated = q;
    g_invalidated_bytes += n;
  };
  REQUIRE(d.init(p, config()).is_ok());
  REQUIRE(fake.arrive(frame(300, 1)));  // three buffers: 128 + 128 + 44 bytes
  Rx r = receive(d);
  REQUIRE(r.status.is_ok());
  CHECK(r.bytes == frame(300, 1));
  CHECK(g_invalidated_bytes == 300);
  CHECK(g_first_invalidated == p.buffers);
}

TEST_CASE("gem: promiscuous mode sets copy-all frames", "[gem]") {
  FakeGem fake(4, 1536);
  GemDriver d;
  hal::EthConfig c = config();
  c.promiscuous = true;
  REQUIRE(d.init(fake.params(), c).is_ok());
  CHECK((fake.reg(kNcfgr) & kNcfgrCopyAll) != 0);
  std::vector<std::uint8_t> other = frame(100, 1);
  other[0] = 0x02;
  CHECK(fake.arrive(other));
  CHECK(receive(d).status.is_ok());
}
