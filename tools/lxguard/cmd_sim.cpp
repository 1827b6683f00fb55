// lxguard sim: a simulated VLP-16 capture of a level crossing (pcap), its labels (JSON Lines)
// and a description of the scene (JSON).
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lib/sim/scenarios.h"
#include "tools/lib/sim/simulator.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {

namespace {

// "a,b,c" -> exactly n integers in [lo, hi].
bool parse_ints(const std::string& s, std::size_t n, long lo, long hi, std::vector<long>* out) {
  out->clear();
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < lo || v > hi) return false;
    out->push_back(v);
  }
  return out->size() == n;
}

int fail(const std::string& reason) {
  std::fprintf(stderr, "lxguard sim: %s\n", reason.c_str());
  return 2;
}

}  // namespace

int cmd_sim(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--out PREFIX [--scenario NAME] [--seed S] [--frames N] [options] | --list",
      "Ray-casts a VLP-16 over a simulated level crossing and writes PREFIX.pcap (Ethernet/IPv4/UDP\n"
      "packets with true timing), PREFIX.labels.jsonl (per frame, the targets inside the CR that at\n"
      "least --min-points returns hit, with their boxes) and PREFIX.scene.json. A frame is one pass\n"
      "through the FoV window; frame N is the N-th complete one, t_us the timestamp of its first\n"
      "packet. Deterministic: the same options give the same bytes.",
      {
          {"scenario", "NAME", "scenario (default: default; see --list)"},
          {"seed", "S", "random seed (default 1)"},
          {"frames", "N", "frames (FoV passes) to simulate (default 100)"},
          {"out", "PREFIX", "output prefix: PREFIX.pcap, PREFIX.labels.jsonl, PREFIX.scene.json"},
          {"rpm", "R", "rotation speed, 300..1200 (default 600)"},
          {"dual", nullptr, "dual return mode (last + strongest)"},
          {"rain", nullptr, "rain: spurious near returns, some loss"},
          {"snow", nullptr, "snow: more spurious near returns, more loss"},
          {"misaim-deg", "D", "mis-aim the sensor by about D degrees (-10..10, default 0)"},
          {"min-points", "K", "label a target hit by at least K points (default 3)"},
          {"config", "C", "take the CR and FoV from this JSON config (--cr/--fov override)"},
          {"fov", "START,END", "FoV window in cdeg (default 27000,9000)"},
          {"cr", "X0,X1,Y0,Y1,Z0,Z1", "CR in mm (default -12500,12500,3000,14000,-1700,2300)"},
          {"gps", nullptr, "add a position packet ($GPRMC) once per second"},
          {"start-us", "T", "lidar time of the first firing, us past the hour (default 1000000000)"},
          {"clear-s", "S", "seconds with no target in the CR at the start (default 5)"},
          {"ideal", nullptr, "an ideal sensor: no range noise, no dropouts (for tests)"},
          {"list", nullptr, "list the scenarios and exit"},
      },
      &code);
  if (!args) return code;
  if (args->has("list")) {
    for (const auto& s : sim::scenario_list()) std::printf("%-14s %s\n", s.name, s.summary);
    return 0;
  }
  if (!args->positional().empty()) return fail("unexpected argument '" + args->positional()[0] + "'");
  if (!args->has("out")) return fail("--out PREFIX is required (see --help)");

  sim::SimOptions o;
  std::string err;
  o.scenario = args->get("scenario", "default");
  const auto seed = args->get_int("seed", 1, 0, INT64_MAX, &err);
  const auto frames = args->get_int("frames", 100, 1, 1000000, &err);
  const auto rpm = args->get_double("rpm", 600, 300, 1200, &err);
  const auto misaim = args->get_double("misaim-deg", 0, -10, 10, &err);
  const auto k = args->get_int("min-points", 3, 1, 100000, &err);
  const auto start = args->get_int("start-us", 1000000000, 0, 3599999999LL, &err);
  const auto clear = args->get_double("clear-s", 5, 0, 3600, &err);
  if (!seed || !frames || !rpm || !misaim || !k || !start || !clear) return fail(err);
  o.seed = static_cast<std::uint64_t>(*seed);
  o.frames = static_cast<int>(*frames);
  o.rpm = *rpm;
  o.misaim_deg = *misaim;
  o.min_points = static_cast<int>(*k);
  o.start_us = static_cast<std::uint32_t>(*start);
  o.clear_s = *clear;
  o.dual = args->has("dual");
  o.gps = args->has("gps");
  o.sensor.ideal = args->has("ideal");
  if (args->has("rain") && args->has("snow")) return fail("--rain and --snow exclude each other");
  if (args->has("rain")) o.weather = sim::WeatherKind::kRain;
  if (args->has("snow")) o.weather = sim::WeatherKind::kSnow;
  if (args->has("config")) {
    Config c;
    if (!tools::load_config_file(args->get("config"), &c, &err)) return fail(err);
    o.fov = {c.fov.start_cdeg, c.fov.end_cdeg};
    o.cr = {c.cr.x.min_mm, c.cr.x.max_mm, c.cr.y.min_mm, c.cr.y.max_mm, c.cr.z.min_mm, c.cr.z.max_mm};
    const auto& p = c.pose;
    if (p.translation_mm[0] || p.translation_mm[1] || p.translation_mm[2] || p.rotation_cdeg[0] ||
        p.rotation_cdeg[1] || p.rotation_cdeg[2])
      std::fprintf(stderr, "lxguard sim: note: %s has a pose; labels stay in the unposed sensor frame\n",
                   args->get("config").c_str());
  }
  std::vector<long> v;
  if (args->has("fov")) {
    if (!parse_ints(args->get("fov"), 2, 0, 36000, &v))
      return fail("--fov: expected START,END in 0..36000 cdeg, got '" + args->get("fov") + "'");
    o.fov = {static_cast<std::int32_t>(v[0]), static_cast<std::int32_t>(v[1])};
  }
  if (args->has("cr")) {
    if (!parse_ints(args->get("cr"), 6, -200000, 200000, &v))
      return fail("--cr: expected X0,X1,Y0,Y1,Z0,Z1 in mm, got '" + args->get("cr") + "'");
    o.cr = {static_cast<std::int32_t>(v[0]), static_cast<std::int32_t>(v[1]),
            static_cast<std::int32_t>(v[2]), static_cast<std::int32_t>(v[3]),
            static_cast<std::int32_t>(v[4]), static_cast<std::int32_t>(v[5])};
  }
  if (auto bad = sim::validate(o)) return fail(*bad);

  const double duration_s = sim::capture_duration_us(o) * 1e-6;
  auto world = sim::build_world(o.scenario, o.seed, duration_s, o.clear_s, &err);
  if (!world) return fail(err);

  const std::string prefix = args->get("out");
  const std::string pcap_path = prefix + ".pcap", labels_path = prefix + ".labels.jsonl",
                    scene_path = prefix + ".scene.json";
  std::ofstream pcap(pcap_path, std::ios::binary), labels(labels_path), scene(scene_path);
  if (!pcap) return fail("cannot write " + pcap_path);
  if (!labels) return fail("cannot write " + labels_path);
  if (!scene) return fail("cannot write " + scene_path);

  const auto t_start = std::chrono::steady_clock::now();
  const sim::SimStats st = sim::simulate(*world, o, &pcap, &labels);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  sim::write_scene_json(*world, o, st, &scene);
  pcap.close();
  labels.close();
  scene.close();
  if (!pcap || !labels || !scene) return fail("write error on " + prefix + ".*");
  std::fprintf(stderr,
               "lxguard sim: %s seed %llu: %d frames, %llu packets (%.1f MB), %.1f s of capture, "
               "%llu target labels, %zu targets; %.2f s (%.2f ms/frame)\n",
               o.scenario.c_str(), static_cast<unsigned long long>(o.seed), st.frames,
               static_cast<unsigned long long>(st.packets), st.pcap_bytes / 1e6, st.capture_s,
               static_cast<unsigned long long>(st.labelled_targets), world->targets.size(), secs,
               1000.0 * secs / st.frames);
  return 0;
}

}  // namespace lxg::cli
