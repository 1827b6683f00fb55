#include "tools/lib/sim/vlp16_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "lxguard/ingest/vlp16.h"

namespace lxg::sim {

const char* weather_name(WeatherKind w) {
  switch (w) {
    case WeatherKind::kClear: return "clear";
    case WeatherKind::kRain: return "rain";
    case WeatherKind::kSnow: return "snow";
  }
  return "clear";
}

Weather weather_preset(WeatherKind kind) {
  switch (kind) {
    case WeatherKind::kRain:
      return {.kind = kind, .spurious_per_ray = 0.003, .mean_range_m = 2.5, .loss_per_m = 0.004,
              .extra_sigma_m = 0.004, .refl_lo = 0, .refl_hi = 6};
    case WeatherKind::kSnow:
      return {.kind = kind, .spurious_per_ray = 0.008, .mean_range_m = 3.5, .loss_per_m = 0.008,
              .extra_sigma_m = 0.006, .refl_lo = 8, .refl_hi = 40};
    case WeatherKind::kClear: break;
  }
  return Weather{};
}

double echo_strength(const Hit& h, const Weather& w) {
  const double r = std::max(h.t, 0.05);
  const double refl = h.mat.reflectivity > 100 ? 3.0 : std::max(h.mat.reflectivity, 0.5) / 100.0;
  const double spread = (10.0 / r) * (10.0 / r);
  const double s = refl * std::max(h.cos_inc, 0.0) * spread;
  return w.loss_per_m > 0 ? s * std::exp(-2.0 * w.loss_per_m * r) : s;
}

namespace {
std::uint8_t reported_reflectivity(const Hit& h, double noise) {
  const double refl = h.mat.reflectivity;
  if (refl > 100) return static_cast<std::uint8_t>(std::clamp(std::lround(refl + 6 * noise), 101L, 255L));
  // Calibrated reflectivity drops a little at grazing incidence.
  const double v = refl * (0.55 + 0.45 * h.cos_inc) + 1.5 * noise;
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 100L));
}
}  // namespace

bool make_echo(const Hit& h, const SensorModel& m, const Weather& w, Rng& rng, Echo* out) {
  if (h.t > m.max_range_m || h.t <= 0) return false;
  out->owner = h.owner;
  out->strength = echo_strength(h, w);
  if (m.ideal) {
    out->range_m = h.t;
    out->reflectivity = reported_reflectivity(h, 0.0);
    return true;
  }
  // Four 16-bit uniforms from one draw (fine enough for these probabilities), two normals.
  const std::uint64_t bits = rng.next();
  auto u16 = [&](int k) { return static_cast<double>((bits >> (16 * k)) & 0xffff) * (1.0 / 65536.0); };
  const double u_drop = u16(0), u_detect = u16(1), u_near = u16(2), depth = u16(3);
  const double noise = rng.gaussian(), refl_noise = rng.gaussian();
  if (u_drop < m.dropout) return false;
  const double s2 = out->strength * out->strength, half2 = m.detect_half * m.detect_half;
  if (u_detect >= s2 / (s2 + half2)) return false;
  const bool near = h.t < m.near_unreliable_m;
  if (near && u_near < m.near_dropout) return false;
  const double sigma = (near ? 3.0 : 1.0) * m.range_sigma_m + w.extra_sigma_m;
  const double clip = (near ? 3.0 : 1.0) * m.range_clip_m + 3 * w.extra_sigma_m;
  double r = h.t + std::clamp(noise * sigma, -clip, clip) + depth * h.mat.depth_m;
  if (r <= 0.002 || r > m.max_range_m) return false;
  out->range_m = r;
  out->reflectivity = reported_reflectivity(h, refl_noise);
  return true;
}

bool weather_echo(const Weather& w, double before_m, Rng& rng, Echo* out) {
  if (w.spurious_per_ray <= 0) return false;
  if (!rng.chance(w.spurious_per_ray)) return false;
  const double r = 0.5 + rng.exponential(w.mean_range_m);
  const double scale = rng.uniform(0.02, 0.3);
  const double refl = rng.uniform(w.refl_lo, w.refl_hi);
  if (r > 15.0 || r >= before_m) return false;
  out->range_m = r;
  out->strength = std::max(refl, 0.5) / 100.0 * (10.0 / r) * (10.0 / r) * scale;
  out->reflectivity = static_cast<std::uint8_t>(std::lround(refl));
  out->owner = kOwnerWeather;
  return true;
}

std::uint16_t distance_units(double range_m) {
  const double v = range_m * 500.0 + 0.5;  // 2 mm units, rounded
  const long u = v < 1 ? 0L : static_cast<long>(v);
  return static_cast<std::uint16_t>(std::clamp(u, 0L, 65535L));
}

void encode_data_packet(const std::array<DataBlock, kBlocksPerPacket>& blocks,
                        std::uint32_t timestamp_us, std::uint8_t return_mode,
                        std::uint8_t product, std::uint8_t out[kVlp16PacketBytes]) {
  for (std::size_t b = 0; b < kBlocksPerPacket; ++b) {
    put_block_header(out, b, blocks[b].azimuth_cdeg);
    for (std::size_t c = 0; c < kChannelsPerBlock; ++c)
      put_record(out, b, c, blocks[b].ch[c].distance_2mm, blocks[b].ch[c].reflectivity);
  }
  put_packet_trailer(out, timestamp_us, static_cast<ReturnMode>(return_mode), product);
}

std::string gprmc_sentence(int hour, int minute, int second, int day, int month, int year) {
  char body[96];
  std::snprintf(body, sizeof body,
                "GPRMC,%02d%02d%02d.00,A,4026.7040,N,00341.2210,W,000.0,000.0,%02d%02d%02d,000.0,E,A",
                hour, minute, second, day, month, year % 100);
  unsigned cs = 0;
  for (const char* c = body; *c; ++c) cs ^= static_cast<unsigned char>(*c);
  char line[112];
  std::snprintf(line, sizeof line, "$%s*%02X\r\n", body, cs);
  return line;
}

void encode_position_packet(std::uint32_t timestamp_us, const std::string& nmea,
                            std::uint8_t out[kVlp16PositionBytes]) {
  std::memset(out, 0, kVlp16PositionBytes);
  store_le32(out + 198, timestamp_us);
  out[202] = 0x02;  // PPS locked
  std::memcpy(out + 206, nmea.data(), std::min<std::size_t>(nmea.size(), kVlp16PositionBytes - 206));
}

}  // namespace lxg::sim
