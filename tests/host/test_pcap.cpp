// Host input: the capture parser (classic pcap in both byte orders and both timestamp
// precisions, pcapng, raw payload files) against libpcap on the real captures and on files
// written by libpcap, truncated files at every cut, and live UDP with true datagram lengths.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pcap/pcap.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tests/support/lidar_test_data.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/udp_source.h"

using namespace lxg;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::string temp_path(const std::string& name) { return "/tmp/lxg-test-" + std::to_string(getpid()) + "-" + name; }

void write_file(const std::string& path, const Bytes& b) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  REQUIRE(f);
  if (!b.empty()) REQUIRE(std::fwrite(b.data(), 1, b.size(), f) == b.size());
  std::fclose(f);
}

struct Rec {
  Bytes data;
  std::uint64_t ts_ns;
  std::uint32_t orig;
};

std::vector<Rec> read_mine(const std::string& path, std::string* end_error = nullptr) {
  Bytes file = lxgtest::read_file(path);
  CaptureReader r;
  std::vector<Rec> out;
  if (!r.open(ByteSpan(file.data(), file.size()))) return out;
  CaptureRecord rec;
  Status s;
  while ((s = r.next(&rec))) out.push_back({Bytes(rec.data.begin(), rec.data.end()), rec.timestamp_ns, rec.original_length});
  if (end_error) *end_error = s.code() == StatusCode::kNotFound ? "" : s.reason();
  return out;
}

std::vector<Rec> read_libpcap(const std::string& path) {
  char err[PCAP_ERRBUF_SIZE];
  pcap_t* p = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  REQUIRE(p);
  std::vector<Rec> out;
  pcap_pkthdr* h;
  const u_char* d;
  while (pcap_next_ex(p, &h, &d) == 1)
    out.push_back({Bytes(d, d + h->caplen), std::uint64_t(h->ts.tv_sec) * 1000000000ull + std::uint64_t(h->ts.tv_usec), h->len});
  pcap_close(p);
  return out;
}

void same(const std::vector<Rec>& a, const std::vector<Rec>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("record " << i);
    CHECK(a[i].data == b[i].data);
    CHECK(a[i].ts_ns == b[i].ts_ns);
    CHECK(a[i].orig == b[i].orig);
  }
}

void put32(Bytes& b, std::uint32_t v, bool be) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(be ? v >> (24 - 8 * i) : v >> (8 * i)));
}
void put16(Bytes& b, std::uint16_t v, bool be) {
  b.push_back(static_cast<std::uint8_t>(be ? v >> 8 : v));
  b.push_back(static_cast<std::uint8_t>(be ? v : v >> 8));
}

// Rewrites a little-endian microsecond pcap as big-endian (optionally nanosecond).
Bytes to_big_endian(const Bytes& le, bool nano) {
  Bytes be;
  put32(be, nano ? 0xA1B23C4D : 0xA1B2C3D4, true);
  put16(be, 2, true);
  put16(be, 4, true);
  put32(be, 0, true);
  put32(be, 0, true);
  put32(be, 65535, true);
  put32(be, 1, true);
  std::size_t o = 24;
  while (o + 16 <= le.size()) {
    auto u = [&](std::size_t at) { return std::uint32_t(le[at]) | le[at + 1] << 8 | le[at + 2] << 16 | std::uint32_t(le[at + 3]) << 24; };
    const std::uint32_t incl = u(o + 8);
    put32(be, u(o), true);
    put32(be, nano ? u(o + 4) * 1000 + 7 : u(o + 4), true);
    put32(be, incl, true);
    put32(be, u(o + 12), true);
    be.insert(be.end(), le.begin() + static_cast<std::ptrdiff_t>(o + 16), le.begin() + static_cast<std::ptrdiff_t>(o + 16 + incl));
    o += 16 + incl;
  }
  return be;
}

// pcapng: SHB, IDBs (link type, tsresol), packets on interfaces.
struct NgPacket {
  std::uint32_t iface;
  std::uint64_t ticks;
  Bytes data;
  bool simple = false;
};
Bytes make_pcapng(bool be, const std::vector<std::pair<std::uint16_t, int>>& ifaces, const std::vector<NgPacket>& pkts,
                  bool extra_blocks = true) {
  Bytes f;
  auto block = [&](std::uint32_t type, const Bytes& body) {
    const std::uint32_t total = static_cast<std::uint32_t>(12 + ((body.size() + 3) & ~std::size_t{3}));
    put32(f, type, be);
    put32(f, total, be);
    f.insert(f.end(), body.begin(), body.end());
    f.insert(f.end(), (4 - body.size() % 4) % 4, 0);
    put32(f, total, be);
  };
  Bytes shb;
  put32(shb, 0x1A2B3C4D, be);
  put16(shb, 1, be);
  put16(shb, 0, be);
  put32(shb, 0xFFFFFFFF, be);
  put32(shb, 0xFFFFFFFF, be);
  block(0x0A0D0D0A, shb);
  for (auto [lt, res] : ifaces) {
    Bytes idb;
    put16(idb, lt, be);
    put16(idb, 0, be);
    put32(idb, 0, be);
    if (res >= 0) {
      put16(idb, 9, be);
      put16(idb, 1, be);
      idb.insert(idb.end(), {static_cast<std::uint8_t>(res), 0, 0, 0});
    }
    put16(idb, 0, be);
    put16(idb, 0, be);
    block(1, idb);
  }
  if (extra_blocks) block(5, Bytes(20, 0));  // an interface statistics block: skipped
  for (const auto& p : pkts) {
    Bytes b;
    if (p.simple) {
      put32(b, static_cast<std::uint32_t>(p.data.size()), be);
      b.insert(b.end(), p.data.begin(), p.data.end());
      block(3, b);
      continue;
    }
    put32(b, p.iface, be);
    put32(b, static_cast<std::uint32_t>(p.ticks >> 32), be);
    put32(b, static_cast<std::uint32_t>(p.ticks), be);
    put32(b, static_cast<std::uint32_t>(p.data.size()), be);
    put32(b, static_cast<std::uint32_t>(p.data.size() + 10), be);  // "snapped" by 10 bytes
    b.insert(b.end(), p.data.begin(), p.data.end());
    block(6, b);
  }
  return f;
}

}  // namespace

TEST_CASE("pcap: the real captures read exactly as libpcap reads them") {
  for (const std::string& path : {lxgtest::kVeloview, lxgtest::kMrpt, lxgtest::kRustExample, lxgtest::kRustVlp16, lxgtest::kNebula,
                                  lxgtest::kGoPcap, lxgtest::kHdl32eMrpt, lxgtest::kHdl32eRust, lxgtest::kVlp32c}) {
    INFO(path);
    std::string end;
    const auto mine = read_mine(path, &end);
    CHECK(end.empty());
    same(mine, read_libpcap(path));
  }
  CHECK(read_mine(lxgtest::kVeloview).size() == 1902 + 367);
}

TEST_CASE("pcap: big-endian and nanosecond classic pcap") {
  const Bytes le = lxgtest::read_file(lxgtest::kMrpt);
  const auto ref = read_mine(lxgtest::kMrpt);
  for (bool nano : {false, true}) {
    const std::string path = temp_path(nano ? "be-ns.pcap" : "be-us.pcap");
    write_file(path, to_big_endian(le, nano));
    const auto got = read_mine(path);
    REQUIRE(got.size() == ref.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      CHECK(got[i].data == ref[i].data);
      CHECK(got[i].ts_ns == (nano ? ref[i].ts_ns + 7 : ref[i].ts_ns));
    }
    same(got, read_libpcap(path));
    std::remove(path.c_str());
  }
}

TEST_CASE("pcap: a nanosecond pcap written by libpcap") {
  const std::string path = temp_path("libpcap-ns.pcap");
  pcap_t* dead = pcap_open_dead_with_tstamp_precision(DLT_EN10MB, 65535, PCAP_TSTAMP_PRECISION_NANO);
  pcap_dumper_t* d = pcap_dump_open(dead, path.c_str());
  REQUIRE(d);
  const auto frames = read_mine(lxgtest::kRustExample);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    pcap_pkthdr h{};
    h.ts.tv_sec = 1700000000 + static_cast<long>(i);
    h.ts.tv_usec = static_cast<long>(123456789 - i);  // nanoseconds in a nano dump
    h.caplen = h.len = static_cast<bpf_u_int32>(frames[i].data.size());
    pcap_dump(reinterpret_cast<u_char*>(d), &h, frames[i].data.data());
  }
  pcap_dump_close(d);
  pcap_close(dead);
  const auto got = read_mine(path);
  REQUIRE(got.size() == frames.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    CHECK(got[i].data == frames[i].data);
    CHECK(got[i].ts_ns == (1700000000ull + i) * 1000000000ull + 123456789 - i);
  }
  std::remove(path.c_str());
}

TEST_CASE("pcapng: sections in both byte orders, tsresol, SPB, other link types and blocks") {
  const auto frames = read_mine(lxgtest::kRustExample);
  for (bool be : {false, true}) {
    INFO((be ? "big" : "little") << "-endian");
    // Interface 0: Ethernet in ns; 1: Ethernet default (us); 2: raw IP (101), skipped.
    std::vector<NgPacket> pk;
    for (std::size_t i = 0; i < 12; ++i) pk.push_back({static_cast<std::uint32_t>(i % 3), 1000000000ull * i + 5, frames[i].data});
    pk.push_back({0, 0, frames[12].data, true});
    pk.push_back({7, 0, frames[13].data});  // no such interface
    const std::string path = temp_path(be ? "be.pcapng" : "le.pcapng");
    write_file(path, make_pcapng(be, {{1, 9}, {1, -1}, {101, 6}}, pk));
    Bytes file = lxgtest::read_file(path);
    CaptureReader r;
    REQUIRE(r.open(ByteSpan(file.data(), file.size())));
    CHECK(r.format() == CaptureFormat::kPcapNg);
    CaptureRecord rec;
    std::vector<CaptureRecord> got;
    while (r.next(&rec)) got.push_back(rec);
    REQUIRE(got.size() == 9);  // 8 Ethernet EPBs + the SPB
    std::size_t k = 0;
    for (std::size_t i = 0; i < 12; ++i) {
      if (i % 3 == 2) continue;
      CHECK(Bytes(got[k].data.begin(), got[k].data.end()) == frames[i].data);
      CHECK(got[k].snapped);
      CHECK(got[k].original_length == frames[i].data.size() + 10);
      const std::uint64_t ticks = 1000000000ull * i + 5;
      CHECK(got[k].timestamp_ns == (i % 3 == 0 ? ticks : ticks * 1000));
      ++k;
    }
    CHECK(Bytes(got[8].data.begin(), got[8].data.end()) == frames[12].data);
    CHECK(r.dropped()[CaptureDrop::kNotEthernet] == 4);
    CHECK(r.dropped()[CaptureDrop::kUnknownInterface] == 1);
    CHECK(r.dropped()[CaptureDrop::kSkippedBlocks] == 1);
    std::remove(path.c_str());
  }
  // libpcap agrees on a single-link-type pcapng (microsecond interface).
  std::vector<NgPacket> pk;
  for (std::size_t i = 0; i < 20; ++i) pk.push_back({0, 1700000000000000ull + i * 1327, frames[i].data});
  const std::string path = temp_path("single.pcapng");
  write_file(path, make_pcapng(false, {{1, -1}}, pk, false));
  same(read_mine(path), read_libpcap(path));
  std::remove(path.c_str());
}

TEST_CASE("pcapng: timestamp resolutions") {
  CHECK(pcapng_timestamp_ns(5, 6) == 5000);
  CHECK(pcapng_timestamp_ns(5, 9) == 5);
  CHECK(pcapng_timestamp_ns(5000, 12) == 5);
  CHECK(pcapng_timestamp_ns(3, 0) == 3000000000ull);
  CHECK(pcapng_timestamp_ns(1ull << 30, 0x80 | 30) == 1000000000ull);
  CHECK(pcapng_timestamp_ns((3ull << 40) + (1ull << 39), 0x80 | 40) == 3500000000ull);
}

TEST_CASE("pcap: truncated files at every cut end cleanly with the reason, never read past") {
  const auto frames = read_mine(lxgtest::kMrpt);
  const Bytes pcap = lxgtest::make_pcap({frames[0].data, frames[1].data, frames[2].data});
  const Bytes ng = make_pcapng(false, {{1, -1}}, {{0, 1, frames[0].data}, {0, 2, frames[1].data}}, false);
  for (const Bytes* whole : {&pcap, &ng}) {
    for (std::size_t n = 0; n <= whole->size(); ++n) {
      Bytes cut(whole->begin(), whole->begin() + static_cast<std::ptrdiff_t>(n));  // exact size: ASan sees overreads
      CaptureReader r;
      if (!r.open(ByteSpan(cut.data(), cut.size()))) continue;  // header cut: open() says so
      CaptureRecord rec;
      std::size_t got = 0;
      Status s;
      while ((s = r.next(&rec))) {
        ++got;
        CHECK(rec.data.data() + rec.data.size() <= cut.data() + cut.size());
      }
      const bool at_boundary = s.code() == StatusCode::kNotFound;
      if (!at_boundary) {
        CHECK(s.code() == StatusCode::kDataLoss);
        CHECK(r.dropped()[CaptureDrop::kTruncatedRecord] == 1);
      }
      CHECK(got <= 3);
      CHECK_FALSE(r.next(&rec));  // stays at the end
    }
  }
}

TEST_CASE("capture files: missing, wrong, empty, raw payload files") {
  tools::CaptureFile f;
  std::string err;
  CHECK_FALSE(f.open("/nonexistent/x.pcap", &err));
  CHECK(err.find("/nonexistent/x.pcap: cannot open") == 0);
  CHECK_FALSE(f.open("../shared/data/README.md", &err));
  CHECK(err.find("not a pcap or pcapng file") != std::string::npos);
  CHECK_FALSE(f.open("/tmp", &err));
  CHECK(err.find("not a regular file") != std::string::npos);
  const std::string empty = temp_path("empty.pcap");
  write_file(empty, {});
  CHECK_FALSE(f.open(empty, &err));
  CHECK(err.find("too short") != std::string::npos);
  std::remove(empty.c_str());
  Bytes raw(1206 * 3 + 5, 0x11);
  const std::string rawp = temp_path("raw.bin");
  write_file(rawp, raw);
  REQUIRE(f.open(rawp, &err, 1206));
  UdpDatagram d;
  NetConfig cfg;
  int n = 0;
  while (f.next_datagram(cfg, &d)) {
    CHECK(d.payload.size() == 1206);
    ++n;
  }
  CHECK(n == 3);
  CHECK(f.end_error().find("raw file ends inside a record") != std::string::npos);
  std::remove(rawp.c_str());
  REQUIRE(f.open(lxgtest::kGoRecording, &err, 1206));
  n = 0;
  while (f.next_datagram(cfg, &d)) ++n;
  CHECK(n == 1000);
  CHECK(f.end_error().empty());
  // A capture read through net with the default source filter: MRPT's sensor is 10.0.0.100.
  REQUIRE(f.open(lxgtest::kMrpt, &err));
  n = 0;
  while (f.next_datagram(cfg, &d)) ++n;
  CHECK(n == 0);
  CHECK(f.net_counters().dropped[NetDrop::kWrongSource] == 350);
}

TEST_CASE("udp: true datagram lengths; oversized datagrams flagged, never truncated") {
  tools::UdpSource src;
  std::string err;
  REQUIRE(src.open(0, &err, "127.0.0.1"));
  REQUIRE(src.port() != 0);
  if (geteuid() == 0) CHECK(src.receive_buffer_bytes() >= (8 << 20));
  else CHECK(src.receive_buffer_bytes() > 100000);
  const int tx = socket(AF_INET, SOCK_DGRAM, 0);
  REQUIRE(tx >= 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(src.port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const std::size_t sizes[] = {0, 512, 1205, 1206, 1207, 2048, 2049, 9000, 65507};
  for (std::size_t n : sizes) {
    Bytes b(n);
    for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(i * 7 + n);
    REQUIRE(sendto(tx, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) == static_cast<ssize_t>(n));
  }
  for (std::size_t n : sizes) {
    INFO("datagram of " << n);
    tools::ReceivedDatagram d;
    REQUIRE(src.receive(&d, 2000, &err) == 1);
    CHECK(d.true_length == n);
    CHECK(d.oversized == (n > tools::UdpSource::kBufferBytes));
    CHECK(d.source_ip == 0x7F000001);
    if (!d.oversized) {
      REQUIRE(d.payload.size() == n);
      bool ok = true;
      for (std::size_t i = 0; i < n; ++i) ok = ok && d.payload[i] == static_cast<std::uint8_t>(i * 7 + n);
      CHECK(ok);
    } else {
      CHECK(d.payload.empty());
    }
  }
  CHECK(src.oversized() == 3);
  tools::ReceivedDatagram d;
  CHECK(src.receive(&d, 10, &err) == 0);  // timeout
  close(tx);
  tools::UdpSource clash;
  CHECK_FALSE(clash.open(1, &err, "not-an-ip"));
  CHECK(err.find("not an IPv4 address") != std::string::npos);
}
