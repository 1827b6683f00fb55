// One verified alert as a JSON Lines record (the train side's output, `lxguard listen`):
//   {"event":"alert","node":1,"epoch":3,"counter":17,"sequence":12884901905,
//    "node_time_us":T,"t_us":T|null,"frame":N,"state":"monitor","alarm":true,"fault":"none",
//    "objects_truncated":false,"watchdog_off":false,
//    "link":{"state":"ready","reason":"wifi_disconnect","drops":1,"lost":12},"objects":[{"id":1,"bbox_mm":[xmin,ymin,zmin,xmax,ymax,zmax],
//    "centroid_mm":[x,y,z],"size_mm":[w,l,h],"velocity_mm_s":[vx,vy,vz],"points":n,
//    "dwell_ms":d,"unseen_frames":u,"in_cr":true}]}
// Object keys match `lxguard run`'s where they mean the same thing. "t_us" is null when the
// node had no lidar time (standby, warmup). "link" is the uplink as the node saw it when it sent
// the message (message.h): its state, its last failure, how often it dropped, messages lost.
#pragma once

#include <string>

#include "lxguard/link/message.h"

namespace lxg::tools {

std::string alert_to_json(const Alert& a);

}  // namespace lxg::tools
