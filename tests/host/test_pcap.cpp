// Host input: the capture parser against libpcap (the real captures, files written by libpcap,
// our byte-order and pcapng writers), capture files with their error messages, and live UDP with
// true datagram lengths. The portable parser tests are in tests/test_capture.cpp.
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

#include "tests/support/capture_files.h"
#include "tests/support/lidar_test_data.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/udp_source.h"

using namespace lxg;
using namespace lxgtest;

namespace {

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

TEST_CASE("pcap: libpcap reads our big-endian and nanosecond rewrites the same way") {
  const Bytes le = lxgtest::read_file(lxgtest::kMrpt);
  for (bool nano : {false, true}) {
    const std::string path = temp_path(nano ? "be-ns.pcap" : "be-us.pcap");
    write_file(path, to_big_endian(le, nano));
    same(read_mine(path), read_libpcap(path));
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

TEST_CASE("pcapng: libpcap agrees on a single-link-type pcapng") {
  const auto frames = read_mine(lxgtest::kRustExample);
  // libpcap agrees on a single-link-type pcapng (microsecond interface).
  std::vector<NgPacket> pk;
  for (std::size_t i = 0; i < 20; ++i) pk.push_back({0, 1700000000000000ull + i * 1327, frames[i].data});
  const std::string path = temp_path("single.pcapng");
  write_file(path, make_pcapng(false, {{1, -1}}, pk, false));
  same(read_mine(path), read_libpcap(path));
  std::remove(path.c_str());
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
