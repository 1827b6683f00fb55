// PREFIX.scene.json: everything needed to know what was simulated (and to redo it).
#include <nlohmann/json.hpp>

#include "tools/lib/sim/simulator.h"

namespace lxg::sim {

namespace {

using nlohmann::json;

long mm(double m) { return std::lround(m * 1000.0); }

json prim_json(const Prim& p) {
  json j;
  j["shape"] = p.shape == Shape::kBox ? "box" : p.shape == Shape::kCylinder ? "cylinder" : "sphere";
  j["centre_mm"] = {mm(p.c.x), mm(p.c.y), mm(p.c.z)};
  if (p.shape == Shape::kBox) {
    j["size_mm"] = {mm(2 * p.half.x), mm(2 * p.half.y), mm(2 * p.half.z)};
    const double yaw = std::atan2(p.sin_yaw, p.cos_yaw) / kDegToRad;
    if (yaw != 0) j["yaw_deg"] = yaw;
  } else if (p.shape == Shape::kCylinder) {
    j["radius_mm"] = mm(p.half.x);
    j["height_mm"] = mm(2 * p.half.z);
  } else {
    j["radius_mm"] = mm(p.half.x);
  }
  j["reflectivity"] = p.mat.reflectivity;
  if (p.mat.pass_prob > 0) j["pass_prob"] = p.mat.pass_prob;
  if (p.mat.depth_m > 0) j["depth_mm"] = mm(p.mat.depth_m);
  return j;
}

}  // namespace

void write_scene_json(const World& world, const SimOptions& o, const SimStats& stats,
                      std::ostream* out) {
  json j;
  j["scenario"] = world.scenario;
  j["description"] = world.description;
  j["seed"] = o.seed;
  j["frames"] = o.frames;
  j["rpm"] = o.rpm;
  j["return_mode"] = o.dual ? "dual" : "strongest";
  const Weather weather = o.weather ? weather_preset(*o.weather) : world.weather;
  j["weather"] = weather_name(weather.kind);
  j["start_us"] = o.start_us;
  j["clear_s"] = o.clear_s;
  j["min_points"] = o.min_points;
  j["fov_cdeg"] = {o.fov.start, o.fov.end};
  j["cr_mm"] = {{"x", {o.cr.x0, o.cr.x1}}, {"y", {o.cr.y0, o.cr.y1}}, {"z", {o.cr.z0, o.cr.z1}}};
  const Mat3 r = misaim_rotation(o.misaim_deg);
  j["sensor"] = {
      {"position_mm", {0, 0, 0}},
      {"height_above_road_mm", mm(-world.site.ground.z)},
      {"misaim_deg", o.misaim_deg},
      {"scene_from_sensor", {{r.m[0][0], r.m[0][1], r.m[0][2]},
                             {r.m[1][0], r.m[1][1], r.m[1][2]},
                             {r.m[2][0], r.m[2][1], r.m[2][2]}}},
      {"scene_from_sensor_note", "scene = R * sensor, R = Rz(D/4) Ry(D/2) Rx(-D); labels are in the sensor frame"},
      {"range_sigma_mm", mm(o.sensor.range_sigma_m)},
      {"dropout", o.sensor.dropout},
      {"ideal", o.sensor.ideal},
  };
  j["capture"] = {{"packets", stats.packets},
                  {"position_packets", stats.position_packets},
                  {"seconds", stats.capture_s},
                  {"frames", stats.frames},
                  {"labelled_targets", stats.labelled_targets},
                  {"pcap_bytes", stats.pcap_bytes}};
  j["frame_contract"] =
      "frame N = the N-th complete pass through fov_cdeg [start,end), from 0; the capture starts "
      "with the rotation at fov end; t_us = lidar timestamp of the first packet with a firing in "
      "the window (firing azimuths interpolated per REFERENCE.md section 1, integer cdeg rounded "
      "down); a target is labelled with >= min_points distinct returns inside the CR and the "
      "window; bbox_mm = true geometry while scanned, clipped to the CR, sensor frame";
  const Ground& g = world.site.ground;
  json regions = json::array();
  for (const auto& reg : g.regions)
    regions.push_back({{"name", reg.name},
                       {"x_mm", {mm(reg.x0), mm(reg.x1)}},
                       {"y_mm", {mm(reg.y0), mm(reg.y1)}},
                       {"reflectivity", reg.mat.reflectivity}});
  json prims = json::array();
  for (const auto& p : world.site.prims) prims.push_back(prim_json(p));
  json sway = json::array();
  for (const auto& s : world.site.sway) sway.push_back({{"prim", s.prim}, {"amplitude_mm", mm(s.amp_m)}});
  j["site"] = {{"name", world.site.name},
               {"ground", {{"z_mm", mm(g.z)},
                           {"roughness_mm", mm(g.roughness_m)},
                           {"reflectivity", g.base.reflectivity},
                           {"regions", regions}}},
               {"prims", prims},
               {"swaying", sway}};
  json targets = json::array();
  for (const auto& t : world.targets) {
    json path = json::array();
    for (const auto& k : t.path)
      path.push_back({std::lround(k.t_s * 1000.0), mm(k.x), mm(k.y), std::lround(k.heading / kDegToRad)});
    json tj = {{"id", t.id},
               {"class", class_name(t.cls)},
               {"size_mm", {mm(t.look.length), mm(t.look.width), mm(t.look.height)}},
               {"reflectivity", t.look.refl_body},
               {"hold_end", t.hold_end},
               {"path_ms_mm_mm_deg", path}};
    if (std::isfinite(t.lie_down_s)) tj["lie_down_ms"] = std::lround(t.lie_down_s * 1000.0);
    targets.push_back(tj);
  }
  j["targets"] = targets;
  *out << j.dump(1) << "\n";
}

}  // namespace lxg::sim
