// tilt: evidence that a shaken mast explains must persist before it alarms (issue 18).
//
// Why: a knock tilts the sensor by 0.1 to 0.3 deg for a second or so (the vibration scenario).
// The range gate tolerates the range change a tilt gives on smooth receding surfaces
// (range_gate.h, kRangeGateTiltCdeg: the ray turns tilt / gap of the way to its neighbour in
// elevation), but not an edge between two rays: the -7 deg laser passes just over a rail top at
// 11.2 m onto the ground at 15.1 m, and a small tilt puts it on the rail top, 4 m in front of its
// learned range: 5 to 8 returns along the rail, an object (on tuning seeds 1..3, 9 of the 11
// false sweeps). A tolerance that covered it would hide everything between the two rays' rings
// for good; one sweep cannot tell a rail top seen by a tilted ray from a 0.3 m object lying on
// the rail. What they share is where the return lies: no nearer than the static surface the
// laser next to it in elevation sees at that azimuth (the rail top the laser below meets), and
// in front of its own ray's. Such a return is *tilt-explained*: the ray may have dipped onto what
// its neighbour sees.
//
// The rule: an object of at most kTiltMaxPoints returns, all of them tilt-explained, is weak for the persistence rule
// (persistence.h), whatever its size: it alarms once it is seen in sweeps_m of the last sweeps_n
// sweeps. A knock's swing (2.5 Hz) puts a ray on the edge for a sweep or two of each swing; a
// thing lying there is seen in every sweep and alarms 2 sweeps later (the persistence rule's
// latency). Anything with a return the tilt cannot explain (a body above the rail's ring, a car)
// alarms at once as before. Tilt-explained (RangeGate::tilt_explained): the cell's static range
// is more than kTiltEdgeMm behind the nearest static range of the lasers just above and below it
// in elevation (at the point's azimuth bin and the two beside it), and the return lies no nearer
// than that range less the gate's margin.
//
// Cost: nothing without objects; per object, one pass over the foreground (its box) and a few
// table reads per return in it. No state of its own.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/scene/objects.h"
#include "lxguard/scene/range_gate.h"

namespace lxg {

// The depth of an edge between two rays that a tilt can put a ray across (less is covered by
// the gate's own tilt tolerance on smooth surfaces).
inline constexpr std::uint32_t kTiltEdgeMm = 1000;
// The most returns a tilt-explained object has: the longest run a knock put on a rail top on the
// tuning seeds was 8; a person lying down between the rails (12 and more, in every sweep from the
// moment he lies down, first seen as a new candidate) alarms at once, as before.
inline constexpr std::uint32_t kTiltMaxPoints = 8;

// Whether every return of o (the foreground points in its box; at least one) is tilt-explained.
bool tilt_explained(const Object& o, Span<const Point> foreground, const RangeGate& gate);

// tilted[i] for each object (objects.size() entries): tilt_explained(objects[i], ..).
void mark_tilt_explained(Span<const Object> objects, Span<const Point> foreground, const RangeGate& gate, bool* tilted);

}  // namespace lxg
