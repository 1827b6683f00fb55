#include "tools/lib/cr_suggest.h"

#include "lxguard/base/limits.h"

#include <algorithm>
#include <array>
#include <cstdio>

namespace lxg::tools {

CrFloorSuggestion suggest_cr_floor(const std::vector<Point>& points, int sweeps, const CrConfig& cr) {
  using S = CrFloorSuggestion;
  S s;
  s.floor_mm = cr.z.min_mm;
  if (sweeps <= 0) return s;
  const std::int32_t z0 = cr.z.min_mm;
  const std::size_t bins = static_cast<std::size_t>((cr.z.max_mm - z0) / S::kBinMm + 1);
  std::vector<double> h(bins, 0.0);
  std::vector<std::array<std::uint32_t, kLasers>> by_laser(bins);
  std::size_t inside = 0;
  for (const Point& p : points) {
    if (p.z_mm < z0 || p.z_mm > cr.z.max_mm) continue;
    const std::size_t b = static_cast<std::size_t>((p.z_mm - z0) / S::kBinMm);
    h[b] += 1.0 / sweeps;
    ++by_laser[b][p.laser % kLasers];
    ++inside;
  }
  s.returns_per_sweep = static_cast<double>(inside) / sweeps;
  s.remaining_per_sweep = s.returns_per_sweep;

  std::vector<double> nonempty;
  for (double v : h)
    if (v > 0) nonempty.push_back(v);
  if (nonempty.empty()) return s;
  std::nth_element(nonempty.begin(), nonempty.begin() + static_cast<std::ptrdiff_t>(nonempty.size() / 2), nonempty.end());
  const double median = nonempty[nonempty.size() / 2];

  const std::size_t low = std::max<std::size_t>(1, bins / 3);
  const std::size_t peak = static_cast<std::size_t>(std::max_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(low)) - h.begin());
  if (h[peak] < S::kLayerFactor * median || h[peak] < S::kMinLayerReturns) return s;
  std::uint32_t total = 0;
  for (std::uint32_t v : by_laser[peak]) total += v;
  int lasers = 0;
  for (std::uint32_t v : by_laser[peak]) lasers += 10 * v >= total;
  if (lasers < S::kMinLayerLasers) return s;
  std::size_t top = peak + 1;
  while (top < bins && h[top] >= h[peak] / 4) ++top;
  std::size_t bottom = peak;
  while (bottom > 0 && h[bottom - 1] >= h[peak] / 4) --bottom;
  if (static_cast<std::int32_t>(top - bottom) * S::kBinMm > S::kMaxLayerMm) return s;

  s.ground_found = true;
  s.ground_peak = h[peak];
  s.ground_bottom_mm = z0 + static_cast<std::int32_t>(bottom) * S::kBinMm;
  s.ground_top_mm = z0 + static_cast<std::int32_t>(top) * S::kBinMm;
  s.floor_mm = std::min(s.ground_top_mm + S::kClearanceMm, cr.z.max_mm - 1);
  std::size_t below = 0;
  for (const Point& p : points)
    if (p.z_mm >= z0 && p.z_mm <= cr.z.max_mm && p.z_mm < s.floor_mm) ++below;
  s.removed_per_sweep = static_cast<double>(below) / sweeps;
  s.remaining_per_sweep = s.returns_per_sweep - s.removed_per_sweep;
  return s;
}

std::string describe(const CrFloorSuggestion& s, const CrConfig& cr) {
  char buf[512];
  if (!s.ground_found) {
    std::snprintf(buf, sizeof buf,
                  "suggested cr_mm.z: [%d, %d] (unchanged: no ground layer in the lowest third of the CR; "
                  "%.0f static returns per sweep inside)",
                  cr.z.min_mm, cr.z.max_mm, s.returns_per_sweep);
  } else {
    std::snprintf(buf, sizeof buf,
                  "suggested cr_mm.z: [%d, %d] (ground layer at z %d..%d mm, %.0f returns per sweep in its "
                  "densest %d mm; %.0f of %.0f returns per sweep removed, %.0f static returns per sweep remain)",
                  s.floor_mm, cr.z.max_mm, s.ground_bottom_mm, s.ground_top_mm, s.ground_peak,
                  CrFloorSuggestion::kBinMm, s.removed_per_sweep, s.returns_per_sweep, s.remaining_per_sweep);
  }
  return buf;
}

}  // namespace lxg::tools
