#include "tools/bench-src/synth.h"

#include <cmath>
#include <random>

#include "lxguard/ingest/vlp16.h"

namespace lxg::bench {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRoadZ = -1.85;          // sensor height above the road, negated
constexpr double kBlockUs = 110.592;      // two 16-laser firing sequences
constexpr double kSequenceUs = 55.296;
constexpr double kFiringUs = 2.304;
constexpr double kDegPerUs = 360.0 * 10.0 / 1e6;  // 600 rpm
// Laser elevation by laser id (VLP-16 manual: ids alternate below and above the horizon).
constexpr int kElevationDeg[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};

struct Box {
  double x0, x1, y0, y1, z0, z1;
  std::uint8_t reflectivity;
};

// Entry distance of the ray t * d (t > 0) into the box, by the slab method; < 0 on a miss.
double enter(const Box& b, const double d[3]) {
  double near = 0.0, far = 1e30;
  const double lo[3] = {b.x0, b.y0, b.z0}, hi[3] = {b.x1, b.y1, b.z1};
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (lo[a] > 0.0 || hi[a] < 0.0) return -1.0;
      continue;
    }
    const double t0 = lo[a] / d[a], t1 = hi[a] / d[a];
    near = std::max(near, std::min(t0, t1));
    far = std::min(far, std::max(t0, t1));
    if (near > far) return -1.0;
  }
  return near > 0.0 ? near : -1.0;
}

std::vector<Box> static_scene(std::mt19937& rng) {
  std::vector<Box> s;
  // Rails (standard gauge), their heads 6 cm above the CR floor: the lower lasers graze them.
  s.push_back({-12.6, 12.6, 7.75, 7.82, kRoadZ, -1.64, 90});
  s.push_back({-12.6, 12.6, 9.18, 9.25, kRoadZ, -1.64, 90});
  for (double x = -11.25; x <= 11.3; x += 2.5) s.push_back({x, x + 0.12, 13.3, 13.42, kRoadZ, -0.6, 60});
  s.push_back({-8.0, -7.4, 3.6, 4.0, kRoadZ, 0.2, 40});  // signal cabinet
  for (double x : {1.6, 9.4})
    for (double y : {4.2, 12.8}) s.push_back({x, x + 0.15, y, y + 0.15, kRoadZ, -0.85, 70});  // barrier posts
  std::uniform_real_distribution<double> ux(-12.0, 12.0), uy(3.5, 13.5), usize(0.1, 0.3), utop(-1.66, -1.5);
  for (int i = 0; i < 15; ++i) {  // debris: a few points each
    const double x = ux(rng), y = uy(rng), sz = usize(rng);
    s.push_back({x, x + sz, y, y + sz, kRoadZ, utop(rng), 25});
  }
  return s;
}

// The moving targets at time t seconds after the first packet.
void add_targets(double t, std::vector<Box>* s) {
  if (t >= 0.65) {  // pedestrian crossing towards +y
    const double y = 4.0 + 1.4 * (t - 0.65);
    if (y < 14.5) s->push_back({2.95, 3.45, y, y + 0.4, kRoadZ, -0.10, 50});
  }
  if (t >= 1.2) {  // pedestrian crossing towards -y
    const double y = 12.8 - 1.2 * (t - 1.2);
    if (y > 2.5) s->push_back({-2.75, -2.25, y, y + 0.4, kRoadZ, -0.15, 45});
  }
  if (t >= 2.0) {  // car over the crossing, towards +y
    const double y = 1.0 + 5.0 * (t - 2.0);
    if (y < 16.0) s->push_back({5.9, 7.7, y, y + 4.2, kRoadZ + 0.15, -0.40, 35});
  }
}

void put16(std::vector<std::uint8_t>& o, std::uint32_t v) {  // big-endian (network order)
  o.push_back(static_cast<std::uint8_t>(v >> 8));
  o.push_back(static_cast<std::uint8_t>(v));
}
void put32le(std::vector<std::uint8_t>& o, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) o.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

// Ethernet II + IPv4 (checksummed, DF) + UDP (checksum 0, as the VLP-16 sends) around a payload.
std::vector<std::uint8_t> udp_frame(const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> f = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x60, 0x76, 0x88, 0x00, 0x00, 0x01, 0x08, 0x00};
  const std::size_t ip = f.size();
  f.insert(f.end(), {0x45, 0x00});
  put16(f, static_cast<std::uint32_t>(20 + 8 + payload.size()));
  f.insert(f.end(), {0x00, 0x00, 0x40, 0x00, 0x40, 0x11, 0x00, 0x00, 192, 168, 1, 201, 255, 255, 255, 255});
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i < 20; i += 2) sum += (std::uint32_t{f[ip + i]} << 8) | f[ip + i + 1];
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  f[ip + 10] = static_cast<std::uint8_t>(~sum >> 8);
  f[ip + 11] = static_cast<std::uint8_t>(~sum);
  put16(f, 2368);
  put16(f, 2368);
  put16(f, static_cast<std::uint32_t>(8 + payload.size()));
  put16(f, 0);
  f.insert(f.end(), payload.begin(), payload.end());
  return f;
}

}  // namespace

std::vector<std::uint8_t> synth_crossing_pcap(const SynthOptions& o) {
  std::mt19937 rng(o.seed);
  const std::vector<Box> fixed = static_scene(rng);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<std::uint8_t> pcap = {0xD4, 0xC3, 0xB2, 0xA1, 2, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF, 0xFF, 0, 0, 1, 0, 0, 0};
  const double az0_deg = 250.0;  // start outside the FoV window, so frame 0 is whole
  const int packets = static_cast<int>(std::ceil(o.rotations * 360.0 / (12 * kBlockUs * kDegPerUs))) + 1;
  double dir[16][2];  // cos, sin of each laser's elevation
  for (int l = 0; l < 16; ++l) {
    dir[l][0] = std::cos(kElevationDeg[l] * kPi / 180.0);
    dir[l][1] = std::sin(kElevationDeg[l] * kPi / 180.0);
  }
  std::vector<Box> scene;
  for (int p = 0; p < packets; ++p) {
    const double t_us = p * 12 * kBlockUs;
    scene = fixed;
    add_targets(t_us / 1e6, &scene);
    std::vector<std::uint8_t> pk(kVlp16PacketBytes);
    for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
      const double tb = t_us + static_cast<double>(b) * kBlockUs;
      const double az_block = std::fmod(az0_deg + tb * kDegPerUs, 360.0);
      const auto az_cdeg = static_cast<std::uint32_t>(std::lround(az_block * 100.0)) % 36000u;
      put_block_header(pk.data(), b, static_cast<std::uint16_t>(az_cdeg));
      for (std::size_t c = 0; c < kChannelsPerBlock; ++c) {
        const int laser = static_cast<int>(c % 16);
        const double tf = static_cast<double>(c / 16) * kSequenceUs + laser * kFiringUs;
        const double az = (az_block + tf * kDegPerUs) * kPi / 180.0;
        const double d[3] = {dir[laser][0] * std::sin(az), dir[laser][0] * std::cos(az), dir[laser][1]};
        double best = d[2] < 0.0 ? kRoadZ / d[2] : 1e30;
        std::uint8_t refl = 15;
        for (const Box& bx : scene) {
          const double t = enter(bx, d);
          if (t > 0.0 && t < best) {
            best = t;
            refl = bx.reflectivity;
          }
        }
        std::uint32_t raw = 0;  // 0 = no return
        if (best < 100.0) raw = static_cast<std::uint32_t>(std::lround((best + noise(rng)) * 500.0));
        put_record(pk.data(), b, c, static_cast<std::uint16_t>(raw), raw ? refl : 0);
      }
    }
    const auto stamp = static_cast<std::uint32_t>(o.start_us + std::lround(t_us));
    put_packet_trailer(pk.data(), stamp, ReturnMode::kStrongest, kProductVlp16);
    const std::vector<std::uint8_t> frame = udp_frame(pk);
    const std::uint64_t wall_us = 1717236000ull * 1000000ull + stamp + 1327;
    put32le(pcap, static_cast<std::uint32_t>(wall_us / 1000000));
    put32le(pcap, static_cast<std::uint32_t>(wall_us % 1000000));
    put32le(pcap, static_cast<std::uint32_t>(frame.size()));
    put32le(pcap, static_cast<std::uint32_t>(frame.size()));
    pcap.insert(pcap.end(), frame.begin(), frame.end());
  }
  return pcap;
}

}  // namespace lxg::bench
