// Synthetic level-crossing frames for the kernel benchmarks and the golden files (no OpenCV
// needed): a VLP-16 (16 lasers, -15..15 deg, 0.2 deg azimuth steps = 600 rpm, front half-turn)
// ray-cast against axis-aligned boxes on flat ground, giving the sparse images the detector sees
// (a few hundred CR points). Not the project's simulator (that is `lxguard sim`); just enough
// realism for goldens and timing.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "lxguard/base/point.h"

namespace lxg::ref {

struct Box3 {
  double x0, x1, y0, y1, z0, z1;  // metres, sensor frame
};

struct Scene {
  std::vector<Box3> boxes;
  double ground_z = -1.8;  // metres below the sensor
};

// The golden background: fence posts, a barrier and a signal cabinet.
Scene background_scene();
// The background plus `pedestrians` people and `cars` cars placed at random.
Scene crossing_scene(std::mt19937& rng, int pedestrians, int cars);
// Points inside the default CR (x -12.5..12.5 m, y 3..14 m, z -1.7..2.3 m), in mm.
std::vector<Point> scan_scene(const Scene& scene, std::mt19937& rng);

}  // namespace lxg::ref
