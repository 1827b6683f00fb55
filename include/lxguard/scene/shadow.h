// shadow: a small object seen only on the rays at and just past the silhouette of a nearer
// object is part of that object's depth edge, not an object of its own (issue 18).
//
// Why: where a beam's footprint straddles a silhouette (a car's side, a cyclist's back), a real
// sensor reports one range in between the two surfaces (a mixed pixel), a point on neither; and
// rays through a vehicle's see-through parts (windows, between the wheels) meet what lies behind
// it. A few such returns metres behind a car line up into a segment of 3 to 9 returns, which the
// XZ chain keeps as a box of its own: an object that matches no target (the mixed-pixels
// scenario's false sweeps: on tuning seeds 1..3, 7 of 10 false objects were such a second object
// behind a car or cyclist on the same rays; the other 3 are in-between returns of cars whose near
// side lies outside the CR, cropped before the gate, so nothing in the sweep shows that edge).
// In one sweep an in-between return and a thin sliver of a real target behind the edge look the
// same (dropping such returns, tried last session, lost stalled-car and night-rain frames), so
// the rule never drops anything: the shadow object joins the object in front. The alarm stands
// (the object in front raises it), and the joined object's box covers both, so a target partly
// hidden behind the one in front is still covered.
//
// The rule, per object S of at most kShadowMaxPoints returns (the foreground points in its box,
// at most kShadowMaxReturns of them; the first kMaxShadowCandidates such objects of a sweep):
// every return p of S lies behind a larger object F (more returns than S, at least
// kShadowMinLengthMm long in plan: a vehicle, a cyclist; pedestrians in a group each stay
// objects of their own, the object metrics' recall fell 0.936 -> 0.915 without it): p's laser is, by
// elevation, between F's lowest and highest lasers (a target seen over a car's roof or under its
// body has rows of its own and stays apart), and a return q of F is at least kShadowDepthMm
// nearer than p and
//   - on p's laser or a laser next to it, within kShadowAzimuthCdeg of p's azimuth (the firing
//     one step past the silhouette; the roof over a window, the door under it), or
//   - on p's laser, one such return on either side of p within kShadowGapCdeg (a gap through the
//     object: a window, between a cyclist's wheels; the two sides may be two objects).
// Then S joins the largest object that gave evidence:
// the boxes' union, the returns' sum, the centroid weighted by them. Ranges, azimuths and lasers
// are the sensor's own (before the mounting pose), so the rule does not depend on the pose.
//
// Cost: with no small object beside another, one loop over the objects. Otherwise one pass over
// the foreground for the candidates' returns and one that checks every return against each
// object's box (and, inside a larger one, against the candidates' returns). No state between
// sweeps; nothing allocated.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/scene/objects.h"

namespace lxg {

inline constexpr std::uint32_t kShadowMaxPoints = 12;
inline constexpr std::size_t kShadowMaxReturns = 24;
inline constexpr std::size_t kMaxShadowCandidates = 8;
inline constexpr std::uint32_t kShadowAzimuthCdeg = 50;
inline constexpr std::uint32_t kShadowGapCdeg = 150;
inline constexpr std::uint32_t kShadowDepthMm = 300;
// The plan length (x or y extent) of an object that casts shadows: a vehicle's or a cyclist's
// (segments.h's kVehicleMinLengthMm); a pedestrian in a group does not.
inline constexpr std::int32_t kShadowMinLengthMm = 1200;

// Joins every object in the shadow of larger ones (the rule above) into the largest of them
// (order kept, the joined one removed); returns how many were joined.
std::size_t join_shadows(ObjectList* objects, Span<const Point> foreground);

}  // namespace lxg
