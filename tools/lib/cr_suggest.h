// `lxguard calibrate --suggest-cr`: the CR floor the paper sets by hand. The paper raises the
// CR's lower z until the ground returns are out of it (the ground would otherwise fill the
// image's bottom rows and scatter with every sweep); here the same is read off the calibration
// sweeps' CR points:
//
//   - histogram of z over the CR, in kBinMm bins, in returns per sweep;
//   - the ground is the densest bin in the lowest third of the CR's z range, provided it looks
//     like a horizontal surface: at least kLayerFactor times the median of the non-empty bins
//     and kMinLayerReturns returns per sweep (walls and posts spread their returns over many
//     bins, the ground puts them in one or two), hit by at least kMinLayerLasers lasers with
//     10 % of its returns each (the rings of one laser on a wall also make a dense bin, but of
//     one laser: on a horizontal surface every laser that reaches it lands at the same z);
//   - the layer extends up and down while bins hold at least a quarter of its peak, and is at
//     most kMaxLayerMm thick (else it is clutter, not ground);
//   - the suggested floor is the layer's top plus kClearanceMm (range noise of a few cm moves
//     ground returns up and down).
// Only raising is suggested: a ground below the CR cannot be seen here, and then the floor is
// already right.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "lxguard/base/point.h"

namespace lxg::tools {

struct CrFloorSuggestion {
  static constexpr std::int32_t kBinMm = 20;
  static constexpr std::int32_t kClearanceMm = 40;
  static constexpr double kLayerFactor = 4.0;
  static constexpr double kMinLayerReturns = 20.0;
  static constexpr int kMinLayerLasers = 3;
  static constexpr std::int32_t kMaxLayerMm = 200;

  bool ground_found = false;
  std::int32_t ground_bottom_mm = 0;  // the layer's bins: [bottom, top)
  std::int32_t ground_top_mm = 0;
  double ground_peak = 0;             // returns per sweep in the peak bin
  std::int32_t floor_mm = 0;          // suggested cr_mm.z min (the current one when no ground)
  double returns_per_sweep = 0;       // CR returns now
  double removed_per_sweep = 0;       // below the suggested floor
  double remaining_per_sweep = 0;     // static returns left inside
};

// The CR points of `sweeps` sweeps (all together, z and laser used), for the CR `cr`.
CrFloorSuggestion suggest_cr_floor(const std::vector<Point>& points, int sweeps, const CrConfig& cr);

// One line: "suggested cr_mm.z: [-1580, 2300] (ground layer ...)".
std::string describe(const CrFloorSuggestion& s, const CrConfig& cr);

}  // namespace lxg::tools
