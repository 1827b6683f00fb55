// One line of `lxguard run` output (JSON Lines, ARCHITECTURE.md) for one frame report: the
// core's write_frame_report_json (lxguard/app/report_line.h), which the node's console prints too.
#pragma once

#include <string>

#include "lxguard/app/pipeline.h"

namespace lxg::tools {

// {"frame":N,"t_us":T,"state":"monitor","alarm":false,"objects":[{"id":1,"box_px":[x,y,w,h],
//  "bbox_mm":[...],"centroid_mm":[x,y,z],"size_mm":[w,l,h],"velocity_mm_s":[vx,vy,vz],
//  "points":n}], ...} plus "fault" (when not "none"), "alarm_state", "coverage_pct",
// "cr_points", "lost_packets", "rpm", "components", "objects_dropped", "coasting" (tracks not
// seen in this frame, with their predicted centroid).
std::string frame_report_json(const FrameReport& r);

}  // namespace lxg::tools
