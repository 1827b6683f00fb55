// lxguard explore: the paper's staged fine exploration of the detection parameters (REFERENCE.md
// section 6), or a full grid, scored against labels exactly as `lxguard eval` scores one setting.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lib/explore.h"
#include "tools/lib/explore_report.h"
#include "tools/lib/run_setup.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

using tools::ExploreGrid;
using tools::Param;

constexpr const char* kRangeOption[tools::kParamCount] = {"backgrounds", "thresholds", "dilations", "colours",
                                                          "min-areas",   "widths",     "heights"};
constexpr const char* kStageTitle[tools::kStages] = {
    "Stage 1 (the paper's Table 3): background frame",
    "Stage 2 (Table 4): threshold x dilate iterations",
    "Stage 3 (Table 5): point colour x minimum box limit",
    "Stage 4 (Table 6): image width x height"};

int fail(const std::string& why, int code = 2) {
  std::fflush(stdout);
  std::fprintf(stderr, "lxguard explore: %s\n", why.c_str());
  return code;
}

// "9", "5..11", "32..42:2", or a comma-separated list of those; no value twice.
bool parse_values(const std::string& option, const std::string& text, std::vector<std::uint32_t>* out,
                  std::string* error) {
  out->clear();
  std::set<std::uint32_t> seen;
  auto number = [](const std::string& s, std::uint64_t* v) {
    if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *v = std::stoull(s);
    return *v <= UINT32_MAX;
  };
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::uint64_t lo = 0, hi = 0, step = 1;
    const std::size_t dots = item.find("..");
    bool ok = false;
    if (dots == std::string::npos) {
      ok = number(item, &lo);
      hi = lo;
    } else {
      const std::size_t colon = item.find(':', dots);
      ok = number(item.substr(0, dots), &lo) &&
           number(item.substr(dots + 2, colon == std::string::npos ? std::string::npos : colon - dots - 2), &hi) &&
           (colon == std::string::npos || number(item.substr(colon + 1), &step)) && step > 0 && lo <= hi;
    }
    if (!ok) {
      *error = "--" + option + ": bad value '" + item + "' (expected N, A..B or A..B:STEP, comma-separated)";
      return false;
    }
    for (std::uint64_t v = lo; v <= hi; v += step) {
      if (!seen.insert(static_cast<std::uint32_t>(v)).second) {
        *error = "--" + option + ": " + std::to_string(v) + " is listed twice";
        return false;
      }
      if (out->size() >= 100000) {
        *error = "--" + option + ": more than 100000 values";
        return false;
      }
      out->push_back(static_cast<std::uint32_t>(v));
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return true;
}

// A bar given in percent, kept in hundredths of a percent.
std::optional<std::uint32_t> bar_bp(const tools::Args& args, const char* name, double fallback, std::string* error) {
  auto v = args.get_double(name, fallback, 0.0, 100.0, error);
  if (!v) return std::nullopt;
  return static_cast<std::uint32_t>(std::lround(*v * 100.0));
}

// A one-line bar on stderr, only when it is a terminal.
class ProgressBar {
 public:
  ProgressBar() : enabled_(isatty(2) != 0), t0_(std::chrono::steady_clock::now()) {}
  void show(const std::string& label, std::size_t done, std::size_t total) {
    if (!enabled_ || total == 0) return;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / total);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    std::fprintf(stderr, "\r  %s [%s%s] %3zu%% %zu/%zu frames %.1f s", label.c_str(), std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, '.').c_str(), 100 * done / total, done, total, s);
    std::fflush(stderr);
    shown_ = true;
  }
  void clear() {
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point t0_;
};

bool write_file(const std::string& path, const std::string& text, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f.flush()) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

}  // namespace

int cmd_explore(int argc, char** argv) {
  int code = 0;
  std::vector<tools::OptionSpec> specs = {
      {"pcap", "F", "the capture (lxguard sim writes one with its labels)"},
      {"labels", "L", "its labels (JSON Lines)"},
      {"config", "C", "JSON config: the CR, FoV, pose, area measure and the values a stage does not vary"},
      {"grid", nullptr, "score the whole grid of the ranges below instead of the stages"},
      {"stage", "S", "run stage S (1..4) alone, the other parameters from the config"},
      {"threads", "N", "worker threads (default: the hardware's concurrency)"},
      {"json", "OUT", "write every score, the choice and the timing to OUT"},
      {"write-config", "OUT", "write the config with the chosen parameters to OUT"},
      {"keep-backgrounds", "K", "carry the K best background frames of stage 1 on (the paper: 2; default 1)"},
      {"f1-bar", "P", "F1 bar in % of stages 1-3 and of --grid (default 98)"},
      {"f1-bar-last", "P", "F1 bar in % of stage 4 (default 98.5)"},
      {"top", "N", "with --grid: list the N best settings (default 20)"}};
  std::string range_help[tools::kParamCount];
  const ExploreGrid paper = tools::paper_ranges();
  for (std::size_t p = 0; p < tools::kParamCount; ++p) {
    const auto& v = paper.values[p];
    range_help[p] = std::string(tools::param_config_field(static_cast<Param>(p))) + " values (default " +
                    std::to_string(v.front()) + ".." + std::to_string(v.back()) +
                    (v.size() > 1 && v[1] - v[0] > 1 ? ":" + std::to_string(v[1] - v[0]) : "") + ")";
    specs.push_back({kRangeOption[p], "V", range_help[p].c_str()});
  }
  auto args = tools::parse_or_exit(
      argc, argv, "--pcap F --labels L [--config C] [--grid | --stage S] [options]",
      "The paper's staged fine exploration (section VII.A): stage 1 the golden background frame,\n"
      "then (threshold, dilate iterations), (point colour, min box limit), (width, height). Each\n"
      "stage keeps the settings with F1 above the bar (98 %, 98.5 % for the last) and picks the\n"
      "highest sensitivity among them; ties go to the higher F1, then specificity, then the first\n"
      "value of each range. When none reaches the bar it picks the best F1 and says so. Every\n"
      "score equals what lxguard eval gives for that setting (tracking aside). Ranges: N, A..B,\n"
      "A..B:STEP or comma-separated; background frames count from 0 like background.frame.",
      specs, &code);
  if (!args) return code;
  std::string error;
  if (!args->has("pcap") || !args->has("labels")) return fail("--pcap F and --labels L are required");
  if (args->has("grid") && args->has("stage")) return fail("give --grid or --stage S, not both");
  const auto stage = args->get_int("stage", 0, 1, tools::kStages, &error);
  const auto threads = args->get_int("threads", 0, 1, 256, &error);
  const auto keep = args->get_int("keep-backgrounds", 1, 1, 1000, &error);
  const auto top = args->get_int("top", 20, 1, 1000000, &error);
  const auto bar = bar_bp(*args, "f1-bar", 98.0, &error);
  const auto bar_last = bar_bp(*args, "f1-bar-last", 98.5, &error);
  if (!stage || !threads || !keep || !top || !bar || !bar_last) return fail(error);

  const tools::ReplayedCapture replayed{args->get("pcap"), 0, "lxguard explore"};
  auto setup = tools::RunSetup::create(args->get("config"), "", &error, nullptr, &replayed);
  if (!setup) return fail(error);
  const Config& base = setup->config();
  ExploreGrid ranges = paper;
  for (std::size_t p = 0; p < tools::kParamCount; ++p)
    if (args->has(kRangeOption[p]) && !parse_values(kRangeOption[p], args->get(kRangeOption[p]), &ranges.values[p], &error))
      return fail(error);
  if (!tools::validate_grid(ranges, base, &error)) return fail(error);
  std::vector<tools::LabelFrame> labels;
  if (!tools::read_labels(args->get("labels"), &labels, &error)) return fail(error);

  tools::ExploreInput in;
  if (!tools::load_explore_input(args->get("pcap"), labels, base, &in, &error)) return fail(error, 1);
  std::printf("lxguard explore: %s: %zu frames, %zu CR points decoded once in %.2f s; %zu label frames "
              "(%zu with no frame)\n",
              args->get("pcap").c_str(), in.frames.size(), in.points, in.decode_seconds, in.label_frames,
              in.unreported);
  const bool learned = base.background.mode == BackgroundMode::kLearned;
  if (learned)
    std::printf("background model: learned (calibrate.h) from %u sweeps starting at the background frame, "
                "self-checked, as the Pipeline calibrates\n",
                base.background.calibration_frames);
  else
    std::printf("background model: the paper's golden frame (background.mode \"golden\")\n");

  ProgressBar bar_line;
  const std::clock_t cpu0 = std::clock();
  std::vector<tools::StageResult> stages;
  tools::ExploreSetting chosen;
  tools::ExploreTiming timing;
  timing.decode_seconds = in.decode_seconds;
  timing.frames = in.frames.size();
  timing.threads = *threads ? static_cast<std::size_t>(*threads) : std::max(1u, std::thread::hardware_concurrency());
  if (args->has("grid")) {
    tools::StageResult r;
    r.grid = ranges;
    r.f1_bar_bp = *bar;
    std::printf("grid: %zu settings x %zu frames\n", r.grid.size(), in.frames.size());
    std::fflush(stdout);
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = tools::evaluate_grid(
        in, r.grid, static_cast<unsigned>(*threads),
        [&](std::size_t d, std::size_t t) { bar_line.show("grid", d, t); }, &r.scores, &error);
    bar_line.clear();
    if (!ok) return fail(error, 1);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.chosen = tools::select_setting(r.scores, r.f1_bar_bp);
    std::vector<Param> vary;  // what the grid varies besides the background frame
    for (Param p : tools::varying_params(r.grid))
      if (p != Param::kBackground) vary.push_back(p);
    if (vary.size() <= 2) {
      // Small enough for the paper's table layout (one block per background frame).
      r.row = vary.empty() ? Param::kBackground : vary[0];
      r.column = vary.size() == 2 ? vary[1] : r.row;
      std::fputs(tools::score_table(r.grid, r.scores, r.row, r.column, r.chosen.index, r.f1_bar_bp).c_str(), stdout);
    } else {
      std::printf("  the %zu best settings (+ F1 above %s):\n", static_cast<std::size_t>(*top),
                  tools::bar_text(r.f1_bar_bp).c_str());
      std::fputs(tools::ranked_list(r.grid, r.scores, static_cast<std::size_t>(*top), r.f1_bar_bp).c_str(), stdout);
    }
    std::fputs(tools::chosen_line(r.grid, r.scores, r.chosen, r.f1_bar_bp).c_str(), stdout);
    chosen = r.grid.at(r.chosen.index);
    timing.explore_seconds = r.seconds;
    timing.settings = r.grid.size();
    stages.push_back(std::move(r));
  } else {
    tools::StagedOptions o;
    o.start = tools::setting_from_config(base);
    o.ranges = ranges;
    o.f1_bar_bp = *bar;
    o.last_f1_bar_bp = *bar_last;
    o.keep_backgrounds = static_cast<std::size_t>(*keep);
    o.only_stage = static_cast<int>(*stage);
    o.threads = static_cast<unsigned>(*threads);
    o.progress = [&](int s, std::size_t d, std::size_t t) {
      bar_line.show("stage " + std::to_string(s) + "/" + std::to_string(tools::kStages), d, t);
    };
    const bool ok = tools::run_staged(in, o, &stages, &chosen, &error);
    bar_line.clear();
    if (!ok) return fail(error, 1);
    for (const tools::StageResult& r : stages) {
      std::printf("\n%s%s: %zu settings in %.2f s\n", kStageTitle[r.stage - 1],
                  r.stage != 1 ? "" : learned ? " (the first of the calibration sweeps)" : " (the golden frame)", r.grid.size(), r.seconds);
      std::fputs(tools::score_table(r.grid, r.scores, r.row, r.column, r.chosen.index, r.f1_bar_bp).c_str(), stdout);
      std::fputs(tools::chosen_line(r.grid, r.scores, r.chosen, r.f1_bar_bp).c_str(), stdout);
      timing.explore_seconds += r.seconds;
      timing.settings += r.grid.size();
    }
    std::printf("\nchosen parameters: %s\n", tools::setting_text(chosen).c_str());
  }
  timing.cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  std::fputs(tools::timing_text(timing).c_str(), stdout);
  if (args->has("json") &&
      !write_file(args->get("json"), tools::explore_json(args->get("pcap"), in, stages, chosen, timing), &error))
    return fail(error, 1);
  if (args->has("write-config")) {
    Config c = base;
    tools::apply_setting(chosen, &c);
    if (!write_file(args->get("write-config"), tools::config_to_json(c) + "\n", &error)) return fail(error, 1);
    std::printf("wrote the config with the chosen parameters to %s\n", args->get("write-config").c_str());
  }
  return 0;
}

}  // namespace lxg::cli
