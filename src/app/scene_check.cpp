#include "lxguard/app/scene_check.h"

namespace lxg {
namespace {

SceneMatch by_range(const RangeGate& gate, Span<const Point> cr_points) {
  SceneMatch m;
  m.by_range = true;
  const Span<const std::uint16_t> table = gate.table();
  const std::uint32_t margin = gate.margin_mm();
  for (const Point& pt : cr_points) {
    const std::int32_t cell = gate.window().cell(pt);
    if (cell < 0) continue;
    const std::size_t ring = static_cast<std::size_t>(cell) / kRangeGateBins * kRangeGateBins;
    const std::size_t bin = static_cast<std::size_t>(cell) - ring;
    bool has_static = false;
    bool near_static = false;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t b = (bin + kRangeGateBins - 1 + k) % kRangeGateBins;  // wraps at 0/360 deg (or the window's ends)
      const std::uint32_t s_mm = std::uint32_t{table[ring + b]} * kRangeGateUnitMm;
      if (s_mm == 0) continue;
      has_static = true;
      const std::uint32_t d = pt.distance_mm;
      near_static = near_static || (d + margin >= s_mm && d <= s_mm + margin);
    }
    m.expected += has_static ? 1u : 0u;
    m.matched += near_static ? 1u : 0u;
  }
  return m;
}

SceneMatch by_image(const Pipeline& p) {
  SceneMatch m;
  const BitImage& lit = p.background().above;     // background above the threshold
  const BitImage& out = p.detect_scratch().binary;  // the frame outside its band
  const std::size_t words = bit_words_per_row(lit.width);
  for (std::size_t y = 0; y < lit.height; ++y)
    for (std::size_t w = 0; w < words; ++w) {
      const std::uint32_t l = lit.words[y][w];
      m.expected += static_cast<std::uint32_t>(__builtin_popcount(l));
      m.matched += static_cast<std::uint32_t>(__builtin_popcount(l & ~out.words[y][w]));
    }
  return m;
}

}  // namespace

SceneMatch scene_match_range(const RangeGate& gate, Span<const Point> cr_points) {
  return gate.valid() ? by_range(gate, cr_points) : SceneMatch{};
}

SceneMatch scene_match(const Pipeline& p, const SceneMatch& range_measure) {
  if (!p.has_background()) return SceneMatch{};
  return p.range_gate().valid() ? range_measure : by_image(p);
}

}  // namespace lxg
