#include "lxguard/scene/persistence.h"

namespace lxg {
namespace {

Status bad(const char* reason) { return Status(StatusCode::kInvalidArgument, reason); }

}  // namespace

Status validate(const PersistenceParams& p) {
  if (p.sweeps_n == 0 || p.sweeps_n > kMaxPersistSweeps)
    return bad("detect.persist_sweeps: N (the second) must be 1..8");
  if (p.sweeps_m == 0 || p.sweeps_m > p.sweeps_n)
    return bad("detect.persist_sweeps: M (the first) must be 1..N");
  if (p.radius_mm == 0) return bad("detect.persist_radius_mm: must be 1..65535");
  return Status::ok();
}

Status Persistence::configure(const PersistenceParams& params, const PlanBox& cr) {
  LXG_TRY(validate(params));
  params_ = params;
  cr_ = cr;
  reset();
  return Status::ok();
}

bool near_cr_side(const Object& o, const PlanBox& cr, std::uint16_t edge_mm) {
  const std::int64_t e = edge_mm;
  if (e == 0) return false;
  // bbox_mm: x_min, y_min, z_min, x_max, y_max, z_max.
  return std::int64_t{o.bbox_mm[0]} - cr.x_min_mm < e || std::int64_t{cr.x_max_mm} - o.bbox_mm[3] < e ||
         std::int64_t{o.bbox_mm[1]} - cr.y_min_mm < e || std::int64_t{cr.y_max_mm} - o.bbox_mm[4] < e;
}

bool Persistence::strong(const Object& o) const {
  if (o.points == 0 || o.points >= params_.weak_points) return true;
  return near_cr_side(o, cr_, params_.edge_mm);
}

// The candidate not yet taken this sweep nearest to the object's centroid within radius_mm
// (ties: the first), -1 if none.
int Persistence::nearest(const Object& o, const bool* taken) const {
  const std::int64_t r = params_.radius_mm;
  std::int64_t best = r * r;
  int at = -1;
  for (std::size_t i = 0; i < count_; ++i) {
    if (taken[i]) continue;
    std::int64_t d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const std::int64_t d = std::int64_t{o.centroid_mm[a]} - cand_[i].centroid_mm[a];
      d2 += d * d;
    }
    if (d2 <= best) {
      if (d2 < best || at < 0) at = static_cast<int>(i);
      best = d2;
    }
  }
  return at;
}

std::size_t Persistence::step(Span<const Object> objects, bool frame_ok, bool* alarm_now, const bool* weak_anyway) {
  if (!params_.enabled() || !frame_ok) {
    for (std::size_t i = 0; i < objects.size(); ++i) alarm_now[i] = true;
    return 0;
  }
  const std::uint8_t window = static_cast<std::uint8_t>((1u << params_.sweeps_n) - 1u);
  for (std::size_t i = 0; i < count_; ++i) cand_[i].seen = static_cast<std::uint8_t>((cand_[i].seen << 1) & window);
  bool taken[kMaxPersistCandidates] = {};
  std::size_t held = 0;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const Object& o = objects[k];
    int at = nearest(o, taken);
    if (at < 0 && count_ < kMaxPersistCandidates) {
      at = static_cast<int>(count_++);
      cand_[at] = Candidate{};
    }
    const bool is_strong = (weak_anyway == nullptr || !weak_anyway[k]) && strong(o);
    if (at < 0) {  // table full: never held unremembered
      alarm_now[k] = true;
      if (!is_strong) ++table_full_;
      continue;
    }
    Candidate& c = cand_[at];
    taken[at] = true;
    for (int a = 0; a < 3; ++a) c.centroid_mm[a] = o.centroid_mm[a];
    c.seen = static_cast<std::uint8_t>(c.seen | 1u);
    const bool alarm = is_strong || c.confirmed != 0 || __builtin_popcount(c.seen) >= params_.sweeps_m;
    if (alarm) c.confirmed = 1;
    alarm_now[k] = alarm;
    held += alarm ? 0 : 1;
  }
  // Candidates not seen in the last N sweeps are forgotten (order kept: deterministic).
  std::size_t n = 0;
  for (std::size_t i = 0; i < count_; ++i)
    if (cand_[i].seen != 0) cand_[n++] = cand_[i];
  count_ = n;
  return held;
}

}  // namespace lxg
