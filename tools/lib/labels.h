// Ground truth written by `lxguard sim` (tools/lib/sim/README.md, "The frame contract"): one
// JSON line per FoV frame with the targets inside the CR that the sensor hit.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace lxg::tools {

struct LabelTarget {
  std::uint32_t id = 0;
  std::string cls;
  std::array<std::int32_t, 6> bbox_mm{};  // x_min, y_min, z_min, x_max, y_max, z_max
  std::uint32_t points = 0;
  std::array<std::int32_t, 3> velocity_mm_s{};
};

struct LabelFrame {
  std::uint32_t frame = 0;
  std::uint32_t t_us = 0;
  std::vector<LabelTarget> targets;
};

// Reads a labels file; false with "<path>:<line>: <what>" on the first bad line.
bool read_labels(const std::string& path, std::vector<LabelFrame>* out, std::string* error);

}  // namespace lxg::tools
