#include "lxguard/ingest/synthetic.h"

#include <cstring>

#include "lxguard/base/lidar_time.h"
#include "lxguard/ingest/geom.h"
#include "lxguard/ingest/net.h"
#include "lxguard/ingest/vlp16.h"

namespace lxg {
namespace {

constexpr std::uint32_t kPostSpacingCdeg = 2000;
constexpr std::uint32_t kPostWidthCdeg = 60;
constexpr std::uint32_t kTargetFromCdeg = 35500, kTargetToCdeg = 35950;  // -5 .. -0.5 deg

void put_le16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_be16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}

void write_headers(std::uint8_t* f) {
  static constexpr std::uint8_t kEth[14] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x60, 0x76,
                                            0x88, 0x00, 0x00, 0x01, 0x08, 0x00};
  std::memcpy(f, kEth, sizeof kEth);
  std::uint8_t* ip = f + 14;
  static constexpr std::uint8_t kIp[20] = {0x45, 0, 0, 0, 0, 0, 0x40, 0, 0x40, 17, 0, 0,
                                           192,  168, 1, 201, 255, 255, 255, 255};
  std::memcpy(ip, kIp, sizeof kIp);
  put_be16(ip + 2, 20 + 8 + kVlp16PacketBytes);
  put_be16(ip + 10, ones_complement_finish(ones_complement_add(0, ByteSpan(ip, 20))));
  std::uint8_t* udp = ip + 20;
  put_be16(udp, 2368);
  put_be16(udp + 2, 2368);
  put_be16(udp + 4, 8 + kVlp16PacketBytes);
  put_be16(udp + 6, 0);
}

}  // namespace

// Distances (2 mm units) of returns at a horizontal range for each laser: the inverse of geom's
// r_xy = raw * 2cos(w).
SyntheticLidar::SyntheticLidar(std::uint32_t start_t_us, std::uint32_t start_cdeg, std::uint32_t aim_cdeg)
    : start_t_us_(start_t_us % kLidarHourUs), start_cdeg_(start_cdeg % kFullTurnCdeg), aim_cdeg_(aim_cdeg % kFullTurnCdeg) {
  for (std::size_t l = 0; l < kLasers; ++l) {
    const std::int16_t elev = kVlp16Geometry.elevation_cdeg[l];
    const auto c = static_cast<std::uint64_t>(kVlp16Geometry.cos2_q24[l]);
    const auto raw = [c](std::uint64_t r_mm) { return static_cast<std::uint16_t>(((r_mm << 24) + c / 2) / c); };
    if (elev >= -700 && elev <= -300) post_[l] = raw(kSyntheticPostRangeMm);  // lasers -7, -5, -3 deg
    if (elev <= -100) target_[l] = raw(kSyntheticTargetRangeMm);
  }
}

std::uint32_t SyntheticLidar::packet_t_us(std::uint32_t p) const {
  const std::uint64_t t = start_t_us_ + std::uint64_t{p} * kSyntheticPacketNs / 1000u;
  return static_cast<std::uint32_t>(t % kLidarHourUs);
}

std::uint32_t SyntheticLidar::write_frame(std::uint32_t p, bool target, MutableByteSpan frame) const {
  if (frame.size() < kSyntheticFrameBytes) return 0;
  write_headers(frame.data());
  std::uint8_t* payload = frame.data() + kSyntheticHeaderBytes;
  std::uint32_t target_returns = 0;
  for (std::uint32_t b = 0; b < kBlocksPerPacket; ++b) {
    const std::uint64_t offset = (std::uint64_t{p} * kBlocksPerPacket + b) * kSyntheticBlockCdeg;
    const auto az = static_cast<std::uint32_t>((start_cdeg_ + offset) % kFullTurnCdeg);
    std::uint8_t* blk = payload + b * 100;
    blk[0] = 0xFF;
    blk[1] = 0xEE;
    put_le16(blk + 2, az);
    for (std::uint32_t c = 0; c < kChannelsPerBlock; ++c) {
      const std::uint32_t sequence = c / static_cast<std::uint32_t>(kLasers);
      // The firing's azimuth in the scene (the sensor's own, less how far it was turned).
      const std::uint32_t a = (az + sequence * (kSyntheticBlockCdeg / 2) + kFullTurnCdeg - aim_cdeg_) % kFullTurnCdeg;
      const std::size_t l = c % kLasers;
      std::uint16_t d = 0;
      const bool in_view = a >= 27000 + 2000 || a <= 9000 - 2000;  // +-70 deg: posts stay in the CR
      if (target && a >= kTargetFromCdeg && a <= kTargetToCdeg && target_[l] != 0) {
        d = target_[l];
        ++target_returns;
      } else if (in_view && a % kPostSpacingCdeg < kPostWidthCdeg) {
        d = post_[l];
      }
      std::uint8_t* ch = blk + 4 + c * 3;
      put_le16(ch, d);
      ch[2] = d ? 40 : 0;
    }
  }
  const std::uint32_t t_us = packet_t_us(p);
  for (int i = 0; i < 4; ++i) payload[1200 + i] = static_cast<std::uint8_t>(t_us >> (8 * i));
  payload[1204] = 0x37;  // strongest return
  payload[1205] = 0x22;  // VLP-16
  return target_returns;
}

}  // namespace lxg
