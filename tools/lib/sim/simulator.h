// The simulator's main loop: fires a VLP-16 over a World packet by packet and writes the pcap,
// the labels (labels.h states the frame contract) and a scene description.
//
// Time: t = 0 is the first firing of the capture, when the rotation is at fov_end. Packet p
// starts at p x packet period (1327.104 us single, 663.552 us dual); its timestamp field is
// start_us + floor(t) past the hour (wrapping at 3.6e9); its pcap time is the fixed epoch of
// 2024-06-01 10:00:00 UTC + start_us + t + the packet period + 20 us (sent after its last firing).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "tools/lib/sim/effects.h"
#include "tools/lib/sim/labels.h"
#include "tools/lib/sim/scene.h"
#include "tools/lib/sim/targets.h"
#include "tools/lib/sim/vlp16_model.h"

namespace lxg::sim {

struct World {
  std::string scenario;
  std::string description;
  Site site;
  std::vector<Target> targets;
  Weather weather;
  SensorEffects effects;  // real-sensor effects (effects.h), off unless a scenario sets them
};

struct SimOptions {
  std::string scenario = "default";
  std::uint64_t seed = 1;
  int frames = 100;
  double rpm = 600;
  bool dual = false;
  std::optional<WeatherKind> weather;  // overrides the scenario's
  double misaim_deg = 0;
  int min_points = 3;
  FovCdeg fov;
  CrMm cr;
  bool gps = false;                        // position packets once per second
  std::uint32_t start_us = 1'000'000'000;  // lidar time of the first firing, us past the hour
  double clear_s = 5.0;                    // no target enters the CR before this
  SensorModel sensor;
};

// Checks ranges (rpm 300..1200, frames >= 1, ...); the reason names the field.
std::optional<std::string> validate(const SimOptions& o);

// Capture length: t of the first firing after the last frame's window.
double capture_duration_us(const SimOptions& o);

// Scene rotation of a mis-aimed sensor: scene = R * sensor, R = Rz(D/4) Ry(D/2) Rx(-D)
// (a little nose-down, rolled and turned); identity for D = 0.
Mat3 misaim_rotation(double misaim_deg);

struct SimStats {
  std::uint64_t packets = 0;
  std::uint64_t position_packets = 0;
  std::uint64_t firings = 0;
  std::uint64_t returns = 0;   // non-zero channel records
  std::uint64_t weather_returns = 0;  // spurious rain/snow echoes drawn (kept or not)
  std::uint64_t pcap_bytes = 0;
  int frames = 0;
  std::uint64_t labelled_targets = 0;  // (frame, target) pairs written
  double capture_s = 0;
};

// Runs the capture over `world`. Either stream may be null.
SimStats simulate(const World& world, const SimOptions& o, std::ostream* pcap,
                  std::ostream* labels);

// PREFIX.scene.json: options, sensor pose, CR, fixed primitives, targets and their paths.
void write_scene_json(const World& world, const SimOptions& o, const SimStats& stats,
                      std::ostream* out);

}  // namespace lxg::sim
