// lxguard calibrate and lxguard run --background through the real binary on the real captures:
// zero false-alarm sweeps after calibrating on the first 5, the paper's method alarming on the
// same CRs, refusals naming the sweep or the field; the CR floor suggestion; and a stalled car
// that stays detected for 10 minutes of lidar time with the guarded update on.
#include <catch2/catch.hpp>

#include <cmath>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "tests/host/cli_helpers.h"
#include "tests/support/lidar_test_data.h"
#include "tests/support/synthetic_site.h"
#include "tools/lib/cr_suggest.h"

using lxg::test::kLxguard;
using lxg::test::run;
using lxg::test::TempDir;

namespace {

const std::string kCalib = "tests/data/calib/";

struct Sweeps {
  int monitored = 0, detected = 0, alarmed = 0, calibrating = 0;
  int min_points = 1 << 30;
  double farthest_object_m = 0;  // centroid distance from the sensor of the farthest detection
  std::vector<double> object_m;  // every detection's
};

// Counts the fully seen (monitor) sweeps of a run's JSON Lines, frames from..to.
Sweeps count(const std::string& out, int from = 0, int to = 1 << 30) {
  Sweeps s;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '{') continue;
    const auto j = nlohmann::json::parse(line);
    if (!j.contains("frame") || j["frame"].get<int>() < from || j["frame"].get<int>() > to) continue;
    if (j["state"] == "calibrating") ++s.calibrating;
    if (j["state"] != "monitor") continue;
    ++s.monitored;
    s.detected += !j["objects"].empty();
    s.alarmed += j["alarm"].get<bool>();
    s.min_points = std::min(s.min_points, j["cr_points"].get<int>());
    for (const auto& o : j["objects"]) {
      const auto& c = o["centroid_mm"];
      const double x = c[0].get<double>(), y = c[1].get<double>(), z = c[2].get<double>();
      s.object_m.push_back(std::sqrt(x * x + y * y + z * z) / 1000);
      s.farthest_object_m = std::max(s.farthest_object_m, s.object_m.back());
    }
  }
  return s;
}

nlohmann::json read_json(const std::string& path) {
  const auto bytes = lxgtest::read_file(path);
  return nlohmann::json::parse(std::string(bytes.begin(), bytes.end()));
}

// The same config with the background section replaced (mode golden = the paper's method).
std::string with_background(const TempDir& d, const std::string& config, const std::string& background) {
  auto j = read_json(config);
  j["background"] = nlohmann::json::parse(background);
  return d.write("cfg-" + std::to_string(std::hash<std::string>{}(config + background)) + ".json", j.dump());
}

struct CaptureCase {
  const char* pcap;
  const char* config;
  int min_monitored;        // sweeps after the 5 calibration sweeps (band model alone)
  int min_monitored_gated;  // after 5 + 5 (range gate, then band)
  bool near_objects;        // real objects next to the sensor (test_calibrate.cpp has the evidence)
  bool drifts;              // the VeloView scene moves from sweep 36 (kDriftFrom, below)
};
// From sweep 36 the VeloView capture's static scene moves: the wall 7.4 m away at 15..17 deg
// comes 130 mm nearer by sweep 50, steadily (laser 4: 7.43 m in sweeps 1..35, 7.40 at 40,
// 7.35 at 45, 7.31 at 50), and a surface comes to 0.9 m at 92 deg. Behind the gate the
// small-object rule (clusters.h) sees the wall's edge move onto rays that saw the far room in
// calibration: 3 returns 0.5 m or more in front of it. That is a real change of the scene (a
// fixed installation would not move; one that does must be recalibrated), so from sweep 36 a
// detection is allowed there, 6.8..7.6 m out, and nowhere else.
constexpr int kDriftFrom = 36;
bool on_drifting_wall(double m) { return m > 6.8 && m < 7.6; }
const CaptureCase kCases[] = {
    {"vlp16/veloview/vlp-16-test-90deg-1-50-frames.pcap", "veloview.json", 44, 39, true, true},
    {"vlp16/veloview/vlp-16-test-90deg-1-50-frames.pcap", "veloview-front.json", 44, 39, false, true},
    {"vlp16/vlp16-go/vlp16-go_recording_DERIVED.pcap", "vlp16-go.json", 7, 2, false, false},
    {"vlp16/vlp16-go/vlp16-go_recording_DERIVED.pcap", "vlp16-go-rear.json", 7, 2, false, false},
};

}  // namespace

// Both with the XZ band model alone (range_gate off: issue 8's target, calibrated on the first
// 5 sweeps) and with the range gate in front of it (the gate from sweeps 1..5, the band from
// 6..10). The VeloView capture's full-circle CR holds a person standing 0.8 m from the sensor
// from sweep 6 and a surface coming to 0.9 m from sweep 36: the band model alone never sees
// them (they fall on the room's clutter in XZ), the gate does, and nothing else.
TEST_CASE("calibrate cli: real captures, calibrated on their first 5 sweeps, raise no false alarm") {
  TempDir d;
  for (const CaptureCase& c : kCases) {
    for (bool gate : {false, true}) {
      const std::string pcap = lxgtest::kData + c.pcap;
      const std::string config = with_background(d, kCalib + c.config, std::string(R"({"frame": 1, "mode": "learned", "range_gate": )") +
                                                                            (gate ? "true" : "false") + "}");
      INFO(c.config << (gate ? " with the range gate" : " without the range gate"));
      const std::string model = d.path() + "/model.lxgb";
      auto cal = run(kLxguard + " calibrate --pcap " + pcap + " --config " + config + " --frames 5 --out " + model + " --json");
      REQUIRE(cal.status == 0);
      const auto rep = nlohmann::json::parse(cal.out.substr(cal.out.find('{')));
      CHECK(rep["issue"] == "none");
      CHECK(rep["sweeps"].size() == 5);
      CHECK(rep["sweeps"][0]["frame"] == (gate ? 6 : 1));
      CHECK(rep.contains("range_gate") == gate);
      if (gate) {
        CHECK(rep["range_gate"]["sweeps"][0]["frame"] == 1);
        CHECK(rep["range_gate"]["static_cells"].get<int>() > 3000);
        for (const auto& sw : rep["sweeps"]) CHECK(sw["gated"].get<int>() * 100 >= sw["points"].get<int>() * 95);
      }
      CHECK(rep["margin"]["leave_one_out"] == true);
      CHECK(rep["margin"]["worst_area_x2"].get<int>() < rep["margin"]["limit_area_x2"].get<int>());
      CHECK(rep["margin"]["in_sample_excess"].get<int>() <= -9);
      for (const auto& sw : rep["sweeps"]) CHECK(sw["detections"] == 0);

      // The node calibrating itself (frames 1..5, or 1..10 with the gate): every later sweep
      // clear, but for the real objects next to the sensor.
      const int first = gate ? 11 : 6;
      auto r = run(kLxguard + " run --pcap " + pcap + " --config " + config);
      REQUIRE(r.status == 0);
      Sweeps s = count(r.out, first);
      CHECK(s.monitored >= (gate ? c.min_monitored_gated : c.min_monitored));
      CHECK(s.min_points >= 3000);  // thousands of static returns in every sweep
      // Before the VeloView scene moves: clear, but for the real objects near the sensor.
      const Sweeps still = count(r.out, first, c.drifts && gate ? kDriftFrom - 1 : 1 << 30);
      if (gate && c.near_objects) {
        CHECK(s.detected >= 15);
        CHECK(still.farthest_object_m < 1.2);
      } else {
        CHECK(still.detected == 0);
        CHECK(still.alarmed == 0);
      }
      // (segments.h: with the gate, a part of the near surface has its own centroid, up to 1.4 m out)
      for (double m : count(r.out, kDriftFrom).object_m) CHECK(((m < 1.5 && c.near_objects) || (c.drifts && gate && on_drifting_wall(m))));
      CHECK(count(r.out).calibrating >= first - 1);
      // The model from the file monitors from frame 0, where the capture starts in the middle
      // of a sweep: the unseen part looks like vanished clutter, and that alarm is held while
      // its track coasts (5 frames) and through the hold-off (3). Nothing is detected after
      // frame 5.
      r = run(kLxguard + " run --pcap " + pcap + " --config " + config + " --background " + model);
      REQUIRE(r.status == 0);
      s = count(r.out, 6, c.drifts && gate ? kDriftFrom - 1 : 1 << 30);
      if (gate && c.near_objects) {
        CHECK(s.farthest_object_m < 1.2);
      } else {
        CHECK(s.detected == 0);
        CHECK(count(r.out, 1 + 5 + 3 + 1, c.drifts && gate ? kDriftFrom - 1 : 1 << 30).alarmed == 0);
      }
      // (segments.h: with the gate, a part of the near surface has its own centroid, up to 1.4 m out)
      for (double m : count(r.out, kDriftFrom).object_m) CHECK(((m < 1.5 && c.near_objects) || (c.drifts && gate && on_drifting_wall(m))));
    }
    // The paper's method on the same CR: the golden frame 1 and threshold 9.
    const std::string config = kCalib + c.config;
    auto g = run(kLxguard + " run --pcap " + lxgtest::kData + c.pcap + " --config " +
                 with_background(d, config, R"({"frame": 1, "mode": "golden"})"));
    REQUIRE(g.status == 0);
    const Sweeps s = count(g.out, 6);
    CHECK(s.monitored >= c.min_monitored);
    CHECK(s.alarmed * 10 >= s.monitored * 9);
    CHECK(s.detected * 10 >= s.monitored * 5);
  }
}

TEST_CASE("calibrate cli: the model's report, and a model used with its own CR only") {
  TempDir d;
  const std::string pcap = lxgtest::kVeloview, config = kCalib + "veloview.json";
  const std::string model = d.path() + "/m.lxgb";
  auto cal = run(kLxguard + " calibrate --pcap " + pcap + " --config " + config + " --out " + model);
  REQUIRE(cal.status == 0);
  CHECK(cal.out.find("range gate from 5 sweeps (margin 200 mm, a static range needs 2 sweeps)") != std::string::npos);
  CHECK(cal.out.find("learned background from 5 gated sweeps at threshold 9") != std::string::npos);
  CHECK(cal.out.find("margin: each sweep against the model of the others") != std::string::npos);
  CHECK(cal.out.find("wrote " + model) != std::string::npos);
  // Another CR: refused, naming the field.
  const std::string other = with_background(d, kCalib + "veloview-front.json", R"({"frame": 1})");
  auto r = run(kLxguard + " run --pcap " + pcap + " --config " + other + " --background " + model);
  CHECK(r.status == 2);
  CHECK(r.out.find(model + ": calibration file: made for another cr_mm.y") != std::string::npos);
  // Another threshold is fine: the tolerance adds to the threshold in use.
  auto j = read_json(config);
  j["detect"] = {{"threshold", 12}};
  r = run(kLxguard + " run --pcap " + pcap + " --config " + d.write("t12.json", j.dump()) + " --background " + model +
          " --frames 3");
  CHECK(r.status == 0);
  // A PGM still works as before (the paper's golden raster); a corrupted file does not.
  auto bytes = lxgtest::read_file(model);
  bytes[200] ^= 1;
  const std::string bad = d.write("bad.lxgb", std::string(bytes.begin(), bytes.end()));
  r = run(kLxguard + " run --pcap " + pcap + " --config " + config + " --background " + bad);
  CHECK(r.status == 2);
  CHECK(r.out.find("calibration file: bad CRC (corrupted)") != std::string::npos);
  const std::string junk = d.write("junk.bin", "not a background");
  r = run(kLxguard + " run --pcap " + pcap + " --config " + config + " --background " + junk);
  CHECK(r.status == 2);
  CHECK(r.out.find("nor an lxguard calibration file") != std::string::npos);
}

TEST_CASE("calibrate cli: refusals name the sweep") {
  TempDir d;
  const std::string out = " --out " + d.path() + "/x.lxgb";
  // vlp16-go with the region where returns vanish between sweeps 4 and 6 left in the CR (the
  // band model's own check: with the range gate those sweeps would learn the gate instead).
  const std::string moving = with_background(d, kCalib + "vlp16-go-moving.json",
                                             R"({"frame": 2, "mode": "learned", "range_gate": false})");
  auto r = run(kLxguard + " calibrate --pcap " + lxgtest::kGoPcap + " --config " + moving + out);
  CHECK(r.status == 1);
  CHECK(r.out.find("sweep 0 (frame 2, t_us ") != std::string::npos);
  CHECK(r.out.find("calibration: a sweep is not empty (it holds a detection the others do not)") != std::string::npos);
  CHECK(r.out.find("<- refused") != std::string::npos);
  // A sweep not fully seen: veloview's last one is partial.
  r = run(kLxguard + " calibrate --pcap " + lxgtest::kVeloview + " --config " + kCalib + "veloview.json --skip 44 --frames 8" + out);
  CHECK(r.status == 1);
  CHECK(r.out.find("frame 51 (sweep 7): not fully seen") != std::string::npos);
  // Too few sweeps in the input.
  r = run(kLxguard + " calibrate --pcap " + lxgtest::kMrpt + " --config " + kCalib + "vlp16-go.json --frames 16" + out);
  CHECK(r.status == 1);
  CHECK(r.out.find("full sweeps from frame 1, need 32") != std::string::npos);  // 16 + 16 (range gate)
  // Bad usage and bad config fields, named.
  r = run(kLxguard + " calibrate --pcap " + lxgtest::kVeloview + " --frames 17" + out);
  CHECK(r.status == 2);
  CHECK(r.out.find("--frames") != std::string::npos);
  r = run(kLxguard + " calibrate --pcap " + lxgtest::kVeloview + " --mode median" + out);
  CHECK(r.status == 2);
  CHECK(r.out.find("--mode: expected learned or golden") != std::string::npos);
  r = run(kLxguard + " calibrate --pcap " + lxgtest::kVeloview);
  CHECK(r.status == 2);
  const std::string bad = d.write("bad.json", R"({"background": {"mode": "median"}})");
  r = run(kLxguard + " run --pcap " + lxgtest::kVeloview + " --config " + bad);
  CHECK(r.status == 2);
  CHECK(r.out.find("background.mode: expected \"golden\" or \"learned\"") != std::string::npos);
  const std::string bad2 = d.write("bad2.json", R"({"background": {"tolerance_px": [1, 9]}})");
  r = run(kLxguard + " run --pcap " + lxgtest::kVeloview + " --config " + bad2);
  CHECK(r.status == 2);
  CHECK(r.out.find("background.tolerance_px: each must be 0..4") != std::string::npos);
}

TEST_CASE("calibrate cli: --suggest-cr on a capture with no ground in the CR leaves the floor") {
  auto r = run(kLxguard + " calibrate --pcap " + lxgtest::kVeloview + " --config " + kCalib + "veloview.json --suggest-cr");
  CHECK(r.status == 0);
  CHECK(r.out.find("suggested cr_mm.z: [-1700, 2300] (unchanged: no ground layer") != std::string::npos);
}

TEST_CASE("calibrate: the CR floor suggestion takes the ground out and keeps what stands on it") {
  lxg::CrConfig cr;  // z -1700..2300
  std::vector<lxg::Point> pts;
  auto add = [&](int z, int laser, int n) {
    for (int i = 0; i < n; ++i) {
      lxg::Point p;
      p.z_mm = z + (i % 21) - 10;  // +-10 mm of range noise
      p.laser = static_cast<std::uint8_t>(laser);
      pts.push_back(p);
    }
  };
  for (int sweep = 0; sweep < 5; ++sweep) {
    for (int laser : {0, 2, 4, 6}) add(-1640, laser, 150);  // the ground: every low laser
    for (int z = -1500; z < 1500; z += 20) add(z, 8, 6);    // a hut's wall, all heights
    add(-900, 10, 120);                                      // one laser's ring on a wall
  }
  const auto s = lxg::tools::suggest_cr_floor(pts, 5, cr);
  REQUIRE(s.ground_found);
  CHECK(s.ground_bottom_mm <= -1650);
  CHECK(s.ground_top_mm >= -1630);
  CHECK(s.floor_mm == s.ground_top_mm + lxg::tools::CrFloorSuggestion::kClearanceMm);
  CHECK(s.floor_mm < -1500);                       // the wall stays
  CHECK(s.removed_per_sweep == Approx(600.0));     // the ground's returns are out
  CHECK(s.remaining_per_sweep == Approx(150 * 6 + 120.0));
  CHECK(lxg::tools::describe(s, cr).find("suggested cr_mm.z: [") == 0);
  // A dense bin of one laser (a wall's ring) is not a ground.
  pts.clear();
  for (int sweep = 0; sweep < 5; ++sweep) {
    add(-1640, 0, 600);
    for (int z = -1500; z < 1500; z += 20) add(z, 8, 6);
  }
  CHECK_FALSE(lxg::tools::suggest_cr_floor(pts, 5, cr).ground_found);
  // Nor is a thick layer (clutter from the floor up).
  pts.clear();
  for (int sweep = 0; sweep < 5; ++sweep)
    for (int z = -1690; z < -1000; z += 20)
      for (int laser : {0, 2, 4}) add(z, laser, 40);
  CHECK_FALSE(lxg::tools::suggest_cr_floor(pts, 5, cr).ground_found);
}

TEST_CASE("calibrate: a stalled car stays detected for 10 minutes with the guarded update on") {
  static lxg::Pipeline pipe;
  lxg::Config c;
  c.background.mode = lxg::BackgroundMode::kLearned;
  c.background.frame = 0;
  c.background.range_gate = false;  // the synthetic site's points carry no rays; with the gate:
                                    // lxguard sim's stalled car below
  c.background.update = true;  // defaults: 60 s quiet, one update every 10 s, step 1
  lxg::PipelineSettings s;
  REQUIRE(lxg::pipeline_settings(c, &s).is_ok());
  REQUIRE(pipe.configure(s).is_ok());
  lxgtest::SyntheticSite site(7);
  std::uint32_t t = 1'000'000'000u;
  std::vector<lxg::Point> pts;
  auto feed = [&](bool car) {
    pts = site.clutter();
    if (car) site.box(&pts, 4000, 8500, -1600, -300, 80, 60, 8500);
    t = (t + 100'000) % lxg::kLidarHourUs;  // 10 Hz
    return pipe.on_frame(lxgtest::frame_of(pts, t));
  };
  for (int k = 0; k < 5; ++k) feed(false);
  REQUIRE(pipe.has_background());
  const lxg::FrameReport* r = nullptr;
  for (int k = 0; k < 3 * 600; ++k) r = feed(false);  // 3 quiet minutes: the update runs
  REQUIRE(r->background_updates >= 10);
  const std::uint32_t before = r->background_updates;
  for (int k = 0; k < 10 * 600; ++k) {  // 10 minutes of a stalled car on the track
    r = feed(true);
    REQUIRE(r->state == lxg::NodeState::kMonitor);
    REQUIRE(!r->objects.empty());
    REQUIRE(r->alarm);
    REQUIRE(r->tracks.size() >= 1);
    REQUIRE(r->background_updates == before);
  }
  CHECK(r->alarm_status.longest_dwell_us >= 599'000'000u);
  for (int k = 0; k < 2 * 600; ++k) r = feed(false);  // it is towed away
  CHECK_FALSE(r->alarm);
  CHECK(r->background_updates > before);
}

TEST_CASE("calibrate: on simulated crossings the learned model keeps the small and lying targets") {
  // Seeds not used while choosing the model's defaults (those were 1 and 2).
  TempDir d;
  auto sim = [&](const std::string& scenario, int frames) {
    const std::string prefix = d.path() + "/" + scenario;
    const auto r = run(kLxguard + " sim --scenario " + scenario + " --seed 11 --frames " + std::to_string(frames) +
                       " --out " + prefix);
    REQUIRE(r.status == 0);
    return prefix;
  };
  auto eval = [&](const std::string& prefix, const std::string& config_json) {
    const std::string cfg = d.write("eval-" + std::to_string(std::hash<std::string>{}(config_json)) + ".json", config_json);
    const auto r = run(kLxguard + " eval --pcap " + prefix + ".pcap --labels " + prefix + ".labels.jsonl --config " +
                       cfg + " --json");
    REQUIRE(r.status == 0);
    return nlohmann::json::parse(r.out.substr(r.out.find('{')));
  };
  const std::string learned = R"({"background": {"frame": 5, "mode": "learned"}})";
  const std::string paper = R"({"background": {"frame": 5, "mode": "golden"}})";
  // The paper's way out: a global threshold high enough that the empty crossing is quiet.
  const std::string paper40 = R"({"background": {"frame": 5, "mode": "golden"}, "detect": {"threshold": 40}})";
  const std::string empty = sim("empty", 200);
  const auto e_learned = eval(empty, learned), e_paper = eval(empty, paper), e_paper40 = eval(empty, paper40);
  CHECK(e_learned["fp"] == 0);
  CHECK(e_learned["tn"].get<int>() >= 180);
  CHECK(e_paper["fp"].get<int>() * 10 >= e_paper["frames"].get<int>() * 9);
  CHECK(e_paper40["fp"] == 0);
  auto matched = [](const nlohmann::json& j, const char* cls) { return j["classes"][cls]["matched"].get<int>(); };
  const std::string lying = sim("lying-person", 400);
  const auto l_learned = eval(lying, learned), l_paper40 = eval(lying, paper40);
  CHECK(l_learned["classes"]["lying_person"]["labelled"].get<int>() > 100);
  CHECK(matched(l_learned, "lying_person") == l_learned["classes"]["lying_person"]["labelled"].get<int>());
  CHECK(matched(l_learned, "lying_person") >= matched(l_paper40, "lying_person"));
  CHECK(l_learned["sensitivity"].get<double>() > 0.99);
  const std::string small = sim("small-object", 400);
  const auto s_learned = eval(small, learned), s_paper40 = eval(small, paper40);
  CHECK(s_learned["fp"] == 0);
  CHECK(matched(s_learned, "small_object") > 0);
  CHECK(matched(s_learned, "small_object") >= matched(s_paper40, "small_object"));
}

TEST_CASE("calibrate: lxguard sim's stalled car stays detected with the guarded update on") {
  TempDir d;
  const std::string prefix = d.path() + "/stalled";
  REQUIRE(run(kLxguard + " sim --scenario stalled-car --seed 11 --frames 400 --out " + prefix).status == 0);
  // Quick updates, so that several run before the car comes (and would have time to absorb it).
  const std::string cfg = d.write("upd.json", R"({"background": {"frame": 5, "mode": "learned", "update": true,
      "update_quiet_s": 2, "update_interval_s": 1, "update_step": 4}})");
  auto ev = run(kLxguard + " eval --pcap " + prefix + ".pcap --labels " + prefix + ".labels.jsonl --config " + cfg + " --json");
  REQUIRE(ev.status == 0);
  const auto j = nlohmann::json::parse(ev.out.substr(ev.out.find('{')));
  CHECK(j["classes"]["car"]["labelled"].get<int>() > 200);
  CHECK(j["classes"]["car"]["matched"] == j["classes"]["car"]["labelled"]);
  CHECK(j["fp"] == 0);
  // Updates ran while the crossing was quiet, none since the car stalled.
  auto r = run(kLxguard + " run --pcap " + prefix + ".pcap --config " + cfg);
  REQUIRE(r.status == 0);
  const auto label_bytes = lxgtest::read_file(prefix + ".labels.jsonl");
  std::istringstream labels(std::string(label_bytes.begin(), label_bytes.end()));
  std::string line;
  int first_car = -1;
  while (std::getline(labels, line)) {
    const auto l = nlohmann::json::parse(line);
    for (const auto& t : l["targets"])
      if (t["class"] == "car" && first_car < 0) first_car = l["frame"].get<int>();
  }
  REQUIRE(first_car > 0);
  std::istringstream out(r.out);
  int updates_at_car = -1, updates_last = -1, gated_frames = 0, monitored = 0;
  while (std::getline(out, line)) {
    const auto f = nlohmann::json::parse(line);
    if (!f.contains("frame") || f["state"] != "monitor") continue;
    ++monitored;
    gated_frames += f["background"]["range_gate"].get<bool>() && f["gated_points"].get<int>() > 0;
    if (f["frame"].get<int>() == first_car) updates_at_car = f["background"]["updates"].get<int>();
    updates_last = f["background"]["updates"].get<int>();
  }
  CHECK(updates_at_car >= 3);
  CHECK(updates_last == updates_at_car);
  CHECK(gated_frames == monitored);  // (the range gate was on: learned mode's default)
}
