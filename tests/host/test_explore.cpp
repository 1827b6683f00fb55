// lxguard explore: every score equals what the Pipeline + evaluate() path (lxguard eval) gives
// for the same setting, on a simulated capture made here and on a real capture with partial
// frames; the selection rule on hand-made score tables; the stages; the CLI.
#include <catch2/catch.hpp>

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "tests/host/cli_helpers.h"
#include "tests/host/sim_capture.h"
#include "tools/lib/evaluation.h"
#include "tools/lib/explore.h"
#include "tools/lib/explore_report.h"
#include "tools/lib/pcap_reader.h"

using lxg::Config;
using lxg::test::kLxguard;
using lxg::test::run;
using namespace lxg::tools;

namespace {

// The paper's exploration runs over golden backgrounds: the config's default is learned mode.
Config paper_config() {
  Config c;
  c.background.mode = lxg::BackgroundMode::kGolden;
  return c;
}

using Capture = lxg::test::SimCapture;
using lxg::test::busy60;

std::vector<LabelFrame> read(const std::string& path) {
  std::vector<LabelFrame> labels;
  std::string error;
  REQUIRE(read_labels(path, &labels, &error));
  return labels;
}

// What lxguard eval does for one config: the whole Pipeline (tracking too) and evaluate().
std::vector<DetectionFrame> pipeline_run(const std::string& pcap, const Config& c) {
  static auto pipeline = std::make_unique<lxg::Pipeline>();
  lxg::PipelineSettings s;
  REQUIRE(lxg::pipeline_settings(c, &s).is_ok());
  REQUIRE(pipeline->configure(s).is_ok());
  CaptureFile file;
  std::string error;
  REQUIRE(file.open(pcap, &error));
  std::vector<DetectionFrame> dets;
  lxg::UdpDatagram d;
  while (file.next_datagram(s.net, &d))
    if (const lxg::FrameReport* r = pipeline->on_datagram(d.kind, d.payload)) dets.push_back(detection_frame(*r, s.map));
  if (const lxg::FrameReport* r = pipeline->flush()) dets.push_back(detection_frame(*r, s.map));
  return dets;
}

Confusion eval_path(const std::string& pcap, const std::vector<LabelFrame>& labels, const Config& c) {
  return evaluate(labels, pipeline_run(pcap, c)).confusion;
}

void check_same(const Confusion& a, const Confusion& b) {
  CHECK(a.tp == b.tp);
  CHECK(a.tn == b.tn);
  CHECK(a.fp_empty == b.fp_empty);
  CHECK(a.fp_nonempty == b.fp_nonempty);
  CHECK(a.fn == b.fn);
}

ExploreInput load(const Capture& cap, const Config& base) {
  ExploreInput in;
  std::string error;
  INFO(error);
  REQUIRE(load_explore_input(cap.pcap, read(cap.labels), base, &in, &error));
  return in;
}

// Every setting of `grid` scored by explore, then by the eval path one by one.
void check_grid_against_eval(const Capture& cap, const Config& base, const ExploreGrid& grid, unsigned threads, std::size_t min_distinct = 0,
                             bool some_fp = true) {
  std::string error;
  REQUIRE(validate_grid(grid, base, &error));
  const ExploreInput in = load(cap, base);
  std::vector<Confusion> scores;
  REQUIRE(evaluate_grid(in, grid, threads, nullptr, &scores, &error));
  REQUIRE(scores.size() == grid.size());
  const std::vector<LabelFrame> labels = read(cap.labels);
  std::size_t distinct = 0, with_tp = 0, with_tn = 0, with_fp = 0, with_fn = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    Config c = base;
    apply_setting(grid.at(i), &c);
    INFO("setting " << setting_text(grid.at(i)));
    check_same(scores[i], eval_path(cap.pcap, labels, c));
    bool seen = false;
    for (std::size_t j = 0; j < i; ++j)
      seen = seen || (scores[j].tp == scores[i].tp && scores[j].fn == scores[i].fn && scores[j].fp() == scores[i].fp());
    distinct += !seen;
    with_tp += scores[i].tp > 0;
    with_tn += scores[i].tn > 0;
    with_fp += scores[i].fp() > 0;
    with_fn += scores[i].fn > 0;
  }
  // The comparison means something only if the settings really differ in outcome.
  CHECK(distinct >= (min_distinct ? min_distinct : grid.size() / 4));
  CHECK(with_tp > 0);
  CHECK(with_tn > 0);
  if (some_fp) CHECK(with_fp > 0);
  CHECK(with_fn > 0);
}

}  // namespace

TEST_CASE("explore: grid scores equal the Pipeline + evaluate path (shared smoothing, several b and t)") {
  // Two backgrounds and two thresholds: each frame smoothed once, difference per background,
  // threshold per (background, threshold), labelling per dilation, the min area from one list.
  ExploreGrid g = ExploreGrid::single(setting_from_config(paper_config()));
  g[Param::kBackground] = {2, 4};
  g[Param::kThreshold] = {9, 40};
  g[Param::kDilations] = {3, 13};
  g[Param::kColour] = {34, 80};
  g[Param::kMinArea] = {100, 1100};
  g[Param::kWidth] = {150, 161};
  check_grid_against_eval(busy60(), paper_config(), g, 2);
}

TEST_CASE("explore: grid scores equal the eval path (fused kernel: one background, one threshold)") {
  ExploreGrid g = ExploreGrid::single(setting_from_config(paper_config()));
  g[Param::kBackground] = {3};
  g[Param::kThreshold] = {30};
  g[Param::kDilations] = {2, 9};
  g[Param::kColour] = {34, 120};
  g[Param::kMinArea] = {50, 900};
  g[Param::kWidth] = {97, 200};
  g[Param::kHeight] = {63, 160};
  check_grid_against_eval(busy60(), paper_config(), g, 3);
}

TEST_CASE("explore: other area measures and a background past the clear frames match eval too") {
  Config base = paper_config();
  base.detect.area_measure = lxg::AreaMeasure::kBox;
  ExploreGrid g = ExploreGrid::single(setting_from_config(base));
  g[Param::kBackground] = {1, 30};
  g[Param::kThreshold] = {12, 45};
  g[Param::kDilations] = {0, 6};
  g[Param::kMinArea] = {200, 2500};
  check_grid_against_eval(busy60(), base, g, 1);
}

TEST_CASE("explore: the learned background model (calibrate.h) scores as eval does") {
  // Three sweeps per calibration, with the leave-one-out self-checks that depend on the
  // detection settings. From frame 0 the scene is empty; from 35 on targets move through and the
  // checks refuse collections ("not empty", "moving": a fault frame, then a new collection), at
  // frames that depend on the threshold (from 40: the model is set at frame 57 with threshold 9,
  // at 48 with 30; from 50 with threshold 9 never), so settings end up with different models.
  Config base = paper_config();
  base.background.mode = lxg::BackgroundMode::kLearned;
  base.background.range_gate = false;  // (the band model alone; with the gate: the next test)
  base.background.calibration_frames = 3;
  ExploreGrid g = ExploreGrid::single(setting_from_config(base));
  g[Param::kBackground] = {0, 35, 40, 50};
  g[Param::kThreshold] = {9, 30};
  g[Param::kDilations] = {3, 13};
  g[Param::kMinArea] = {100, 1100};
  g[Param::kWidth] = {150, 160};
  check_grid_against_eval(busy60(), base, g, 2);

  // The learned model changes the outcome against the golden frame of the same settings.
  const ExploreInput learned = load(busy60(), base), golden = load(busy60(), paper_config());
  std::vector<Confusion> a, b;
  std::string error;
  REQUIRE(evaluate_grid(learned, g, 2, nullptr, &a, &error));
  REQUIRE(evaluate_grid(golden, g, 2, nullptr, &b, &error));
  std::size_t differ = 0;
  for (std::size_t i = 0; i < g.size(); ++i) differ += a[i].tn != b[i].tn || a[i].fp() != b[i].fp();
  CHECK(differ > g.size() / 4);
}

TEST_CASE("explore: the range gate's two calibration phases score as eval does") {
  // Gate from 3 sweeps, then the band from the next 3 gated ones, per setting: from frame 35 on
  // targets pass during calibration, refusals restart both phases at frames that depend on the
  // detection settings, and gates learned from the same sweeps are shared.
  Config base = paper_config();
  base.background.mode = lxg::BackgroundMode::kLearned;
  base.background.calibration_frames = 3;
  base.detect.airborne_size_mm = 0;  // (the airborne rule takes this grid's false alarms too: airborne.h)
  ExploreGrid g = ExploreGrid::single(setting_from_config(base));
  g[Param::kBackground] = {0, 30, 35, 40};
  g[Param::kThreshold] = {2, 9};
  g[Param::kDilations] = {0, 13};
  g[Param::kMinArea] = {20, 1100};
  g[Param::kWidth] = {150, 160};
  // Behind the gate far fewer settings differ in outcome (it removes what they disagreed on).
  // First without the persistence rule (persistence.h), whose false alarms this grid needs.
  Config no_persist = base;
  no_persist.detect.persist_points = 0;
  check_grid_against_eval(busy60(), no_persist, g, 2, 6);
  // With it (the default) explore's sequential pass holds what the Pipeline holds: every setting
  // still scores as eval does, and the rule acts (it takes false alarms away).
  check_grid_against_eval(busy60(), base, g, 2, 5, false);
  {
    std::vector<Confusion> with, without;
    std::string error;
    REQUIRE(evaluate_grid(load(busy60(), base), g, 2, nullptr, &with, &error));
    REQUIRE(evaluate_grid(load(busy60(), no_persist), g, 2, nullptr, &without, &error));
    std::uint64_t fp_with = 0, fp_without = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      fp_with += with[i].fp();
      fp_without += without[i].fp();
    }
    CHECK(fp_with < fp_without);
  }
  // Gate on and off differ.
  Config off = base;
  off.background.range_gate = false;
  const ExploreInput gated = load(busy60(), base), plain = load(busy60(), off);
  std::vector<Confusion> a, b;
  std::string error;
  REQUIRE(evaluate_grid(gated, g, 2, nullptr, &a, &error));
  REQUIRE(evaluate_grid(plain, g, 2, nullptr, &b, &error));
  std::size_t differ = 0;
  for (std::size_t i = 0; i < g.size(); ++i) differ += a[i].tp != b[i].tp || a[i].fp() != b[i].fp() || a[i].tn != b[i].tn;
  CHECK(differ > g.size() / 4);
}

TEST_CASE("explore: learned model of five sweeps through the fused kernel") {
  Config base = paper_config();
  base.background.mode = lxg::BackgroundMode::kLearned;
  // The band model alone (the fused kernel's concern; the gate has its own test below): behind
  // the gate every setting of this grid scores alike on this capture.
  base.background.range_gate = false;
  base.background.calibration_frames = 5;
  base.background.tolerance_px[1] = 1;
  ExploreGrid g = ExploreGrid::single(setting_from_config(base));
  g[Param::kBackground] = {1};
  g[Param::kThreshold] = {12};
  g[Param::kDilations] = {4, 13};
  g[Param::kColour] = {34, 70};
  g[Param::kMinArea] = {150, 1100};
  g[Param::kHeight] = {120, 160};
  check_grid_against_eval(busy60(), base, g, 2);
}

TEST_CASE("explore: the thread count does not change any score") {
  const ExploreInput in = load(busy60(), paper_config());
  ExploreGrid g = ExploreGrid::single(setting_from_config(paper_config()));
  g[Param::kBackground] = {2, 3, 4};
  g[Param::kThreshold] = {9, 20, 40};
  g[Param::kDilations] = {5, 13};
  std::vector<Confusion> one, three;
  std::string error;
  REQUIRE(evaluate_grid(in, g, 1, nullptr, &one, &error));
  REQUIRE(evaluate_grid(in, g, 3, nullptr, &three, &error));
  for (std::size_t i = 0; i < g.size(); ++i) check_same(one[i], three[i]);
}

TEST_CASE("explore: a real capture with partial frames: background rule and fault frames as in eval") {
  // No labels exist for the real captures: label every frame empty (all TN or FP), by time.
  const Capture cap{"../shared/data/vlp16/veloview/vlp-16-test-90deg-1-50-frames.pcap",
                    std::string(LXG_BUILD_DIR) + "/test-explore-veloview.labels.jsonl"};
  // A FoV window the capture starts inside of (its first azimuth is 212.52 deg), and a CR on
  // that side of the sensor.
  Config base = paper_config();
  base.lidar.source_ip = 0;
  base.fov.start_cdeg = 20000;
  base.fov.end_cdeg = 30000;
  base.cr.y = {-14000, 14000};
  {
    std::ofstream out(cap.labels);
    for (const DetectionFrame& d : pipeline_run(cap.pcap, base))
      out << "{\"frame\":" << d.frame << ",\"t_us\":" << d.t_us << ",\"targets\":[]}\n";
  }
  const ExploreInput in = load(cap, base);
  REQUIRE(in.frames.size() >= 50);
  // The capture starts inside a window: frame 0 is partial, so background.frame 0 resolves to
  // the next fully seen frame, as the Pipeline does.
  REQUIRE_FALSE(in.frames[0].fully_seen);
  CHECK(background_source(in, 0) == 1);
  CHECK(background_source(in, 1000) == -1);
  ExploreGrid g = ExploreGrid::single(setting_from_config(base));
  g[Param::kBackground] = {0, 1, 7, 1000};
  g[Param::kThreshold] = {9, 30};
  g[Param::kDilations] = {2, 13};
  std::vector<Confusion> scores;
  std::string error;
  REQUIRE(evaluate_grid(in, g, 2, nullptr, &scores, &error));
  const std::vector<LabelFrame> labels = read(cap.labels);
  std::uint64_t tn = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    Config c = base;
    apply_setting(g.at(i), &c);
    INFO("setting " << setting_text(g.at(i)));
    check_same(scores[i], eval_path(cap.pcap, labels, c));
    tn += scores[i].tn;
  }
  // No background: only the partial first frame is scored (a fault, no detections: TN).
  CHECK(scores[g.index_of({3, 0, 0, 0, 0, 0, 0})].frames() == 1);
  CHECK(scores[g.index_of({3, 0, 0, 0, 0, 0, 0})].tn == 1);
  CHECK(tn > 0);
}

// ---------------------------------------------------------------------------------------------
// Selection on hand-made score tables

namespace {
Confusion conf(std::uint64_t tp, std::uint64_t tn, std::uint64_t fp, std::uint64_t fn) {
  Confusion c;
  c.tp = tp;
  c.tn = tn;
  c.fp_nonempty = fp;
  c.fn = fn;
  return c;
}
}  // namespace

TEST_CASE("explore selection: the F1 bar is strict, then the highest sensitivity wins") {
  // F1 = 2TP / (2TP + FP + FN). 49/1/1: exactly 98 %, not above the bar.
  CHECK_FALSE(passes_f1_bar(conf(49, 0, 1, 1), 9800));
  CHECK(passes_f1_bar(conf(99, 0, 1, 1), 9800));  // 99 %
  CHECK_FALSE(passes_f1_bar(conf(99, 0, 1, 1), 9900));
  CHECK(passes_f1_bar(conf(99, 0, 1, 1), 9850));

  const std::vector<Confusion> table = {
      conf(990, 50, 0, 10),   // F1 99.50, sensitivity 99.00
      conf(49, 50, 1, 1),     // F1 98.00 (not above), sensitivity 98.00
      conf(995, 50, 20, 5),   // F1 98.77, sensitivity 99.50: passes, most sensitive
      conf(1000, 50, 200, 0), // F1 90.91, sensitivity 100: fails the bar
  };
  const Selection s = select_setting(table, 9800);
  CHECK(s.bar_met);
  CHECK(s.passed == 2);
  CHECK(s.index == 2);
  const std::vector<std::size_t> order = rank_settings(table, 9800);
  CHECK(order == std::vector<std::size_t>{2, 0, 1, 3});  // passing by sensitivity; then by F1
}

TEST_CASE("explore selection: ties go to F1, then specificity, then the first setting") {
  // Same sensitivity (99 %): the higher F1 wins.
  std::vector<Confusion> t1 = {conf(99, 10, 1, 1), conf(990, 10, 5, 10)};
  CHECK(select_setting(t1, 9800).index == 1);
  // Same sensitivity and F1 (fractions equal, counts differ): the higher specificity wins.
  std::vector<Confusion> t2 = {conf(99, 10, 1, 1), conf(198, 30, 2, 2)};
  CHECK(select_setting(t2, 9800).index == 1);
  // Everything equal: the lower grid index.
  std::vector<Confusion> t3 = {conf(99, 10, 1, 1), conf(99, 10, 1, 1), conf(99, 10, 1, 1)};
  CHECK(select_setting(t3, 9800).index == 0);
  CHECK(rank_settings(t3, 9800) == std::vector<std::size_t>{0, 1, 2});
}

TEST_CASE("explore selection: nothing above the bar takes the best F1 and says so") {
  const std::vector<Confusion> table = {
      conf(80, 10, 10, 20),   // F1 84.21, sensitivity 80
      conf(90, 10, 30, 0),    // F1 85.71, sensitivity 100
      conf(95, 10, 5, 25),    // F1 86.36, sensitivity 79.17
      conf(0, 10, 0, 0),      // no positives: F1 and sensitivity undefined
  };
  const Selection s = select_setting(table, 9800);
  CHECK_FALSE(s.bar_met);
  CHECK(s.passed == 0);
  CHECK(s.index == 2);
  CHECK(rank_settings(table, 9800) == std::vector<std::size_t>{2, 1, 0, 3});
  ExploreGrid g = ExploreGrid::single(ExploreSetting{});
  g[Param::kThreshold] = {5, 6, 7, 8};
  CHECK(chosen_line(g, table, s, 9800).find("NO setting reached F1 above 98.00 %") != std::string::npos);
  // An undefined F1 never passes, even with a zero bar; a defined one of 0 does not either.
  CHECK_FALSE(passes_f1_bar(conf(0, 10, 0, 0), 0));
  CHECK_FALSE(passes_f1_bar(conf(0, 10, 3, 3), 0));
  // Undefined rates rank below defined ones whatever the others say.
  CHECK(ranks_before(conf(1, 0, 50, 50), 1, conf(0, 100, 0, 0), 0, 9800));
}

TEST_CASE("explore grid: index order, single grids, paper ranges, validation") {
  const ExploreGrid p = paper_ranges();
  CHECK(p.size() == std::size_t{23} * 7 * 6 * 6 * 6 * 6 * 6);
  CHECK(p[Param::kColour] == std::vector<std::uint32_t>{32, 34, 36, 38, 40, 42});
  CHECK(p[Param::kMinArea].front() == 900);
  CHECK(p[Param::kMinArea].back() == 1400);
  // Height varies fastest, background slowest.
  CHECK(p.at(1)[Param::kHeight] == 160);
  CHECK(p.at(6)[Param::kWidth] == 160);
  CHECK(p.at(p.size() - 1)[Param::kBackground] == 23);
  for (std::size_t i : {std::size_t{0}, std::size_t{12345}, p.size() - 1}) {
    const ExploreSetting s = p.at(i);
    std::array<std::size_t, kParamCount> ax{};
    for (std::size_t k = 0; k < kParamCount; ++k)
      ax[k] = static_cast<std::size_t>(std::find(p.values[k].begin(), p.values[k].end(), s.value[k]) - p.values[k].begin());
    CHECK(p.index_of(ax) == i);
  }
  std::string error;
  CHECK(validate_grid(p, paper_config(), &error));
  ExploreGrid bad = p;
  bad[Param::kWidth] = {160, 300};
  CHECK_FALSE(validate_grid(bad, paper_config(), &error));
  CHECK(error.find("image.width = 300") != std::string::npos);
  bad = p;
  bad[Param::kThreshold] = {};
  CHECK_FALSE(validate_grid(bad, paper_config(), &error));
  CHECK(error.find("detect.threshold") != std::string::npos);
  Config c = paper_config();
  apply_setting(p.at(0), &c);
  CHECK(setting_from_config(c) == p.at(0));
}

TEST_CASE("explore staged: each stage varies its pair around the previous choice") {
  const ExploreInput in = load(busy60(), paper_config());
  StagedOptions o;
  o.start = setting_from_config(paper_config());
  o.ranges[Param::kBackground] = {2, 3, 4};
  o.ranges[Param::kThreshold] = {9, 30, 40};
  o.ranges[Param::kDilations] = {8, 13};
  o.ranges[Param::kColour] = {34, 60};
  o.ranges[Param::kMinArea] = {900, 1100};
  o.ranges[Param::kWidth] = {150, 160};
  o.ranges[Param::kHeight] = {160, 170};
  o.keep_backgrounds = 2;
  o.threads = 2;
  std::vector<StageResult> stages;
  ExploreSetting chosen;
  std::string error;
  REQUIRE(run_staged(in, o, &stages, &chosen, &error));
  REQUIRE(stages.size() == 4);
  ExploreSetting before = o.start;
  for (const StageResult& r : stages) {
    INFO("stage " << r.stage);
    CHECK(r.f1_bar_bp == (r.stage == 4 ? 9850u : 9800u));
    for (std::size_t p = 0; p < kParamCount; ++p) {
      const Param param = static_cast<Param>(p);
      if (param == r.row || param == r.column) CHECK(r.grid.values[p] == o.ranges.values[p]);
      else if (param == Param::kBackground) CHECK(r.grid.values[p].size() == (r.stage == 1 ? 3u : 2u));
      else CHECK(r.grid.values[p] == std::vector<std::uint32_t>{before.value[p]});
    }
    CHECK(r.chosen.index == select_setting(r.scores, r.f1_bar_bp).index);
    before = r.grid.at(r.chosen.index);
  }
  CHECK(chosen == before);
  // Stage 2 carries the two best background frames of stage 1, the best first.
  const std::vector<std::size_t> order = rank_settings(stages[0].scores, 9800);
  CHECK(stages[1].grid[Param::kBackground] ==
        std::vector<std::uint32_t>{stages[0].grid.at(order[0])[Param::kBackground],
                                   stages[0].grid.at(order[1])[Param::kBackground]});
  // The busy capture is separable at threshold 30-40: the stages find it.
  CHECK(stages[1].chosen.bar_met);
  CHECK(chosen[Param::kThreshold] >= 30);

  // One stage alone starts from `start`.
  o.only_stage = 3;
  REQUIRE(run_staged(in, o, &stages, &chosen, &error));
  REQUIRE(stages.size() == 1);
  CHECK(stages[0].grid[Param::kThreshold] == std::vector<std::uint32_t>{9});
  CHECK(stages[0].grid[Param::kBackground] == std::vector<std::uint32_t>{5});
}

// ---------------------------------------------------------------------------------------------
// The CLI

TEST_CASE("explore CLI: --grid --json scores equal lxguard eval --json for the same settings") {
  const Capture& cap = busy60();
  const std::string out = std::string(LXG_BUILD_DIR) + "/test-explore-grid.json";
  const auto r = run(kLxguard + " explore --pcap " + cap.pcap + " --labels " + cap.labels +
                     " --grid --backgrounds 2,4 --thresholds 9,35 --dilations 13 --colours 34 --min-areas 1100"
                     " --widths 160 --heights 160 --threads 2 --json " + out);
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("frame_evaluations_per_s = ") != std::string::npos);
  CHECK(r.out.find("chosen:") != std::string::npos);
  std::ifstream f(out);
  const nlohmann::json j = nlohmann::json::parse(f);
  REQUIRE(j["stages"].size() == 1);
  REQUIRE(j["stages"][0]["cells"].size() == 4);
  for (const auto& cell : j["stages"][0]["cells"]) {
    const std::string cfg = std::string(LXG_BUILD_DIR) + "/test-explore-cell.json";
    std::ofstream(cfg) << "{\"background\":{\"frame\":" << cell["background"] << "},\"detect\":{\"threshold\":"
                       << cell["threshold"] << "}}";
    const auto e = run(kLxguard + " eval --json --pcap " + cap.pcap + " --labels " + cap.labels + " --config " + cfg);
    REQUIRE(e.status == 0);
    const nlohmann::json ej = nlohmann::json::parse(e.out);
    INFO(cell.dump());
    for (const char* k : {"tp", "tn", "fp_empty", "fp_nonempty", "fn"}) CHECK(cell[k] == ej[k]);
  }
}

TEST_CASE("explore CLI: the staged run prints the four tables, the choice, the timing; --write-config") {
  const Capture& cap = busy60();
  const std::string cfg = std::string(LXG_BUILD_DIR) + "/test-explore-chosen.json";
  const auto r = run(kLxguard + " explore --pcap " + cap.pcap + " --labels " + cap.labels +
                     " --backgrounds 2..4 --thresholds 9,30..40:10 --dilations 8,13 --colours 34,36 --min-areas 900,1100"
                     " --widths 160 --heights 150..170:10 --write-config " + cfg);
  INFO(r.out);
  REQUIRE(r.status == 0);
  for (const char* s : {"Stage 1", "Stage 2", "Stage 3", "Stage 4", "chosen parameters:", "frame_evaluations_per_s = ",
                        "16 settings x 60 frames", "F1 above 98.50 %"})
    CHECK(r.out.find(s) != std::string::npos);
  // The written config reproduces the chosen setting under lxguard eval.
  const auto e = run(kLxguard + " eval --pcap " + cap.pcap + " --labels " + cap.labels + " --config " + cfg);
  REQUIRE(e.status == 0);
}

TEST_CASE("explore CLI: refusals name the option or field") {
  const Capture& cap = busy60();
  const std::string base = kLxguard + " explore --pcap " + cap.pcap + " --labels " + cap.labels;
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {" --thresholds 5..x", "--thresholds: bad value '5..x'"},
           {" --thresholds 9,9", "--thresholds: 9 is listed twice"},
           {" --widths 300", "image.width = 300"},
           {" --thresholds 255", "detect.threshold = 255"},
           {" --grid --stage 2", "not both"},
           {" --stage 5", "--stage"},
           {" --f1-bar 101", "--f1-bar"}}) {
    const auto r = run(base + c.args);
    INFO(c.args << ": " << r.out);
    CHECK(r.status == 2);
    CHECK(r.out.find(c.message) != std::string::npos);
  }
  auto r = run(kLxguard + " explore --pcap /nonexistent.pcap --labels " + cap.labels);
  CHECK(r.status != 0);
  CHECK(r.out.find("/nonexistent.pcap") != std::string::npos);
  r = run(kLxguard + " explore --pcap " + cap.pcap + " --labels /nonexistent.jsonl");
  CHECK(r.status == 2);
  CHECK(r.out.find("/nonexistent.jsonl") != std::string::npos);
  r = run(kLxguard + " explore --help");
  CHECK(r.status == 0);
  CHECK(r.out.find("--keep-backgrounds") != std::string::npos);
}
