// Airborne: see include/lxguard/scene/airborne.h for the rule and why.
#include "lxguard/scene/airborne.h"

#include "lxguard/scene/isolated.h"

namespace lxg {
namespace {

// 1 / sin(15 - 2 rank deg) x 1000 for the descending VLP-16 lasers (rank 0: -15 deg .. 7: -1 deg).
constexpr std::uint32_t kInvSinX1000[8] = {3864, 4445, 5241, 6392, 8206, 11474, 19107, 57299};

// The azimuth half-width (cdeg) that kSideClearMm spans at range_mm: 0.01 deg is 1/5730 m per m.
std::uint32_t side_cdeg(std::uint32_t range_mm) {
  const std::uint64_t c = std::uint64_t{kSideClearMm} * 572958u / (std::uint64_t{range_mm} * 100u + 1u);
  return static_cast<std::uint32_t>(c > 1000 ? 1000 : c);
}

// Whether the ray of the laser below p (rank `below`) at p's azimuth passes under p with the gap:
// statically (its calibration range lies that far beyond p, or it never met anything) and now
// (no foreground return of that laser within kSideClearMm of p's azimuth, up to that far beyond
// p: the legs under a torso, a car in front of a pedestrian's legs).
bool free_below(const Point& p, std::uint8_t below, Span<const Point> foreground, const RangeGate& gate,
                const AirborneParams& params) {
  const std::uint8_t laser = laser_of_rank(below);
  const std::uint32_t run = below < 8 ? free_run_mm(below, params.min_height_mm) : kRisingFreeRunMm;
  if (gate.ever_returned(laser, p.azimuth_cdeg)) {
    const std::uint32_t s = gate.static_mm(laser, p.azimuth_cdeg);
    if (s == 0) return false;  // returned only on some sweeps: nothing to read a gap from
    if (std::uint64_t{s} <= std::uint64_t{p.distance_mm} + run) return false;
  }  // (else it met nothing in the CR: open below)
  const std::uint32_t side = side_cdeg(p.distance_mm);
  for (const Point& q : foreground) {
    if (q.laser != laser || std::uint64_t{q.distance_mm} > std::uint64_t{p.distance_mm} + run) continue;
    const std::uint32_t d = forward_cdeg(p.azimuth_cdeg, q.azimuth_cdeg);
    if (d <= side || 36000u - d <= side) return false;
  }
  return true;
}

}  // namespace

Status validate(const AirborneParams& p) {
  if (p.max_size_mm > 2000) return Status(StatusCode::kInvalidArgument, "detect.airborne_size_mm: must be 0..2000");
  if (p.enabled() && p.min_height_mm == 0)
    return Status(StatusCode::kInvalidArgument, "detect.airborne_height_mm: must be 1..65535");
  return Status::ok();
}

std::uint32_t free_run_mm(std::uint8_t lower_rank, std::uint32_t height_mm) {
  if (lower_rank >= 8) return 0;
  return static_cast<std::uint32_t>((std::uint64_t{height_mm} * kInvSinX1000[lower_rank] + 999) / 1000);
}

bool airborne(const Object& o, Span<const Point> foreground, const RangeGate& gate, const AirborneScene& scene,
              const AirborneParams& params) {
  if (!params.enabled() || !gate.valid() || o.points == 0) return false;
  if (near_cr_side(o, scene.cr, scene.edge_mm)) return false;
  for (int a = 0; a < 3; ++a)
    if (o.size_mm[a] > params.max_size_mm) return false;
  if (std::int64_t{o.bbox_mm[2]} - scene.floor_mm < params.min_height_mm) return false;
  // Its bottom row: the lowest laser by elevation among its returns.
  std::uint8_t bottom = 0xFF;
  for (const Point& p : foreground)
    if (in_object_box(p, o) && elevation_rank(p.laser) < bottom) bottom = elevation_rank(p.laser);
  if (bottom == 0xFF || bottom == 0) return false;  // no returns, or nothing below the lowest laser
  std::uint32_t row = 0, open = 0;
  for (const Point& p : foreground) {
    if (!in_object_box(p, o) || elevation_rank(p.laser) != bottom) continue;
    ++row;
    // The two lasers below, where there are two: a torso's lowest row can lie over the gap
    // between the legs, which the next laser down meets.
    const bool free1 = free_below(p, static_cast<std::uint8_t>(bottom - 1u), foreground, gate, params);
    const bool free2 = bottom < 2 || free_below(p, static_cast<std::uint8_t>(bottom - 2u), foreground, gate, params);
    open += free1 && free2 ? 1u : 0u;
  }
  return 2 * open >= row;
}

std::size_t drop_airborne(ObjectList* objects, Span<const Point> foreground, const RangeGate& gate,
                          const AirborneScene& scene, const AirborneParams& params) {
  if (!params.enabled() || !gate.valid()) return 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < objects->size(); ++i)
    if (!airborne((*objects)[i], foreground, gate, scene, params)) (*objects)[n++] = (*objects)[i];
  const std::size_t dropped = objects->size() - n;
  while (objects->size() > n) objects->pop_back();
  return dropped;
}

}  // namespace lxg
