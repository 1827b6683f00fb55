// Deterministic random numbers for the simulator: the same seed gives the same bytes on every
// run (no std::random_device, no distribution objects whose output the library may change).
//
// Rng is xoshiro256** seeded through splitmix64. Independent streams (Stream) keep the noise
// sources apart, so that turning rain on does not move the pedestrians. hash_unit() gives a
// per-event number that does not depend on the order of the ray search (pass-through tests).
#pragma once

#include <cmath>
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
  // Standard normal (Marsaglia's polar method; the second value of each pair is kept for the
  // next call, which is part of the generator's state).
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }
  double exponential(double mean) { return -mean * std::log(1.0 - uniform()); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace lxg::sim
