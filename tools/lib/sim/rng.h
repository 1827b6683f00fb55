// Deterministic random numbers for the simulator: the same seed gives the same bytes on every
// run (no std::random_device, no distribution objects whose output the library may change).
//
// Rng is xoshiro256** seeded through splitmix64. Independent streams (Stream) keep the noise
// sources apart, so that turning rain on does not move the pedestrians. hash_unit() gives a
// per-event number that does not depend on the order of the ray search (pass-through tests).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace lxg::sim {

// splitmix64's finaliser: a bijective mix of 64 bits.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The top 53 bits as a double in [0, 1).
constexpr double unit_from_bits(std::uint64_t v) {
  return static_cast<double>(v >> 11) * 0x1.0p-53;
}

// A number in [0, 1) from two keys (an event and an object).
constexpr double hash_unit(std::uint64_t a, std::uint64_t b) {
  return unit_from_bits(mix64(a * 0x9e3779b97f4a7c15ULL ^ mix64(b + 0x632be59bd9b4e019ULL)));
}

enum class Stream : std::uint64_t {
  kScenario = 1,  // which targets, when, where, how fast
  kSite = 2,      // fixed surroundings: ground roughness, vegetation phases
  kSensor = 3,    // range noise, dropouts, reflectivity noise
  kWeather = 4,   // rain and snow returns
};

inline constexpr std::size_t kQuantiles = 4096;

// Phi^-1((i + 0.5) / kQuantiles), by bisection on erfc (once, at first use).
inline const std::array<double, kQuantiles>& normal_quantiles() {
  static const std::array<double, kQuantiles> table = [] {
    std::array<double, kQuantiles> t{};
    for (std::size_t i = 0; i < kQuantiles; ++i) {
      const double target = (static_cast<double>(i) + 0.5) / kQuantiles;
      double lo = -8, hi = 8;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < target ? lo : hi) = mid;
      }
      t[i] = 0.5 * (lo + hi);
    }
    return t;
  }();
  return table;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed, Stream stream = Stream::kScenario) {
    std::uint64_t s = seed ^ mix64(static_cast<std::uint64_t>(stream) * 0x5851f42d4c957f2dULL);
    for (auto& w : s_) {
      s += 0x9e3779b97f4a7c15ULL;
      w = mix64(s);
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  double uniform() { return unit_from_bits(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  // Integer in [lo, hi].
  int range(int lo, int hi) {
    const int n = hi - lo + 1;
    int v = lo + static_cast<int>(uniform() * n);
    return v > hi ? hi : v;
  }
  // Standard normal by inverting the normal CDF through a table (4096 quantiles, linear in
  // between): one draw, no logarithm, the same values on every run. Tails stop at +-3.5 sigma,
  // which the range noise clips at anyway.
  double gaussian() {
    const auto& q = normal_quantiles();
    const double p = uniform() * (kQuantiles - 1);
    const auto i = static_cast<std::size_t>(p);
    const double f = p - static_cast<double>(i);
    return i + 1 < kQuantiles ? q[i] + (q[i + 1] - q[i]) * f : q[i];
  }
  double exponential(double mean) { return -mean * std::log(1.0 - uniform()); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace lxg::sim
