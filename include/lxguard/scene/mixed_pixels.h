// mixed_pixels: drops the in-between returns at a target's depth edges (learned mode, behind the
// range gate, after the isolated filter; on with it).
//
// Why: the laser's footprint (about 3 mrad, 0.17 deg across) is not a line. Where it straddles
// a silhouette, part of the pulse comes back from the near surface and part from the one behind,
// and the sensor reports one range in between: a point on neither surface, floating in the
// silhouette's shadow (a "mixed pixel"). It lies in front of the static surface its ray saw, so
// the range gate lets it through, and since it sits metres behind the target on its ray it falls
// outside the target's box in the XZ projection: a second object that is not there. Several of
// them, on the lasers above and below along a vertical edge or in the gaps of a see-through
// target (a car's windows, a bicycle's wheels), back each other up and pass the isolated filter.
// On the mixed-pixels scenario (tuning seeds 1..3) they made 6 of the 12 false-alarm sweeps, at
// the edges of cars and cyclists (the rest: runs of them in a see-through target's gaps, and
// targets whose near side is outside the CR, cropped before the gate).
//
// The rule, from the beam's geometry: a foreground return is a mixed pixel when the next firing
// of the same laser on either side (within kMixedPixelWindowCdeg of azimuth) has a foreground
// return nearer than it by more than kMixedPixelJumpMm (it is the first firing past the near
// side of a depth edge: at 600 rpm the firings are 0.2 deg apart, more than half the footprint,
// so only that firing straddles the edge), and no return of its laser within
// kMixedPixelSurfaceCdeg continues it at its range (the isolated filter's tolerance): a beam that
// straddles an edge gives one return per laser, a surface behind the edge gives a run.
// Measured (tuning seeds): without that last condition the rule took the one or two returns per
// laser by which a pedestrian passing behind a stalled car or a post is seen (the 14 scenarios'
// seeds 1, 2: 74 -> 103 missed frames; with it 78); a larger jump (1 m) changed neither; the same
// test against the gate's static cells beside a post cost more still (162 missed frames), and the
// static scene's own mixed pixels were there during calibration anyway, so only foreground edges
// count.
//
// Input: the foreground points in firing order (isolated.h's order); compacted in place, order
// kept, no scratch: a point is judged against the points after it (untouched yet) and the kept
// points before it (a mixed pixel is neither an edge nor a surface for another). Cost:
// O(points x window) over the foreground only.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/point.h"
#include "lxguard/scene/isolated.h"

namespace lxg {

// The window: one firing step at 600 rpm (20 cdeg) and a margin for the azimuth's jitter; at
// 300 rpm it reaches two firings (0.1 deg apart, within the footprint). The jump: a return less
// than this behind its neighbour is the same surface within the isolated filter's and the gate's
// tolerances (and the simulator's edge threshold, tools/lib/sim/effects.h).
inline constexpr std::uint32_t kMixedPixelWindowCdeg = 25;
inline constexpr std::uint32_t kMixedPixelJumpMm = 300;
// A run: two firings at 600 rpm and a margin for the azimuth's jitter.
inline constexpr std::uint32_t kMixedPixelSurfaceCdeg = 45;

// Compacts points[0..count) in place to the returns that are not mixed pixels (order kept);
// returns how many are left. `params` gives the range tolerance of "continues it" (its
// range_tolerance_mm and _pct; enabled is the caller's business).
std::size_t drop_mixed_pixels(Point* points, std::size_t count, const IsolatedParams& params);

}  // namespace lxg
