// Test support (not a test file): reading the real captures under ../shared/data without
// libpcap, and building Ethernet/IPv4/UDP frames with checksums computed independently of
// src/ingest/net.cpp. Header-only; used by the portable tests and the fuzz seed corpus writer.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "lxguard/ingest/capture.h"
#include "lxguard/ingest/net.h"

namespace lxgtest {

inline const std::string kData = "../shared/data/";
inline const std::string kVeloview = kData + "vlp16/veloview/vlp-16-test-90deg-1-50-frames.pcap";
inline const std::string kMrpt = kData + "vlp16/mrpt/sample_velodyne_vlp16_gps.pcap";
inline const std::string kRustExample = kData + "vlp16/rust-lidar-utils/velodyne_example.pcap";
inline const std::string kRustVlp16 = kData + "vlp16/rust-lidar-utils/velodyne_vlp16.pcap";
inline const std::string kNebula = kData + "vlp16/nebula/nebula_vlp16_1673400471837873222_DERIVED.pcap";
inline const std::string kGoPcap = kData + "vlp16/vlp16-go/vlp16-go_recording_DERIVED.pcap";
inline const std::string kGoRecording = kData + "vlp16/vlp16-go/recording.bin";
inline const std::string kGoPacket = kData + "vlp16/vlp16-go/packet.bin";
inline const std::string kHdl32eMrpt = kData + "not-vlp16/hdl32e-mrpt.pcap";
inline const std::string kHdl32eRust = kData + "not-vlp16/hdl32e-rust-lidar-utils.pcap";
inline const std::string kVlp32c = kData + "not-vlp16/vlp32c-nebula_DERIVED.pcap";

inline std::vector<std::uint8_t> read_file(const std::string& path) {
  std::vector<std::uint8_t> out;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return out;
  std::uint8_t buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.insert(out.end(), buf, buf + n);
  std::fclose(f);
  return out;
}

struct Datagram {
  lxg::PayloadKind kind;
  std::vector<std::uint8_t> payload;
};

// Every lidar datagram of a capture (any source, ports 2368/8308), in file order.
inline std::vector<Datagram> datagrams(const std::string& path, lxg::NetCounters* counters = nullptr) {
  static std::vector<std::uint8_t> keep;  // the last file stays alive for the spans below
  keep = read_file(path);
  std::vector<Datagram> out;
  lxg::CaptureReader r;
  if (!r.open(lxg::ByteSpan(keep.data(), keep.size()))) return out;
  lxg::NetConfig cfg;
  cfg.source_ip = 0;
  lxg::NetCounters local;
  lxg::NetCounters* c = counters ? counters : &local;
  lxg::CaptureRecord rec;
  while (r.next(&rec)) {
    lxg::UdpDatagram d;
    if (lxg::parse_frame(rec.data, cfg, c, &d)) out.push_back({d.kind, std::vector<std::uint8_t>(d.payload.begin(), d.payload.end())});
  }
  return out;
}

inline std::vector<std::vector<std::uint8_t>> data_payloads(const std::string& path) {
  std::vector<std::vector<std::uint8_t>> out;
  for (auto& d : datagrams(path))
    if (d.kind == lxg::PayloadKind::kData) out.push_back(std::move(d.payload));
  return out;
}

// RFC 1071 checksum written out independently of net.cpp: sum of 16-bit big-endian words.
inline std::uint16_t inet_checksum(const std::vector<std::uint8_t>& b, std::size_t off, std::size_t len,
                                   std::uint32_t start = 0) {
  std::uint64_t s = start;
  for (std::size_t i = 0; i < len; i += 2) s += (std::uint32_t(b[off + i]) << 8) | (i + 1 < len ? b[off + i + 1] : 0);
  while (s >> 16) s = (s & 0xFFFF) + (s >> 16);
  return static_cast<std::uint16_t>(~s & 0xFFFF);
}

struct FrameSpec {
  std::uint32_t src_ip = 0xC0A801C9, dst_ip = 0xFFFFFFFF;
  std::uint16_t src_port = 2368, dst_port = 2368;
  bool vlan = false;
  bool udp_checksum = false;  // compute a non-zero UDP checksum
  std::size_t ip_options = 0;  // bytes of IP options (multiple of 4)
  std::size_t padding = 0;     // Ethernet padding after the datagram
};

// Ethernet II [+ 802.1Q] + IPv4 + UDP around `payload`, checksums right.
inline std::vector<std::uint8_t> make_frame(const std::vector<std::uint8_t>& payload, const FrameSpec& s = {}) {
  std::vector<std::uint8_t> f = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x60, 0x76, 0x88, 0x00, 0x00, 0x01};
  if (s.vlan) f.insert(f.end(), {0x81, 0x00, 0x00, 0x05});
  f.insert(f.end(), {0x08, 0x00});
  const std::size_t ip = f.size(), ihl = 20 + s.ip_options;
  const std::size_t total = ihl + 8 + payload.size();
  f.push_back(static_cast<std::uint8_t>(0x40 | (ihl / 4)));
  f.push_back(0);
  f.push_back(static_cast<std::uint8_t>(total >> 8));
  f.push_back(static_cast<std::uint8_t>(total));
  f.insert(f.end(), {0x00, 0x00, 0x40, 0x00, 0xFF, 0x11, 0x00, 0x00});
  for (int i = 3; i >= 0; --i) f.push_back(static_cast<std::uint8_t>(s.src_ip >> (8 * i)));
  for (int i = 3; i >= 0; --i) f.push_back(static_cast<std::uint8_t>(s.dst_ip >> (8 * i)));
  for (std::size_t i = 0; i < s.ip_options; ++i) f.push_back(1);  // NOP options
  const std::uint16_t ck = inet_checksum(f, ip, ihl);
  f[ip + 10] = static_cast<std::uint8_t>(ck >> 8);
  f[ip + 11] = static_cast<std::uint8_t>(ck);
  const std::size_t u = f.size(), ul = 8 + payload.size();
  f.insert(f.end(), {static_cast<std::uint8_t>(s.src_port >> 8), static_cast<std::uint8_t>(s.src_port),
                     static_cast<std::uint8_t>(s.dst_port >> 8), static_cast<std::uint8_t>(s.dst_port),
                     static_cast<std::uint8_t>(ul >> 8), static_cast<std::uint8_t>(ul), 0, 0});
  f.insert(f.end(), payload.begin(), payload.end());
  if (s.udp_checksum) {
    std::uint32_t pseudo = (s.src_ip >> 16) + (s.src_ip & 0xFFFF) + (s.dst_ip >> 16) + (s.dst_ip & 0xFFFF) + 17 + ul;
    std::uint16_t uc = inet_checksum(f, u, ul, pseudo);
    if (uc == 0) uc = 0xFFFF;  // RFC 768: a computed zero is sent as all ones
    f[u + 6] = static_cast<std::uint8_t>(uc >> 8);
    f[u + 7] = static_cast<std::uint8_t>(uc);
  }
  f.insert(f.end(), s.padding, 0);
  return f;
}

// Little-endian pcap file (microsecond timestamps) holding `frames`.
inline std::vector<std::uint8_t> make_pcap(const std::vector<std::vector<std::uint8_t>>& frames) {
  std::vector<std::uint8_t> f = {0xD4, 0xC3, 0xB2, 0xA1, 2, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF, 0xFF, 0, 0, 1, 0, 0, 0};
  std::uint32_t t = 0;
  for (const auto& fr : frames) {
    auto put = [&](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) f.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    };
    put(1000 + t / 1000000);
    put(t % 1000000);
    put(static_cast<std::uint32_t>(fr.size()));
    put(static_cast<std::uint32_t>(fr.size()));
    f.insert(f.end(), fr.begin(), fr.end());
    t += 1327;
  }
  return f;
}

}  // namespace lxgtest
