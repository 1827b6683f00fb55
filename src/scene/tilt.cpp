// Tilt: see include/lxguard/scene/tilt.h for the rule and why.
#include "lxguard/scene/tilt.h"

namespace lxg {

bool tilt_explained(const Object& o, Span<const Point> foreground, const RangeGate& gate) {
  if (!gate.valid() || o.points > kTiltMaxPoints) return false;
  std::size_t n = 0;
  for (const Point& p : foreground) {
    if (!in_object_box(p, o)) continue;
    if (!gate.tilt_explained(p, kTiltEdgeMm)) return false;
    ++n;
  }
  return n > 0;
}

void mark_tilt_explained(Span<const Object> objects, Span<const Point> foreground, const RangeGate& gate, bool* tilted) {
  for (std::size_t i = 0; i < objects.size(); ++i) tilted[i] = tilt_explained(objects[i], foreground, gate);
}

}  // namespace lxg
