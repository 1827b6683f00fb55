// Lidar time: the VLP-16 stamps each packet with microseconds past the top of the hour, which
// wraps at 3,600,000,000 us (REFERENCE.md section 1). Intervals are therefore taken modulo one
// hour: a later stamp that is numerically smaller has crossed the hour. An interval of an hour
// or more cannot be seen in these stamps; callers that need long durations (dwell, alarm time)
// add up frame-to-frame intervals instead of subtracting first and last stamps.
#pragma once

#include <cstdint>

namespace lxg {

inline constexpr std::uint32_t kLidarHourUs = 3'600'000'000u;

constexpr bool lidar_time_valid(std::uint32_t t_us) { return t_us < kLidarHourUs; }

// Time from `from_us` forward to `to_us`, modulo the hour: 0..kLidarHourUs-1.
// Both stamps must be valid (lidar_time_valid); equal stamps give 0.
constexpr std::uint32_t lidar_elapsed_us(std::uint32_t from_us, std::uint32_t to_us) {
  return to_us >= from_us ? to_us - from_us : kLidarHourUs - from_us + to_us;
}

}  // namespace lxg
