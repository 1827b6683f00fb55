#include "tools/lib/alert_json.h"

#include <nlohmann/json.hpp>

namespace lxg::tools {

std::string alert_to_json(const Alert& a) {
  using ojson = nlohmann::ordered_json;
  ojson objects = ojson::array();
  for (const AlertObject& o : a.objects) {
    const auto& b = o.bbox_mm;
    // Sizes from the box in 64 bits: a box spanning the whole i32 range must not overflow.
    auto extent = [&](int axis) { return std::int64_t{b[axis + 3]} - b[axis]; };
    objects.push_back({{"id", o.id},
                       {"bbox_mm", b},
                       {"centroid_mm", o.centroid_mm},
                       {"size_mm", ojson::array({extent(0), extent(1), extent(2)})},
                       {"velocity_mm_s", o.velocity_mm_s},
                       {"points", o.points},
                       {"dwell_ms", o.dwell_ms},
                       {"unseen_frames", o.unseen_frames},
                       {"in_cr", o.in_cr}});
  }
  ojson j = {{"event", "alert"},
             {"node", a.node_id},
             {"epoch", sequence_epoch(a.sequence)},
             {"counter", sequence_counter(a.sequence)},
             {"sequence", a.sequence},
             {"node_time_us", a.node_time_us},
             {"t_us", a.lidar_time_valid ? ojson(a.lidar_t_us) : ojson(nullptr)},
             {"frame", a.frame},
             {"state", node_state_name(a.state)},
             {"alarm", a.alarm},
             {"fault", fault_code_name(a.fault)},
             {"objects_truncated", a.objects_truncated},
             {"watchdog_off", a.watchdog_off},
             {"link", {{"state", link_state_name(a.link.state)},
                       {"reason", link_reason_name(a.link.reason)},
                       {"drops", a.link.drops},
                       {"lost", a.link.lost}}},
             {"objects", objects}};
  return j.dump();
}

}  // namespace lxg::tools
