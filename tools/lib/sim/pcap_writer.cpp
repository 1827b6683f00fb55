#include "tools/lib/sim/pcap_writer.h"

namespace lxg::sim {

namespace {
void be16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>((v >> 8) & 0xff);
  p[1] = static_cast<std::uint8_t>(v & 0xff);
}
void be32(std::uint8_t* p, std::uint32_t v) {
  be16(p, v >> 16);
  be16(p + 2, v & 0xffff);
}
void le32(std::ostream* o, std::uint32_t v) {
  const char b[4] = {static_cast<char>(v), static_cast<char>(v >> 8), static_cast<char>(v >> 16),
                     static_cast<char>(v >> 24)};
  o->write(b, 4);
}
std::uint16_t fold(std::uint32_t sum) {
  while (sum >> 16) sum = (sum & 0xffff) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum & 0xffff);
}
}  // namespace

std::uint32_t ones_sum(const std::uint8_t* p, std::size_t n, std::uint32_t sum) {
  for (std::size_t i = 0; i + 1 < n; i += 2) sum += (std::uint32_t{p[i]} << 8) | p[i + 1];
  if (n & 1) sum += std::uint32_t{p[n - 1]} << 8;
  while (sum >> 16) sum = (sum & 0xffff) + (sum >> 16);
  return sum;
}

std::uint16_t ipv4_header_checksum(const std::uint8_t* header20) {
  return fold(ones_sum(header20, 20));
}

std::uint16_t udp_checksum(std::uint32_t src_ip, std::uint32_t dst_ip, const std::uint8_t* udp,
                           std::size_t udp_len) {
  std::uint8_t pseudo[12];
  be32(pseudo, src_ip);
  be32(pseudo + 4, dst_ip);
  pseudo[8] = 0;
  pseudo[9] = 17;
  be16(pseudo + 10, static_cast<std::uint32_t>(udp_len));
  const std::uint16_t c = fold(ones_sum(udp, udp_len, ones_sum(pseudo, 12)));
  return c == 0 ? 0xffff : c;
}

std::vector<std::uint8_t> udp_frame(const UdpEndpoint& src, const UdpEndpoint& dst,
                                    const std::uint8_t* payload, std::size_t n) {
  std::vector<std::uint8_t> f(14 + 20 + 8 + n, 0);
  for (int i = 0; i < 6; ++i) {
    f[i] = dst.mac[i];
    f[6 + i] = src.mac[i];
  }
  be16(&f[12], 0x0800);
  std::uint8_t* ip = &f[14];
  ip[0] = 0x45;  // IPv4, 20-byte header
  be16(ip + 2, static_cast<std::uint32_t>(20 + 8 + n));
  be16(ip + 6, 0x4000);  // don't fragment, as the sensor sends
  ip[8] = 255;           // TTL
  ip[9] = 17;            // UDP
  be32(ip + 12, src.ip);
  be32(ip + 16, dst.ip);
  be16(ip + 10, ipv4_header_checksum(ip));
  std::uint8_t* udp = ip + 20;
  be16(udp, src.port);
  be16(udp + 2, dst.port);
  be16(udp + 4, static_cast<std::uint32_t>(8 + n));
  for (std::size_t i = 0; i < n; ++i) udp[8 + i] = payload[i];
  be16(udp + 6, udp_checksum(src.ip, dst.ip, udp, 8 + n));
  return f;
}

PcapWriter::PcapWriter(std::ostream* out) : out_(out) {
  le32(out_, 0xa1b2c3d4u);
  const char version[4] = {2, 0, 4, 0};
  out_->write(version, 4);
  le32(out_, 0);       // thiszone
  le32(out_, 0);       // sigfigs
  le32(out_, 65535);   // snaplen
  le32(out_, 1);       // LINKTYPE_ETHERNET
  bytes_ = 24;
}

void PcapWriter::write(std::uint64_t epoch_us, const std::vector<std::uint8_t>& frame) {
  le32(out_, static_cast<std::uint32_t>(epoch_us / 1000000));
  le32(out_, static_cast<std::uint32_t>(epoch_us % 1000000));
  le32(out_, static_cast<std::uint32_t>(frame.size()));
  le32(out_, static_cast<std::uint32_t>(frame.size()));
  out_->write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(frame.size()));
  bytes_ += 16 + frame.size();
}

}  // namespace lxg::sim
