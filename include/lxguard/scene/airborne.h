// airborne: a small object with free space under it is weather, not an obstacle (issue 18).
//
// In heavy snow, clumps of flakes (0.1..0.25 m) drift through the CR for a few tenths of a
// second; each is hit by a run of one laser (4 to 14 returns, strong by the persistence rule's
// count, persistence.h) and lives 2..5 sweeps while it drifts, so neither the count nor the
// lifetime tells it from a 0.3 m object on the track. Where it is does: a clump floats, a thing
// on the track stands on the ground. The sensor shows that directly: the laser just below the
// object's lowest returns, at the same azimuth, passes under the object and goes on to the
// static surface it met during calibration, well beyond the object. Under a rock, a bag or a
// dog on the ground that laser meets the ground (or the object) first.
//
// The rule, per object (after the 3D segments, before the persistence rule):
//   - inside: not within edge_mm (detect.persist_edge_mm, 1000) of the CR's x or y side
//     (persistence.h near_cr_side): a target walking in shows a few returns first, and what
//     stands under it may lie outside the CR, where the foreground is not looked at;
//   - small: every extent at most max_size_mm (300: the largest clump, with its scatter);
//     anything larger is never airborne;
//   - not low: its lowest return at least min_height_mm (300) above the CR's floor (the CR's
//     floor lies at or just above the ground, the paper's; a low object is judged on the ground);
//   - free space below: of its returns on its lowest laser (by elevation), at least half have, on
//     the laser just below at the same azimuth, either a static range farther than the return by
//     min_height_mm / sin(elevation) (that ray passes under the object and is still that high
//     over the surface it meets: the flat-ground reading of the height of the gap), or, for a
//     rising laser, by kRisingFreeRunMm, or no return in any calibration sweep (open sky: the ray
//     met nothing in the CR), and in this sweep no foreground return of that laser within
//     kSideClearMm either side up to that range (what stands under it now: legs, or a car in
//     front of them); the lowest laser has nothing below and is never airborne.
// An airborne object is left out: it raises nothing and is not tracked (counted in the report).
//
// Why a dark object on the track still alarms: an object standing on the ground that is no
// taller than min_height_mm + the lasers' spacing at its range can never be judged airborne
// (the laser below its lowest return meets the ground in front of it), whatever its
// reflectivity; a taller one whose lower part drops out on the laser below would need every
// ray of its bottom row to drop out, and its size within max_size_mm. The lower laser's current
// return is not asked (the ground under the CR's floor is cropped away): the rule reads the
// static scene only, so a sensor knocked out of aim is caught by the model check, not here.
//
// Cost: for each small object, one pass over the foreground points (its box) and one gate
// lookup per bottom-row return; nothing is allocated or kept between sweeps.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/scene/objects.h"
#include "lxguard/scene/persistence.h"
#include "lxguard/scene/range_gate.h"

namespace lxg {

struct AirborneParams {
  std::uint16_t max_size_mm = 300;    // an object larger on any axis is never airborne; 0: rule off
  std::uint16_t min_height_mm = 300;  // the gap under it, and its lowest return over the CR floor
  bool enabled() const { return max_size_mm > 0; }
};
// Names the field as the config spells it ("detect.airborne_size_mm: ...").
Status validate(const AirborneParams& params);

// The laser below must be clear this far either side of the object's returns (no foreground
// return of it there): a torso over legs, a pedestrian's upper body over the car in front of his
// legs, has something under it within a stride; a clump has nothing.
inline constexpr std::uint32_t kSideClearMm = 300;
// A rising laser (elevation >= 0) is above the sensor's own height at every range: a free run
// of this much beyond the object is enough.
inline constexpr std::uint32_t kRisingFreeRunMm = 500;

// The range beyond a return at which the static surface of the laser below must lie, for a gap
// of `height_mm` under the return (VLP-16 lasers 2 deg apart from -15 deg; `rank` is the lower
// laser's elevation rank, isolated.h); 0 for rank >= 8 (rising: kRisingFreeRunMm applies).
std::uint32_t free_run_mm(std::uint8_t lower_rank, std::uint32_t height_mm);

// Where the rule looks: the CR's floor (z minimum) and plan sides, and the side distance.
struct AirborneScene {
  std::int32_t floor_mm = 0;
  PlanBox cr;
  std::uint16_t edge_mm = 0;
};

// Whether object o (its returns: the foreground points in its box) floats with free space
// under it, by the rule above.
bool airborne(const Object& o, Span<const Point> foreground, const RangeGate& gate, const AirborneScene& scene,
              const AirborneParams& params);

// Removes the airborne objects from *objects (order kept); returns how many. Nothing happens
// with the rule off or an invalid gate.
std::size_t drop_airborne(ObjectList* objects, Span<const Point> foreground, const RangeGate& gate,
                          const AirborneScene& scene, const AirborneParams& params);

}  // namespace lxg
