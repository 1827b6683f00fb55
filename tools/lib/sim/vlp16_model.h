// The VLP-16 as the simulator models it: laser geometry and firing timing (REFERENCE.md
// section 1), the range/reflectivity/dropout model of one return, weather, and the packet
// encoders (data packet, position packet with $GPRMC).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "lxguard/base/limits.h"
#include "tools/lib/sim/rng.h"
#include "tools/lib/sim/scene.h"

namespace lxg::sim {

// Elevation of laser id 0..15, degrees.
inline constexpr int kLaserElevationDeg[16] = {-15, 1, -13, 3, -11, 5, -9, 7,
                                               -7,  9, -5, 11, -3, 13, -1, 15};
inline constexpr double kFiringUs = 2.304;     // one laser to the next
inline constexpr double kSequenceUs = 55.296;  // 16 firings and the idle time
inline constexpr double kBlockUs = 2 * kSequenceUs;
inline constexpr std::uint8_t kModeStrongest = 0x37;
inline constexpr std::uint8_t kModeDual = 0x39;
inline constexpr std::uint8_t kProductVlp16 = 0x22;
inline constexpr std::uint32_t kMicrosPerHour = 3'600'000'000u;

// Firing sequences per packet: 24 in single-return mode, 12 in dual (blocks come in pairs).
constexpr int sequences_per_packet(bool dual) { return dual ? 12 : 24; }
constexpr double packet_period_us(bool dual) { return sequences_per_packet(dual) * kSequenceUs; }

// What the sensor makes of a surface hit. The defaults follow the data sheet: +-3 cm accuracy
// (gaussian sigma 1.2 cm, clipped at 3.5 cm), 100 m range, erratic returns nearer than 0.5 m.
struct SensorModel {
  double range_sigma_m = 0.012;
  double range_clip_m = 0.035;
  double max_range_m = 100.0;
  double near_unreliable_m = 0.5;
  double near_dropout = 0.6;    // chance a return nearer than that is lost
  double dropout = 0.002;       // random loss of any return
  double detect_half = 5e-4;    // echo strength detected half the time (see echo_strength)
  bool ideal = false;           // exact ranges (2 mm quantisation only), every hit returns
};

enum class WeatherKind : std::uint8_t { kClear, kRain, kSnow };
const char* weather_name(WeatherKind w);

struct Weather {
  WeatherKind kind = WeatherKind::kClear;
  double spurious_per_ray = 0;  // chance of a return from a drop or flake
  double mean_range_m = 3.0;    // their range: 0.5 m + exponential with this mean, < 15 m
  double loss_per_m = 0;        // two-way attenuation coefficient of the medium
  double extra_sigma_m = 0;     // added range noise
  double refl_lo = 0, refl_hi = 0;  // reflectivity of the spurious returns
};
Weather weather_preset(WeatherKind kind);

// One return before it is written: range, strength (for strongest/last choice), reflectivity
// byte, owner.
struct Echo {
  double range_m = 0;
  double strength = 0;
  std::uint8_t reflectivity = 0;
  std::int32_t owner = 0;
};

// Relative echo strength of a hit: reflectivity x incidence x (10 m / R)^2 x attenuation.
// Retro-reflectors count as 3x a white diffuse target.
double echo_strength(const Hit& h, const Weather& w);

// Turns a hit into a return, or false when the sensor loses it (dropout, too weak, too far,
// nearer than 0.5 m and unlucky).
bool make_echo(const Hit& h, const SensorModel& m, const Weather& w, Rng& rng, Echo* out);

// A spurious return from rain or snow for this firing, nearer than `before_m`; false when none.
bool weather_echo(const Weather& w, double before_m, Rng& rng, Echo* out);

// Distance in 2 mm units, 0 = no return (saturates at 65535).
std::uint16_t distance_units(double range_m);

struct ChannelRecord {
  std::uint16_t distance_2mm = 0;
  std::uint8_t reflectivity = 0;
};
struct DataBlock {
  std::uint16_t azimuth_cdeg = 0;
  std::array<ChannelRecord, kChannelsPerBlock> ch{};
};

void encode_data_packet(const std::array<DataBlock, kBlocksPerPacket>& blocks,
                        std::uint32_t timestamp_us, std::uint8_t return_mode,
                        std::uint8_t product, std::uint8_t out[kVlp16PacketBytes]);

// "$GPRMC,hhmmss.00,A,<lat>,N,<lon>,W,000.0,000.0,ddmmyy,000.0,E,A*CS\r\n" for a time of day.
std::string gprmc_sentence(int hour, int minute, int second, int day, int month, int year);
// Position packet: timestamp at 198, PPS status (2 = locked) at 202, NMEA text from 206.
void encode_position_packet(std::uint32_t timestamp_us, const std::string& nmea,
                            std::uint8_t out[kVlp16PositionBytes]);

}  // namespace lxg::sim
