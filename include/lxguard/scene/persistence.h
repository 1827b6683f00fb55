// persistence: evidence that rests on a few returns must persist before it alarms (issue 18).
//
// Behind the range gate the small-object rule and the clusters (objects.h, clusters.h) make an
// object of 3 evidence returns: that is what finds a dark 0.3 m object on the track, and also
// what a snow clump, a mixed-pixel edge return or a grazing rail shaken past the gate's margin
// makes for one to a few sweeps. One sweep cannot tell them apart; a few can: a thing on the
// track is still there in the next sweeps, most clutter is not.
//
// The rule, per object the XZ chain kept (before the 3D segments split it, so `lxguard explore`
// applies it to the same objects):
//   - weak: fewer than weak_points CR returns in its box, or flagged by the caller (step's
//     weak_anyway: an object a shaken mast explains, tilt.h). Strong objects alarm at once.
//   - entering: its box comes within edge_mm of the CR's x or y side. It alarms at once: a
//     target walking or driving in shows a few returns first (most of what a delay would cost
//     on the simulator's traffic, seeds 1..20), and clutter rarely sits on the CR's side.
//   - an object without points (a kept box whose points all left: objects.h) alarms at once:
//     nothing to judge it by, and a safety system does not wait on what it cannot judge.
//   - otherwise it alarms when an object was seen near it (centroid within radius_mm of where the
//     candidate was last seen, nearest first) in at least sweeps_m of the last sweeps_n sweeps,
//     this one included. A candidate that alarmed once stays confirmed while it is seen at
//     least once every sweeps_n sweeps: a target that thins out (walking away, turning
//     end-on) does not stop alarming, and a moving one is followed (its candidate moves with
//     it; radius_mm allows 8 m/s at 10 Hz).
// Added latency: a weak, static target seen in every sweep alarms at its sweeps_m-th sweep
// (sweeps_m - 1 sweeps later than without the rule; 2 at the defaults); strong and entering
// targets at once. The eval's first-detection latency per class measures it (README).
//
// A frame not fully seen (frame_ok false) is not judged: everything in it alarms and the
// candidates are left as they were (the alarm's rule: objects in a fault frame still raise it).
// When the candidate table is full a new weak object alarms at once (and is counted), never
// held unremembered.
//
// State: at most kMaxPersistCandidates candidates of 16 bytes (1 KB), static in the object.
// Cost: at most kMaxObjects x kMaxPersistCandidates distance checks a sweep.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/limits.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/scene/objects.h"

namespace lxg {

inline constexpr std::size_t kMaxPersistCandidates = 2 * kMaxObjects;
inline constexpr std::uint8_t kMaxPersistSweeps = 8;  // the sweeps of a candidate's history byte

struct PersistenceParams {
  std::uint8_t weak_points = 4;   // an object of fewer CR returns is weak; 0 turns the rule off
  std::uint8_t sweeps_m = 3;      // seen in at least M ...
  std::uint8_t sweeps_n = 4;      // ... of the last N sweeps (1 <= M <= N <= 8)
  std::uint16_t radius_mm = 800;  // where it must be seen again (centroid distance, 3D)
  std::uint16_t edge_mm = 1000;   // within this of the CR's x or y side: entering (0: no exception)
  bool enabled() const { return weak_points > 0; }
};

// The CR's plan sides (mm), for the entering exception.
struct PlanBox {
  std::int32_t x_min_mm = 0, x_max_mm = 0, y_min_mm = 0, y_max_mm = 0;
};

// Whether o's box comes within edge_mm of the CR's x or y side (edge_mm 0: never): where a
// target walks or drives in, seen by a few returns first, and part of it may lie outside the CR.
bool near_cr_side(const Object& o, const PlanBox& cr, std::uint16_t edge_mm);

// Names the field as the config spells it ("detect.persist_sweeps: ...").
Status validate(const PersistenceParams& params);

class Persistence {
 public:
  // Takes effect at once and forgets every candidate.
  Status configure(const PersistenceParams& params, const PlanBox& cr);
  const PersistenceParams& params() const { return params_; }
  // Forgets every candidate (a new model, a new stream).
  void reset() { count_ = 0; }

  // One sweep's objects: sets alarm_now[i] (objects.size() entries) for the objects that alarm
  // in this sweep and returns how many are held. With the rule off everything alarms.
  // weak_anyway (null: none), an entry per object: weak whatever its size or place (tilt.h).
  std::size_t step(Span<const Object> objects, bool frame_ok, bool* alarm_now, const bool* weak_anyway = nullptr);

  std::size_t candidates() const { return count_; }
  std::uint64_t table_full_total() const { return table_full_; }  // weak objects let through unremembered

 private:
  struct Candidate {
    std::int32_t centroid_mm[3];
    std::uint8_t seen;       // bit k: seen k sweeps ago
    std::uint8_t confirmed;  // alarmed once
    std::uint8_t pad[2];
  };
  static_assert(sizeof(Candidate) == 16);

  bool strong(const Object& o) const;
  int nearest(const Object& o, const bool* taken) const;

  PersistenceParams params_{};
  PlanBox cr_{};
  Candidate cand_[kMaxPersistCandidates] = {};
  std::size_t count_ = 0;
  std::uint64_t table_full_ = 0;
};

}  // namespace lxg
