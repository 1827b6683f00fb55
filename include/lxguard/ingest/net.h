// net: Ethernet II (+ at most one 802.1Q tag) -> IPv4 -> UDP, and the lidar filter.
//
// parse_frame() takes one received Ethernet frame (FCS already stripped, as the GEM is set up and
// as pcap stores it; trailing Ethernet padding allowed) and returns the UDP payload when it is a
// datagram from the configured lidar to its data or position port. Everything else is dropped
// and counted under exactly one reason. Checks, in order:
//   Ethernet: >= 14 bytes, EtherType 0x0800 (after one optional 0x8100 tag; a second tag, QinQ or
//             any other EtherType is "not_ipv4");
//   IPv4:     version 4, IHL >= 5 and within the frame, total length >= IHL*4 and within the frame
//             (one exception: the VLP-16 position-packet quirk, see position_length_quirks),
//             header checksum, no fragment (MF set or offset != 0), protocol 17;
//   UDP:      length == IP payload length (>= 8), checksum verified when non-zero;
//   filter:   destination port = data or position port, source address = the configured one
//             (0.0.0.0 accepts any source).
// The payload view points into the frame: it lives as long as the caller's frame buffer.
// Never reads outside `frame`. No allocation.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/counters.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg {

// Network settings of the lidar (config "lidar": source_ip, data_port, position_port).
struct NetConfig {
  std::uint32_t source_ip = 0xC0A801C9;  // 192.168.1.201, host byte order; 0 = any source
  std::uint16_t data_port = 2368;
  std::uint16_t position_port = 8308;
};

enum class NetDrop : std::uint8_t {
  kTruncated = 0,      // frame shorter than the headers or lengths it announces
  kNotIpv4,            // other EtherType (ARP, IPv6, ...), or nested VLAN tags
  kBadIpVersion,       // IPv4 EtherType but version != 4
  kBadIpHeaderLength,  // IHL < 5
  kBadIpTotalLength,   // total length < header length
  kBadIpChecksum,
  kFragment,           // MF flag or fragment offset: the lidar never fragments
  kNotUdp,
  kBadUdpLength,
  kBadUdpChecksum,
  kWrongPort,          // UDP to neither the data nor the position port
  kWrongSource,        // from an address other than the configured lidar
  kCount
};

inline constexpr const char* kNetDropNames[static_cast<std::size_t>(NetDrop::kCount)] = {
    "truncated",          "not_ipv4",        "bad_ip_version",    "bad_ip_header_length",
    "bad_ip_total_length", "bad_ip_checksum", "fragment",          "not_udp",
    "bad_udp_length",     "bad_udp_checksum", "wrong_port",        "wrong_source"};

struct NetCounters {
  std::uint32_t frames = 0;            // every frame offered to parse_frame
  std::uint32_t data_datagrams = 0;    // accepted, to the data port
  std::uint32_t position_datagrams = 0;
  // Position datagrams accepted despite an IPv4 total length longer than the frame (see net.cpp:
  // a VLP-16 firmware quirk), included in position_datagrams.
  std::uint32_t position_length_quirks = 0;
  CounterSet<NetDrop, static_cast<std::size_t>(NetDrop::kCount)> dropped{kNetDropNames};

  // Calls f(const char* name, std::uint32_t value) for every counter, accepted ones first.
  template <typename F>
  void for_each(F&& f) const {
    f("frames", frames);
    f("data_datagrams", data_datagrams);
    f("position_datagrams", position_datagrams);
    f("position_length_quirks", position_length_quirks);
    dropped.for_each(f);
  }
};

enum class PayloadKind : std::uint8_t { kData, kPosition };

struct UdpDatagram {
  PayloadKind kind = PayloadKind::kData;
  ByteSpan payload;
  std::uint32_t source_ip = 0;       // host byte order
  std::uint32_t destination_ip = 0;
  std::uint16_t source_port = 0;
  std::uint16_t destination_port = 0;
};

// Parses one Ethernet frame. Ok: *out holds the datagram and the matching accepted counter was
// incremented. Otherwise exactly one `dropped` counter was incremented and the status names it.
Status parse_frame(ByteSpan frame, const NetConfig& config, NetCounters* counters,
                   UdpDatagram* out);

// The filter alone, for datagrams that the OS already received (live UDP on the host):
// classifies by destination port and checks the source. Counts like parse_frame.
Status classify_datagram(const NetConfig& config, std::uint32_t source_ip,
                         std::uint16_t destination_port, NetCounters* counters,
                         PayloadKind* kind);

// RFC 1071 ones'-complement sum of `bytes` added to `sum` (not folded, not inverted).
std::uint32_t ones_complement_add(std::uint32_t sum, ByteSpan bytes);
// Folds a 32-bit ones'-complement sum to 16 bits and inverts it: the checksum field value.
std::uint16_t ones_complement_finish(std::uint32_t sum);

// Parses "a.b.c.d" into a host-order address; false on anything else.
bool parse_ipv4(const char* text, std::uint32_t* out);

}  // namespace lxg
