#include "tools/lib/sim/effects.h"

#include <algorithm>
#include <cmath>

namespace lxg::sim {

namespace {
// Draw streams of their own (rng.h numbers 1..4), so that an effect never changes the draws of
// the scenario, the site, the sensor or the weather.
constexpr auto kVibrationStream = static_cast<Stream>(5);
constexpr auto kClumpStream = static_cast<Stream>(6);
}  // namespace

double Vibration::max_tilt_deg(double duration_s) const {
  if (!enabled) return 0;
  return 3.5 * jitter_deg + knock_hi_deg + drift_deg_per_min * duration_s / 60.0;
}

VibrationPath::VibrationPath(const Vibration& v, std::uint64_t seed, double duration_s, int sweeps) : v_(v) {
  if (!v.enabled) return;
  Rng rng(seed, kVibrationStream);
  jitter_pitch_.resize(static_cast<std::size_t>(std::max(sweeps, 1)) + 1);
  jitter_roll_.resize(jitter_pitch_.size());
  for (std::size_t i = 0; i < jitter_pitch_.size(); ++i) {
    jitter_pitch_[i] = v.jitter_deg * rng.gaussian();
    jitter_roll_[i] = v.jitter_deg * rng.gaussian();
  }
  if (v.knocks_per_min > 0)
    for (double t = rng.exponential(60.0 / v.knocks_per_min); t < duration_s; t += rng.exponential(60.0 / v.knocks_per_min))
      knocks_.push_back({t, rng.uniform(v.knock_lo_deg, v.knock_hi_deg), rng.uniform(0, 2 * kPi), rng.uniform(0, 2 * kPi)});
}

void VibrationPath::at(double t_s, int sweep, double* pitch_deg, double* roll_deg) const {
  *pitch_deg = 0;
  *roll_deg = 0;
  if (!v_.enabled) return;
  const std::size_t i = std::min(static_cast<std::size_t>(std::max(sweep, 0)), jitter_pitch_.size() - 1);
  *pitch_deg = jitter_pitch_[i] + v_.drift_deg_per_min * t_s / 60.0;
  *roll_deg = jitter_roll_[i];
  for (const Knock& k : knocks_) {
    const double dt = t_s - k.t_s;
    if (dt < 0 || dt > 6 * v_.knock_decay_s) continue;
    // A damped swing that starts at its full amplitude (the knock) and rings down.
    const double a = k.amp_deg * std::exp(-dt / v_.knock_decay_s) * std::cos(2 * kPi * v_.knock_hz * dt + k.phase * 0.1);
    *pitch_deg += a * std::cos(k.axis_rad);
    *roll_deg += a * std::sin(k.axis_rad);
  }
}

ClumpField::ClumpField(const SnowClumps& c, std::uint64_t seed, double duration_s) : c_(c) {
  if (!(c.per_s > 0)) return;
  Rng rng(seed, kClumpStream);
  for (double t = rng.exponential(1.0 / c.per_s); t < duration_s; t += rng.exponential(1.0 / c.per_s)) {
    Clump k;
    k.born_s = t;
    k.life_s = rng.uniform(c.life_lo_s, c.life_hi_s);
    k.radius_m = 0.5 * rng.uniform(c.size_lo_m, c.size_hi_m);
    k.p0 = {rng.uniform(c.lo.x, c.hi.x), rng.uniform(c.lo.y, c.hi.y), rng.uniform(c.lo.z, c.hi.z)};
    // Wind along the track with gusts across it; the flakes fall slowly.
    k.v = {rng.uniform(0.5, 2.5), rng.uniform(-0.5, 0.5), -rng.uniform(0.5, 1.2)};
    clumps_.push_back(k);
  }
}

void ClumpField::alive(double t_s, std::vector<Prim>* out) const {
  const double max_life = c_.life_hi_s;
  auto it = std::lower_bound(clumps_.begin(), clumps_.end(), t_s - max_life,
                             [](const Clump& k, double t) { return k.born_s < t; });
  for (; it != clumps_.end() && it->born_s <= t_s; ++it) {
    const double age = t_s - it->born_s;
    if (age > it->life_s) continue;
    const Vec3 p{it->p0.x + it->v.x * age, it->p0.y + it->v.y * age, it->p0.z + it->v.z * age};
    out->push_back(make_sphere(p, it->radius_m, Material{c_.reflectivity, c_.pass_prob, 0.0}, kOwnerWeather));
  }
}

}  // namespace lxg::sim
