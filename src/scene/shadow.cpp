// Shadow: see include/lxguard/scene/shadow.h for the rule and why.
#include "lxguard/scene/shadow.h"

#include "lxguard/base/fixed.h"
#include "lxguard/scene/isolated.h"

namespace lxg {
namespace {

static_assert(kShadowMaxReturns <= 32, "a bit per return in a word");

// A small object's returns and, a bit per return, the evidence found for each so far.
struct Candidate {
  std::size_t object = 0;
  Point p[kShadowMaxReturns];
  std::size_t n = 0;
  bool too_many = false;
  std::uint32_t beside = 0, before = 0, after = 0;  // a nearer return within reach; on that side, across a gap
  std::size_t into = 0;                              // the largest object that gave evidence
  bool has_into = false;
  std::uint32_t all() const { return n == 32 ? 0xFFFFFFFFu : (1u << n) - 1u; }
  std::uint32_t shadowed() const { return beside | (before & after); }
  bool whole() const { return !too_many && n > 0 && shadowed() == all(); }
};

// The lasers (elevation ranks) an object's returns lie on.
struct Rows {
  std::uint8_t lo = 0xFF, hi = 0;
  void add(std::uint8_t rank) {
    if (rank < lo) lo = rank;
    if (rank > hi) hi = rank;
  }
  bool has(std::uint8_t rank) const { return rank >= lo && rank <= hi; }
};

// What q (a return of an object larger than the candidate, on the rows `rows`) tells of each of
// its returns; true when it told anything.
bool weigh(const Point& q, const Rows& rows, Candidate* c) {
  const std::uint8_t rq = elevation_rank(q.laser);
  bool any = false;
  for (std::size_t i = 0; i < c->n; ++i) {
    const Point& p = c->p[i];
    const std::uint8_t rp = elevation_rank(p.laser);
    // Within its rows (a target seen over a car's roof has rows of its own), on p's laser or one
    // next to it.
    if (!rows.has(rp) || rp + 1u < rq || rq + 1u < rp || std::uint64_t{q.distance_mm} + kShadowDepthMm > p.distance_mm)
      continue;
    const std::uint32_t fwd = forward_cdeg(p.azimuth_cdeg, q.azimuth_cdeg);
    const std::uint32_t back = 36000u - fwd;
    const std::uint32_t bit = 1u << i;
    if (fwd <= kShadowAzimuthCdeg || back <= kShadowAzimuthCdeg) {
      c->beside |= bit;
      any = true;
    }
    if (rq != rp) continue;
    if (fwd <= kShadowGapCdeg) c->after |= bit;
    if (back <= kShadowGapCdeg) c->before |= bit;
    any = any || fwd <= kShadowGapCdeg || back <= kShadowGapCdeg;
  }
  return any;
}

// The candidates (objects of at most kShadowMaxPoints, at most kMaxShadowCandidates of them)
// with their returns, and every object's rows; returns how many candidates.
std::size_t find_candidates(const ObjectList& objects, Span<const Point> foreground, Candidate* c, Rows* rows) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < objects.size() && n < kMaxShadowCandidates; ++i)
    if (objects[i].points <= kShadowMaxPoints) c[n++].object = i;
  if (n == 0) return 0;
  for (const Point& p : foreground) {
    for (std::size_t j = 0; j < objects.size(); ++j)
      if (in_object_box(p, objects[j])) rows[j].add(elevation_rank(p.laser));
    for (std::size_t k = 0; k < n; ++k) {
      Candidate& ck = c[k];
      if (ck.too_many || !in_object_box(p, objects[ck.object])) continue;
      if (ck.n == kShadowMaxReturns) {
        ck.too_many = true;
        continue;
      }
      ck.p[ck.n++] = p;
    }
  }
  return n;
}

// Whether f may hold s in its shadow: larger than s, and as long in plan as a vehicle (a car, a
// cyclist: what has windows, wheels and a long side to straddle); a pedestrian in front of
// another is not one (groups, queues: the one behind is a target of its own).
bool casts_shadows(const Object& f, const Object& s) {
  return f.points > s.points && (f.size_mm[0] >= kShadowMinLengthMm || f.size_mm[1] >= kShadowMinLengthMm);
}

// F takes S: the boxes' union, the returns' sum, the centroid weighted by the returns.
void join_into(Object* f, const Object& s) {
  const std::uint32_t n = f->points + s.points;
  for (std::size_t a = 0; a < 3; ++a) {
    if (s.bbox_mm[a] < f->bbox_mm[a]) f->bbox_mm[a] = s.bbox_mm[a];
    if (s.bbox_mm[a + 3] > f->bbox_mm[a + 3]) f->bbox_mm[a + 3] = s.bbox_mm[a + 3];
    f->size_mm[a] = f->bbox_mm[a + 3] - f->bbox_mm[a];
    if (n > 0)
      f->centroid_mm[a] = static_cast<std::int32_t>(
          div_round(std::int64_t{f->centroid_mm[a]} * f->points + std::int64_t{s.centroid_mm[a]} * s.points, n));
  }
  const std::uint32_t fx = std::uint32_t{f->box_x} + f->box_w, sx = std::uint32_t{s.box_x} + s.box_w;
  const std::uint32_t fy = std::uint32_t{f->box_y} + f->box_h, sy = std::uint32_t{s.box_y} + s.box_h;
  if (s.box_x < f->box_x) f->box_x = s.box_x;
  if (s.box_y < f->box_y) f->box_y = s.box_y;
  f->box_w = static_cast<std::uint16_t>((fx > sx ? fx : sx) - f->box_x);
  f->box_h = static_cast<std::uint16_t>((fy > sy ? fy : sy) - f->box_y);
  f->points = n;
}

}  // namespace

std::size_t join_shadows(ObjectList* objects, Span<const Point> foreground) {
  const std::size_t count = objects->size();
  if (count < 2) return 0;
  Candidate c[kMaxShadowCandidates];
  Rows rows[kMaxObjects];
  const std::size_t nc = find_candidates(*objects, foreground, c, rows);
  if (nc == 0) return 0;
  // One pass: each return of each object against the candidates smaller than it.
  for (const Point& q : foreground) {
    for (std::size_t j = 0; j < count; ++j) {
      const Object& f = (*objects)[j];
      if (!in_object_box(q, f)) continue;
      for (std::size_t k = 0; k < nc; ++k) {
        Candidate& ck = c[k];
        if (ck.too_many || ck.object == j || !casts_shadows(f, (*objects)[ck.object]) || !weigh(q, rows[j], &ck)) continue;
        if (!ck.has_into || f.points > (*objects)[ck.into].points) ck.into = j;
        ck.has_into = true;
      }
    }
  }
  bool gone[kMaxObjects] = {};
  std::size_t joined = 0;
  for (std::size_t k = 0; k < nc; ++k) {
    const Candidate& ck = c[k];
    if (!ck.whole() || !ck.has_into || gone[ck.into]) continue;
    join_into(&(*objects)[ck.into], (*objects)[ck.object]);
    gone[ck.object] = true;
    ++joined;
  }
  if (joined == 0) return 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < count; ++i)
    if (!gone[i]) (*objects)[n++] = (*objects)[i];
  while (objects->size() > n) objects->pop_back();
  return joined;
}

}  // namespace lxg
