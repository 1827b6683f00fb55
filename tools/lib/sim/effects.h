// What real sensors and sites do that the base model (vlp16_model.h) does not: each an option of
// the World, off by default (so existing scenarios and their golden files stay identical), used
// by the scenarios that are about it (scenarios.cpp: mixed-pixels, vibration, dark-targets,
// snow-clumps, real-site).
//
//   - Mixed pixels: the beam's footprint (about 3 mrad, 0.17 deg wide) straddling a silhouette
//     edge gives one return at a range in between the two surfaces, with some probability.
//   - Vibration: the mast moves the sensor: a small pose jitter per sweep, occasional knocks
//     (a damped swing of 0.1..0.3 deg: a truck, a gust) and a slow drift.
//   - Snow clumps: drifting clumps of flakes (0.1..0.25 m) that live a few tenths of a second,
//     partly see-through, on top of the spurious per-ray snow returns of the weather.
// (Dark targets need no effect here: the return model already loses dark surfaces more often;
// the dark-targets scenario dresses its targets in reflectivity 2..6.)
#pragma once

#include <cstdint>
#include <vector>

#include "tools/lib/sim/geometry.h"
#include "tools/lib/sim/rng.h"

namespace lxg::sim {

struct MixedPixels {
  double prob = 0;              // chance per firing that straddles an edge (0: off)
  double footprint_deg = 0.17;  // azimuth offset of the beam's other edge
  double min_jump_m = 0.3;      // depth difference that makes an edge
};

struct Vibration {
  bool enabled = false;
  double jitter_deg = 0.02;       // sigma of the per-sweep pose jitter (pitch and roll)
  double knocks_per_min = 6;      // Poisson rate of knocks
  double knock_lo_deg = 0.1, knock_hi_deg = 0.3;
  double knock_hz = 2.5;          // the mast's swing
  double knock_decay_s = 0.6;     // its amplitude's time constant
  double drift_deg_per_min = 0.05;  // slow pitch drift (thermal, settling)
  // The largest tilt it can give over `duration_s` (for the caster's elevation bands).
  double max_tilt_deg(double duration_s) const;
};

struct SnowClumps {
  double per_s = 0;  // clumps born per second in the box below (0: off)
  double size_lo_m = 0.1, size_hi_m = 0.25;
  double life_lo_s = 0.2, life_hi_s = 0.5;
  double pass_prob = 0.45;        // flakes: a ray goes through about this often
  double reflectivity = 25;
  Vec3 lo{-12, 1, -1.8}, hi{12, 15, 2.4};  // where they are born, scene frame (m)
};

struct SensorEffects {
  MixedPixels mixed;
  Vibration vibration;
  SnowClumps clumps;
};

// The sensor's pose offset from vibration at time t (s) in sweep `sweep`: pitch (about x),
// roll (about y), degrees. Knocks and jitter are drawn once per capture from `seed`.
class VibrationPath {
 public:
  VibrationPath() = default;
  VibrationPath(const Vibration& v, std::uint64_t seed, double duration_s, int sweeps);
  bool enabled() const { return v_.enabled; }
  void at(double t_s, int sweep, double* pitch_deg, double* roll_deg) const;

 private:
  struct Knock {
    double t_s, amp_deg, axis_rad, phase;
  };
  Vibration v_;
  std::vector<Knock> knocks_;
  std::vector<double> jitter_pitch_, jitter_roll_;  // per sweep
};

// The clumps of one capture, drawn once from `seed`; alive(t) poses those alive at t as
// partly see-through spheres owned by the weather (never labelled).
class ClumpField {
 public:
  ClumpField() = default;
  ClumpField(const SnowClumps& c, std::uint64_t seed, double duration_s);
  bool enabled() const { return !clumps_.empty(); }
  void alive(double t_s, std::vector<Prim>* out) const;

 private:
  struct Clump {
    double born_s, life_s, radius_m;
    Vec3 p0, v;
  };
  SnowClumps c_;
  std::vector<Clump> clumps_;  // by birth time
};

}  // namespace lxg::sim
