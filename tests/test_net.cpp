// net: every check of Ethernet/802.1Q/IPv4/UDP, each rejection counted under its own name, the
// lidar filter, the VLP-16 position-length quirk, real captures, and hostile bytes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <random>
#include <set>
#include <string>

#include "lxguard/base/fixed.h"
#include "lxguard/ingest/net.h"
#include "tests/support/lidar_test_data.h"

using namespace lxg;
using lxgtest::FrameSpec;
using lxgtest::make_frame;

namespace {

std::vector<std::uint8_t> payload(std::size_t n, std::uint8_t seed = 7) {
  std::vector<std::uint8_t> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(seed + i * 13);
  return p;
}

struct Outcome {
  bool ok;
  NetCounters c;
  UdpDatagram d;
};

Outcome parse(const std::vector<std::uint8_t>& f, NetConfig cfg = {}) {
  Outcome o{};
  o.ok = parse_frame(ByteSpan(f.data(), f.size()), cfg, &o.c, &o.d).is_ok();
  return o;
}

// Recomputes the IPv4 header checksum after a test edits the header.
void fix_ip_checksum(std::vector<std::uint8_t>& f, std::size_t ip = 14) {
  const std::size_t ihl = (f[ip] & 15) * 4;
  f[ip + 10] = f[ip + 11] = 0;
  const std::uint16_t ck = lxgtest::inet_checksum(f, ip, ihl);
  f[ip + 10] = static_cast<std::uint8_t>(ck >> 8);
  f[ip + 11] = static_cast<std::uint8_t>(ck);
}

}  // namespace

TEST_CASE("net: a good data frame yields the payload, addresses and ports") {
  const auto p = payload(1206);
  const auto f = make_frame(p);
  auto o = parse(f);
  REQUIRE(o.ok);
  CHECK(o.d.kind == PayloadKind::kData);
  CHECK(o.d.payload.size() == 1206);
  CHECK(std::memcmp(o.d.payload.data(), p.data(), 1206) == 0);
  CHECK(o.d.payload.data() == f.data() + 42);  // a view into the frame, no copy
  CHECK(o.d.source_ip == 0xC0A801C9);
  CHECK(o.d.destination_ip == 0xFFFFFFFF);
  CHECK(o.d.source_port == 2368);
  CHECK(o.d.destination_port == 2368);
  CHECK(o.c.frames == 1);
  CHECK(o.c.data_datagrams == 1);
  CHECK(o.c.dropped.total() == 0);
}

TEST_CASE("net: position port, VLAN tag, IP options, padding and UDP checksums") {
  FrameSpec pos;
  pos.dst_port = 8308;
  auto o = parse(make_frame(payload(512), pos));
  REQUIRE(o.ok);
  CHECK(o.d.kind == PayloadKind::kPosition);
  CHECK(o.c.position_datagrams == 1);

  FrameSpec vlan;
  vlan.vlan = true;
  o = parse(make_frame(payload(1206), vlan));
  REQUIRE(o.ok);
  CHECK(o.d.payload.size() == 1206);

  FrameSpec opts;
  opts.ip_options = 8;
  o = parse(make_frame(payload(100), opts));
  REQUIRE(o.ok);
  CHECK(o.d.payload.size() == 100);

  FrameSpec pad;  // short frames are padded to 60 bytes on the wire; IP length rules
  pad.padding = 30;
  o = parse(make_frame(payload(4), pad));
  REQUIRE(o.ok);
  CHECK(o.d.payload.size() == 4);

  FrameSpec ck;
  ck.udp_checksum = true;
  for (std::size_t n : {0u, 1u, 511u, 512u, 1206u}) {  // odd lengths exercise the pad byte
    auto f = make_frame(payload(n, static_cast<std::uint8_t>(n)), ck);
    CHECK(parse(f).ok);
    f[f.size() - 1] ^= 0x01;  // last payload byte (n = 0: the checksum field itself)
    auto bad = parse(f);
    CHECK_FALSE(bad.ok);
    CHECK(bad.c.dropped[NetDrop::kBadUdpChecksum] == 1);
  }
}

TEST_CASE("net: every rejection reason is counted by name") {
  const auto good = make_frame(payload(1206));
  auto expect = [](const std::vector<std::uint8_t>& f, NetDrop reason, NetConfig cfg = {}) {
    auto o = parse(f, cfg);
    INFO("expected " << kNetDropNames[static_cast<int>(reason)]);
    CHECK_FALSE(o.ok);
    CHECK(o.c.dropped[reason] == 1);
    CHECK(o.c.dropped.total() == 1);
    CHECK(o.c.data_datagrams + o.c.position_datagrams == 0);
  };
  auto f = good;
  f[12] = 0x08, f[13] = 0x06;  // ARP
  expect(f, NetDrop::kNotIpv4);
  f = good;
  f[12] = 0x86, f[13] = 0xDD;  // IPv6
  expect(f, NetDrop::kNotIpv4);
  FrameSpec vlan;
  vlan.vlan = true;
  f = make_frame(payload(64), vlan);
  f[16] = 0x81, f[17] = 0x00;  // QinQ: a second tag
  expect(f, NetDrop::kNotIpv4);
  f = good;
  f[14] = 0x65;  // version 6
  fix_ip_checksum(f);
  expect(f, NetDrop::kBadIpVersion);
  f = good;
  f[14] = 0x44;  // IHL 4 words
  expect(f, NetDrop::kBadIpHeaderLength);
  f = good;
  f[16] = 0, f[17] = 19;  // total length < header
  fix_ip_checksum(f);
  expect(f, NetDrop::kBadIpTotalLength);
  f = good;
  f[24] ^= 0x40;  // checksum bit flipped
  expect(f, NetDrop::kBadIpChecksum);
  f = good;
  f[26] ^= 0x01;  // source address changed, checksum now wrong
  expect(f, NetDrop::kBadIpChecksum);
  f = good;
  f[20] = 0x20, f[21] = 0x00;  // more fragments
  fix_ip_checksum(f);
  expect(f, NetDrop::kFragment);
  f = good;
  f[20] = 0x00, f[21] = 0x10;  // offset 128 bytes, last fragment
  fix_ip_checksum(f);
  expect(f, NetDrop::kFragment);
  f = good;
  f[23] = 6;  // TCP
  fix_ip_checksum(f);
  expect(f, NetDrop::kNotUdp);
  f = good;
  f[38] = 0x04, f[39] = 0xBD;  // UDP length 1213 != 1214
  expect(f, NetDrop::kBadUdpLength);
  f = good;
  f[38] = 0, f[39] = 7;  // UDP length below its header
  expect(f, NetDrop::kBadUdpLength);
  f = good;
  f[41] = 0x01;  // non-zero, wrong checksum
  expect(f, NetDrop::kBadUdpChecksum);
  FrameSpec port;
  port.dst_port = 2369;
  expect(make_frame(payload(1206), port), NetDrop::kWrongPort);
  FrameSpec src;
  src.src_ip = 0x0A000064;  // 10.0.0.100 (the MRPT sensor)
  expect(make_frame(payload(1206), src), NetDrop::kWrongSource);
  NetConfig any;
  any.source_ip = 0;
  CHECK(parse(make_frame(payload(1206), src), any).ok);
  NetConfig custom;
  custom.source_ip = 0x0A000064;
  custom.data_port = 2370;
  FrameSpec s2 = src;
  s2.dst_port = 2370;
  CHECK(parse(make_frame(payload(1206), s2), custom).ok);
  FrameSpec s3;  // the configured port from the default address
  s3.dst_port = 2370;
  expect(make_frame(payload(1206), s3), NetDrop::kWrongSource, custom);
}

TEST_CASE("net: every truncation of a frame is rejected as truncated, never read past") {
  for (bool vlan : {false, true}) {
    FrameSpec s;
    s.vlan = vlan;
    const auto f = make_frame(payload(1206), s);
    for (std::size_t n = 0; n < f.size(); ++n) {
      // An exact-size heap copy, so ASan sees any read past n.
      std::vector<std::uint8_t> cut(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(n));
      NetCounters c;
      UdpDatagram d;
      const Status st = parse_frame(ByteSpan(cut.data(), cut.size()), NetConfig{}, &c, &d);
      CHECK_FALSE(st.is_ok());
      CHECK(c.dropped[NetDrop::kTruncated] == 1);
    }
  }
}

TEST_CASE("net: the VLP-16 position-packet length quirk is accepted narrowly") {
  // Real VLP-16 firmware sends position packets with IPv4 total length 1234 in a 554-byte frame
  // (veloview and rust-lidar-utils captures).
  FrameSpec pos;
  pos.dst_port = 8308;
  auto f = make_frame(payload(512), pos);
  f[16] = 0x04, f[17] = 0xD2;  // 1234
  fix_ip_checksum(f);
  auto o = parse(f);
  REQUIRE(o.ok);
  CHECK(o.d.payload.size() == 512);
  CHECK(o.c.position_length_quirks == 1);
  // The same on the data port is a truncated frame.
  auto g = make_frame(payload(512));
  g[16] = 0x04, g[17] = 0xD2;
  fix_ip_checksum(g);
  CHECK(parse(g).c.dropped[NetDrop::kTruncated] == 1);
  // And a position datagram whose own UDP length also overruns the frame is truncated.
  auto h = f;
  h.resize(h.size() - 1);
  CHECK(parse(h).c.dropped[NetDrop::kTruncated] == 1);
}

TEST_CASE("net: counters iterate with their names") {
  NetCounters c;
  c.dropped.add(NetDrop::kFragment, 3);
  std::set<std::string> names;
  std::uint32_t fragment = 0;
  c.for_each([&](const char* name, std::uint32_t v) {
    names.insert(name);
    if (std::string(name) == "fragment") fragment = v;
  });
  CHECK(names.size() == 4 + static_cast<std::size_t>(NetDrop::kCount));
  CHECK(names.count("truncated"));
  CHECK(names.count("bad_udp_checksum"));
  CHECK(names.count("wrong_source"));
  CHECK(fragment == 3);
}

TEST_CASE("net: parse_ipv4") {
  std::uint32_t a = 0;
  CHECK(parse_ipv4("192.168.1.201", &a));
  CHECK(a == 0xC0A801C9);
  CHECK(parse_ipv4("0.0.0.0", &a));
  CHECK(a == 0);
  for (const char* bad : {"", "1.2.3", "1.2.3.4.5", "256.1.1.1", "1.2.3.4 ", "a.b.c.d", "1..2.3", "1234.1.1.1"})
    CHECK_FALSE(parse_ipv4(bad, &a));
  CHECK_FALSE(parse_ipv4(nullptr, &a));
}

namespace {

// RFC 1071 as written: big-endian 16-bit words added one at a time, the carries folded at the end.
std::uint32_t rfc1071_sum(std::uint32_t start, const std::uint8_t* p, std::size_t n) {
  std::uint64_t s = start;
  for (std::size_t i = 0; i < n; i += 2) s += (std::uint32_t(p[i]) << 8) | (i + 1 < n ? p[i + 1] : 0u);
  while (s >> 16) s = (s & 0xFFFF) + (s >> 16);
  return static_cast<std::uint32_t>(s);
}

}  // namespace

TEST_CASE("net: the word-at-a-time sum equals RFC 1071 on every length, offset and start sum") {
  std::mt19937 rng(1071);
  std::vector<std::uint8_t> buf(1500 + 16);
  std::uint32_t cases = 0;
  for (std::size_t n = 0; n <= 1500; ++n) {
    for (std::size_t off = 0; off < 8; ++off) {  // every alignment of the start, odd ones too
      for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
      const std::uint8_t* p = buf.data() + off;
      const std::uint32_t start = (off & 1) ? static_cast<std::uint32_t>(rng()) : rng() % 0x20000u;
      const std::uint32_t got = ones_complement_add(start, ByteSpan(p, n));
      INFO("n " << n << " offset " << off << " start " << start);
      // The same ones'-complement value: the same checksum, and the same folded sum (0 and 0xFFFF
      // are distinct here: only a zero start over zero bytes gives 0).
      REQUIRE(ones_complement_finish(got) == static_cast<std::uint16_t>(~rfc1071_sum(start, p, n)));
      // Sums chain: a split at an even length gives the sum of the whole.
      const std::size_t cut = (n / 2) & ~std::size_t{1};
      const std::uint32_t chained = ones_complement_add(ones_complement_add(start, ByteSpan(p, cut)),
                                                        ByteSpan(p + cut, n - cut));
      REQUIRE(ones_complement_finish(chained) == ones_complement_finish(got));
      ++cases;
    }
  }
  CHECK(cases == 1501 * 8);
  // Extremes: all ones (a carry out of every word), all zeros (0 stays 0, not 0xFFFF).
  for (const std::uint8_t fill : {std::uint8_t{0xFF}, std::uint8_t{0x00}}) {
    std::fill(buf.begin(), buf.end(), fill);
    for (std::size_t n = 0; n <= 1500; n += 7) {
      for (std::size_t off = 0; off < 4; ++off) {
        INFO("fill " << int(fill) << " n " << n << " offset " << off);
        const std::uint32_t got = ones_complement_add(0, ByteSpan(buf.data() + off, n));
        REQUIRE(ones_complement_finish(got) == static_cast<std::uint16_t>(~rfc1071_sum(0, buf.data() + off, n)));
        if (fill == 0) REQUIRE(got == 0);
      }
    }
  }
  CHECK(ones_complement_add(0xFFFFFFFFu, ByteSpan(buf.data(), 0)) == 0xFFFFFFFFu);
}

TEST_CASE("net: every real frame's checksums agree with RFC 1071 at any buffer alignment") {
  // Each capture's frames, copied to every offset 0..3 of a buffer, must give parse_frame's
  // verdict the reference's: both checksums right (every real frame), and a flipped payload bit
  // caught when the frame carries a UDP checksum (mrpt's position packets do).
  std::uint32_t udp_checked = 0, frames = 0;
  for (const std::string& path : {lxgtest::kVeloview, lxgtest::kMrpt, lxgtest::kNebula, lxgtest::kGoPcap,
                                  lxgtest::kRustVlp16}) {
    INFO(path);
    const auto bytes = lxgtest::read_file(path);
    CaptureReader r;
    REQUIRE(r.open(ByteSpan(bytes.data(), bytes.size())));
    CaptureRecord rec;
    std::vector<std::uint8_t> buf;
    while (r.next(&rec)) {
      const std::size_t n = rec.data.size();
      if (n < 42 || rec.data[12] != 0x08 || rec.data[13] != 0x00 || rec.data[14] != 0x45) continue;
      const std::uint8_t* h = rec.data.data() + 14;
      REQUIRE(rfc1071_sum(0, h, 20) == 0xFFFF);
      const std::size_t ulen = load_be16(h + 24);
      const bool has_udp_sum = load_be16(h + 26) != 0;
      REQUIRE(ulen > 8);
      if (has_udp_sum) {
        const std::uint32_t pseudo = rfc1071_sum(17 + static_cast<std::uint32_t>(ulen), h + 12, 8);
        REQUIRE(rfc1071_sum(pseudo, h + 20, ulen) == 0xFFFF);
      }
      for (std::size_t off = 0; off < 4; ++off) {
        buf.assign(off, 0);
        buf.insert(buf.end(), rec.data.begin(), rec.data.end());
        NetConfig cfg;
        cfg.source_ip = 0;
        NetCounters c;
        UdpDatagram d;
        CHECK(parse_frame(ByteSpan(buf.data() + off, n), cfg, &c, &d).is_ok());
        if (has_udp_sum) {
          buf[off + 42 + (ulen - 8) / 2] ^= 0x10;
          CHECK_FALSE(parse_frame(ByteSpan(buf.data() + off, n), cfg, &c, &d).is_ok());
          CHECK(c.dropped[NetDrop::kBadUdpChecksum] == 1);
          ++udp_checked;
        }
      }
      ++frames;
    }
  }
  CHECK(frames == 2269 + 350 + 603 + 1000 + 100);
  CHECK(udp_checked == 57 * 4);
}

TEST_CASE("net: the real captures pass every check") {
  struct Case {
    std::string path;
    std::uint32_t data, position, quirks;
  };
  // Counts from ../shared/data/README.md.
  const Case cases[] = {{lxgtest::kVeloview, 1902, 367, 367}, {lxgtest::kMrpt, 293, 57, 0},
                        {lxgtest::kRustExample, 84, 0, 0},    {lxgtest::kRustVlp16, 84, 16, 16},
                        {lxgtest::kNebula, 603, 0, 0},        {lxgtest::kGoPcap, 1000, 0, 0}};
  for (const auto& c : cases) {
    INFO(c.path);
    NetCounters n;
    lxgtest::datagrams(c.path, &n);
    CHECK(n.data_datagrams == c.data);
    CHECK(n.position_datagrams == c.position);
    CHECK(n.position_length_quirks == c.quirks);
    CHECK(n.dropped.total() == 0);
  }
}

TEST_CASE("net: random and mutated frames are counted, never crash") {
  std::mt19937 rng(12345);
  NetCounters c;
  const auto good = make_frame(payload(1206));
  std::uint32_t ok = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<std::uint8_t> f;
    if (i % 2) {
      f.resize(rng() % 1600);
      for (auto& b : f) b = static_cast<std::uint8_t>(rng());
      if (f.size() > 14 && i % 4 == 1) f[12] = 0x08, f[13] = 0x00;  // reach the IPv4 checks
    } else {
      f = good;
      for (int k = 0; k < 3; ++k) f[rng() % f.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      if (i % 6 == 0) f.resize(rng() % f.size());
    }
    UdpDatagram d;
    if (parse_frame(ByteSpan(f.data(), f.size()), NetConfig{}, &c, &d)) {
      ++ok;
      CHECK(d.payload.data() >= f.data());
      CHECK(d.payload.data() + d.payload.size() <= f.data() + f.size());
    }
  }
  CHECK(c.frames == 20000);
  CHECK(c.data_datagrams + c.position_datagrams == ok);
  CHECK(ok + c.dropped.total() == 20000);
}
