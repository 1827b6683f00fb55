// net: Ethernet II / 802.1Q / IPv4 / UDP checks (see net.h for the contract).
#include "lxguard/ingest/net.h"

#include <cstring>

#include "lxguard/base/fixed.h"

namespace lxg {
namespace {

constexpr std::size_t kEthHeader = 14;
constexpr std::size_t kVlanTag = 4;
constexpr std::uint16_t kEtherTypeIpv4 = 0x0800;
constexpr std::uint16_t kEtherTypeVlan = 0x8100;
constexpr std::size_t kUdpHeader = 8;
constexpr std::uint8_t kProtoUdp = 17;

Status drop(NetCounters* c, NetDrop reason, const char* text) {
  c->dropped.add(reason);
  return Status(reason == NetDrop::kNotIpv4 || reason == NetDrop::kNotUdp ||
                        reason == NetDrop::kWrongPort || reason == NetDrop::kWrongSource
                    ? StatusCode::kNotFound
                    : StatusCode::kMalformed,
                text);
}

// VLP-16 firmware quirk, seen in two real captures: position packets carry the data packets'
// IPv4 total length (1234) in a 554-byte frame. Accepted only for the position port and only
// when the whole UDP datagram, by its own length, is inside the frame; everything else that
// overruns the frame is truncated.
bool position_length_quirk(const std::uint8_t* udp, std::size_t available, const NetConfig& config) {
  if (available < kUdpHeader) return false;
  const std::size_t udp_len = load_be16(udp + 4);
  return load_be16(udp + 2) == config.position_port && udp_len >= kUdpHeader && udp_len <= available;
}

}  // namespace

// Word at a time: 32-bit aligned loads summed into a 64-bit accumulator (on 32-bit ARM one
// adds/adc pair per word), the end-around carries folded once at the end. A native load gives
// every byte the weight 256^(address mod 2) in the ones'-complement sum (little endian; big
// endian 256^(address + 1 mod 2)); since 256 * 256 = 1 mod 0xFFFF, the RFC 1071 weights (the
// first byte of the buffer high) differ from these by at most a byte swap of the folded sum,
// which preserves the ones'-complement value (a swap is multiplication by 256 mod 0xFFFF).
// The head is consumed up to 4-byte alignment first so no load is unaligned: the firmware runs
// parts of memory where an unaligned access faults, and Ethernet puts IPv4 at offset 14.
std::uint32_t ones_complement_add(std::uint32_t sum, ByteSpan bytes) {
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  if (n == 0) return sum;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  constexpr bool kLittle = false;
#else
  constexpr bool kLittle = true;
#endif
  const bool odd_start = (reinterpret_cast<std::uintptr_t>(p) & 1u) != 0;
  std::uint64_t s = 0;
  if (odd_start) {
    s += kLittle ? static_cast<std::uint32_t>(p[0]) << 8 : p[0];
    ++p;
    --n;
  }
  if (n >= 2 && (reinterpret_cast<std::uintptr_t>(p) & 2u) != 0) {
    std::uint16_t h;
    std::memcpy(&h, p, 2);
    s += h;
    p += 2;
    n -= 2;
  }
  const std::uint8_t* w = static_cast<const std::uint8_t*>(__builtin_assume_aligned(p, 4));
  while (n >= 16) {
    std::uint32_t a, b, c, d;
    std::memcpy(&a, w, 4);
    std::memcpy(&b, w + 4, 4);
    std::memcpy(&c, w + 8, 4);
    std::memcpy(&d, w + 12, 4);
    s += a;
    s += b;
    s += c;
    s += d;
    w += 16;
    n -= 16;
  }
  while (n >= 4) {
    std::uint32_t a;
    std::memcpy(&a, w, 4);
    s += a;
    w += 4;
    n -= 4;
  }
  if (n >= 2) {
    std::uint16_t h;
    std::memcpy(&h, w, 2);
    s += h;
    w += 2;
    n -= 2;
  }
  if (n) s += kLittle ? w[0] : static_cast<std::uint32_t>(w[0]) << 8;  // last byte, even address
  // Fold to 16 bits (a non-zero sum never folds to 0, as in RFC 1071's end-around carry).
  s = (s & 0xFFFFFFFFu) + (s >> 32);
  s = (s & 0xFFFFFFFFu) + (s >> 32);
  std::uint32_t r = static_cast<std::uint32_t>(s);
  r = (r & 0xFFFFu) + (r >> 16);
  r = (r & 0xFFFFu) + (r >> 16);
  if (odd_start != kLittle) r = ((r & 0xFFu) << 8) | (r >> 8);
  const std::uint64_t t = static_cast<std::uint64_t>(sum) + r;
  return static_cast<std::uint32_t>((t & 0xFFFFFFFFu) + (t >> 32));
}

std::uint16_t ones_complement_finish(std::uint32_t sum) {
  while (sum >> 16) sum = (sum & 0xFFFFu) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum & 0xFFFFu);
}

Status classify_datagram(const NetConfig& config, std::uint32_t source_ip,
                         std::uint16_t destination_port, NetCounters* counters,
                         PayloadKind* kind) {
  if (destination_port == config.data_port) {
    *kind = PayloadKind::kData;
  } else if (destination_port == config.position_port) {
    *kind = PayloadKind::kPosition;
  } else {
    return drop(counters, NetDrop::kWrongPort, "udp: not to the lidar data or position port");
  }
  if (config.source_ip != 0 && source_ip != config.source_ip)
    return drop(counters, NetDrop::kWrongSource, "udp: not from the configured lidar address");
  if (*kind == PayloadKind::kData)
    ++counters->data_datagrams;
  else
    ++counters->position_datagrams;
  return Status::ok();
}

Status parse_frame(ByteSpan frame, const NetConfig& config, NetCounters* counters,
                   UdpDatagram* out) {
  ++counters->frames;
  const std::uint8_t* f = frame.data();
  const std::size_t n = frame.size();
  if (n < kEthHeader) return drop(counters, NetDrop::kTruncated, "ethernet: frame too short");
  std::size_t ip = kEthHeader;
  std::uint16_t ether_type = load_be16(f + 12);
  if (ether_type == kEtherTypeVlan) {
    if (n < kEthHeader + kVlanTag) return drop(counters, NetDrop::kTruncated, "ethernet: VLAN tag cut short");
    ether_type = load_be16(f + 16);
    ip += kVlanTag;
  }
  if (ether_type != kEtherTypeIpv4) return drop(counters, NetDrop::kNotIpv4, "ethernet: not IPv4");
  if (n < ip + 20) return drop(counters, NetDrop::kTruncated, "ipv4: header cut short");
  const std::uint8_t* h = f + ip;
  if ((h[0] >> 4) != 4) return drop(counters, NetDrop::kBadIpVersion, "ipv4: version is not 4");
  const std::size_t ihl = static_cast<std::size_t>(h[0] & 0x0F) * 4;
  if (ihl < 20) return drop(counters, NetDrop::kBadIpHeaderLength, "ipv4: header length < 20");
  const std::size_t total = load_be16(h + 2);
  if (total < ihl) return drop(counters, NetDrop::kBadIpTotalLength, "ipv4: total length < header length");
  if (n < ip + ihl) return drop(counters, NetDrop::kTruncated, "ipv4: header options cut short");
  // The total length bounds everything below; bytes after it are Ethernet padding.
  bool overrun = false;
  if (n < ip + total) {
    overrun = position_length_quirk(f + ip + ihl, n - ip - ihl, config);
    if (!overrun) return drop(counters, NetDrop::kTruncated, "ipv4: datagram cut short");
  }
  if (ones_complement_finish(ones_complement_add(0, ByteSpan(h, ihl))) != 0)
    return drop(counters, NetDrop::kBadIpChecksum, "ipv4: bad header checksum");
  const std::uint16_t frag = load_be16(h + 6);
  if ((frag & 0x2000u) || (frag & 0x1FFFu))
    return drop(counters, NetDrop::kFragment, "ipv4: fragment (lidar datagrams are never fragmented)");
  if (h[9] != kProtoUdp) return drop(counters, NetDrop::kNotUdp, "ipv4: not UDP");
  const std::uint8_t* u = h + ihl;
  const std::size_t ip_payload = overrun ? load_be16(u + 4) : total - ihl;
  if (ip_payload < kUdpHeader) return drop(counters, NetDrop::kTruncated, "udp: header cut short");
  const std::size_t udp_len = load_be16(u + 4);
  if (udp_len != ip_payload)
    return drop(counters, NetDrop::kBadUdpLength, "udp: length disagrees with the IPv4 length");
  if (overrun) ++counters->position_length_quirks;
  const std::uint16_t udp_sum = load_be16(u + 6);
  if (udp_sum != 0) {
    // Pseudo header: source, destination, zero + protocol, UDP length.
    std::uint32_t s = ones_complement_add(0, ByteSpan(h + 12, 8));
    s += kProtoUdp + static_cast<std::uint32_t>(udp_len);
    s = ones_complement_add(s, ByteSpan(u, udp_len));
    if (ones_complement_finish(s) != 0)
      return drop(counters, NetDrop::kBadUdpChecksum, "udp: bad checksum");
  }
  UdpDatagram d;
  d.source_ip = load_be32(h + 12);
  d.destination_ip = load_be32(h + 16);
  d.source_port = load_be16(u);
  d.destination_port = load_be16(u + 2);
  d.payload = ByteSpan(u + kUdpHeader, udp_len - kUdpHeader);
  LXG_TRY(classify_datagram(config, d.source_ip, d.destination_port, counters, &d.kind));
  *out = d;
  return Status::ok();
}

bool parse_ipv4(const char* text, std::uint32_t* out) {
  if (!text) return false;
  std::uint32_t addr = 0;
  for (int part = 0; part < 4; ++part) {
    std::uint32_t v = 0;
    int digits = 0;
    while (*text >= '0' && *text <= '9') {
      v = v * 10 + static_cast<std::uint32_t>(*text - '0');
      if (++digits > 3 || v > 255) return false;
      ++text;
    }
    if (digits == 0) return false;
    addr = (addr << 8) | v;
    if (part < 3) {
      if (*text != '.') return false;
      ++text;
    }
  }
  if (*text != '\0') return false;
  *out = addr;
  return true;
}

}  // namespace lxg
