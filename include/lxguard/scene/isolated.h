// isolated: drops foreground returns that no other foreground return backs up (learned mode,
// after the range gate, before the XZ raster).
//
// Why: once the range gate has taken the static scene out, what is left is targets and noise.
// A target's surface is hit by runs of returns: consecutive firings of one laser (every 0.1 to
// 0.4 deg) and the lasers above and below it, at nearly the same range. Snowflakes, raindrops
// and the odd stray return are hit once, alone. In the XZ projection two such strays at
// different depths can still land close enough to add up to a detection (the projection has no
// depth); in 3D they are far apart. So a foreground return is kept only when another
// foreground return of the same frame lies within `max_gap_cdeg` of azimuth, on the same laser
// or the one just above or below it in elevation, at a range no further than
// max(range_tolerance_mm, range_tolerance_pct of its range) away. Measured on the simulator's
// snow and rain scenarios (README, "Range gate"): it takes the snow's false alarms out. It is on
// by default in the config (background.isolated; this module's own default is off): the
// small-object rule and the clusters behind it (objects.h, clusters.h) must not be fed lone
// strays. (It once made a real capture's calibration self-check refuse: the lone leaks it drops
// from the other sweeps no longer widened the band where a backed-up leak of one sweep landed;
// the range gate's weak-cell rule took those leaks out, range_gate.h step 4.)
//
// What it costs in sensitivity: a target has to be hit twice. At the VLP-16's resolution a
// 0.3 m object is hit 5 to 15 times per laser within 25 m, and a lone return never made a
// detection anyway (the smoothed peak of one 5-pixel cross of colour 34 is 6, under any
// threshold the exploration picks), so nothing the XZ chain could detect is lost.
//
// Input: the frame's foreground points in firing order (the order Sweep delivers them: time,
// then laser), so the neighbours of a point are near it in the array and the search stops at
// the first one found or at the edge of the azimuth window. Cost: O(points x window), where
// the window holds only foreground returns (a few per firing at most).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/point.h"
#include "lxguard/base/status.h"

namespace lxg {

struct IsolatedParams {
  bool enabled = false;                   // acts with the range gate only (the config turns it on)
  std::uint16_t max_gap_cdeg = 60;        // 1..1000: three firings at 600 rpm, 1.5 at 1200
  std::uint16_t range_tolerance_mm = 150; // 0..10000
  std::uint8_t range_tolerance_pct = 2;   // 0..50, of the farther point's range
};
// Names the field as the config spells it ("background.isolated_gap_cdeg: ...").
Status validate(const IsolatedParams& params);

// The rank of a laser by elevation, 0 = lowest: VLP-16 and Puck Hi-Res interleave their lasers
// (ids 0, 2, .., 14 point down from the lowest, 1, 3, .., 15 up), so the laser above id 14 is 1.
inline constexpr std::uint8_t elevation_rank(std::uint8_t laser) {
  return static_cast<std::uint8_t>((laser & 1u) ? 8u + laser / 2u : laser / 2u);
}

// The laser id of an elevation rank (the inverse of elevation_rank).
inline constexpr std::uint8_t laser_of_rank(std::uint8_t rank) {
  return static_cast<std::uint8_t>(rank < 8 ? 2u * rank : 2u * (rank - 8u) + 1u);
}
static_assert(elevation_rank(laser_of_rank(3)) == 3 && elevation_rank(laser_of_rank(12)) == 12);

// Azimuth from a to b going forward (the direction of rotation), 0..35999.
inline constexpr std::uint32_t forward_cdeg(std::uint16_t a, std::uint16_t b) {
  return (static_cast<std::uint32_t>(b) + 36000u - a) % 36000u;
}

// The neighbour relation above (symmetric; the azimuth window is the caller's to check): q is on
// p's laser or the one just above or below it, at a range within the tolerance of p's.
bool backs_up(const Point& p, const Point& q, const IsolatedParams& params);

// Scratch words drop_isolated needs for `count` points: one bit per point (a byte each was the
// firmware's fourth largest buffer at kMaxFramePoints).
inline constexpr std::size_t isolated_mark_words(std::size_t count) { return (count + 31u) / 32u; }

// Compacts points[0..count) in place to the returns that have a neighbour (order kept) and
// returns how many are left. `marks` is the caller's scratch of isolated_mark_words(count) words
// (the decision of every point is taken on the whole frame before any point moves). With
// params.enabled false, keeps everything.
std::size_t drop_isolated(Point* points, std::size_t count, const IsolatedParams& params,
                          std::uint32_t* marks);

}  // namespace lxg
