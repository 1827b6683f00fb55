// Classic pcap output (magic a1b2c3d4, microsecond timestamps, link type 1) of real Ethernet /
// IPv4 / UDP frames, with a correct IPv4 header checksum and UDP checksum, as a VLP-16 sends
// them: from a Velodyne MAC (OUI 60:76:88), 192.168.1.201, to the broadcast address.
#pragma once

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <vector>

namespace lxg::sim {

struct UdpEndpoint {
  std::uint8_t mac[6];
  std::uint32_t ip;  // host order, 192.168.1.201 = 0xC0A801C9
  std::uint16_t port;
};

inline constexpr UdpEndpoint kLidarData{{0x60, 0x76, 0x88, 0x38, 0x0f, 0x21}, 0xC0A801C9u, 2368};
inline constexpr UdpEndpoint kLidarPosition{{0x60, 0x76, 0x88, 0x38, 0x0f, 0x21}, 0xC0A801C9u, 8308};
inline constexpr UdpEndpoint kBroadcastData{{0xff, 0xff, 0xff, 0xff, 0xff, 0xff}, 0xFFFFFFFFu, 2368};
inline constexpr UdpEndpoint kBroadcastPosition{{0xff, 0xff, 0xff, 0xff, 0xff, 0xff}, 0xFFFFFFFFu, 8308};

// One's-complement sum folded to 16 bits, over big-endian 16-bit words (odd tail padded).
std::uint32_t ones_sum(const std::uint8_t* p, std::size_t n, std::uint32_t sum = 0);
std::uint16_t ipv4_header_checksum(const std::uint8_t* header20);
// UDP checksum over the pseudo-header and the UDP header + payload (checksum field as 0);
// 0 is sent as 0xFFFF.
std::uint16_t udp_checksum(std::uint32_t src_ip, std::uint32_t dst_ip, const std::uint8_t* udp,
                           std::size_t udp_len);

// The Ethernet frame (no FCS) carrying `payload`.
std::vector<std::uint8_t> udp_frame(const UdpEndpoint& src, const UdpEndpoint& dst,
                                    const std::uint8_t* payload, std::size_t n);

class PcapWriter {
 public:
  explicit PcapWriter(std::ostream* out);  // writes the global header
  void write(std::uint64_t epoch_us, const std::vector<std::uint8_t>& frame);
  std::uint64_t bytes() const { return bytes_; }

 private:
  std::ostream* out_;
  std::uint64_t bytes_ = 0;
};

}  // namespace lxg::sim
