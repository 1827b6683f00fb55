#include "tools/lib/explore.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "lxguard/ingest/sweep.h"
#include "tools/lib/evaluation.h"
#include "tools/lib/pcap_reader.h"

namespace lxg::tools {

// ---------------------------------------------------------------------------------------------
// Settings and grids

const char* param_name(Param p) {
  static const char* const kNames[kParamCount] = {"background", "threshold", "dilations", "colour",
                                                  "min_area",   "width",     "height"};
  return kNames[param_index(p)];
}

const char* param_config_field(Param p) {
  static const char* const kFields[kParamCount] = {
      "background.frame",   "detect.threshold", "detect.dilate_iterations", "image.point_colour",
      "detect.min_area",    "image.width",      "image.height"};
  return kFields[param_index(p)];
}

ExploreSetting setting_from_config(const Config& c) {
  ExploreSetting s;
  s[Param::kBackground] = c.background.frame;
  s[Param::kThreshold] = c.detect.threshold;
  s[Param::kDilations] = c.detect.dilate_iterations;
  s[Param::kColour] = c.image.point_colour;
  s[Param::kMinArea] = c.detect.min_area;
  s[Param::kWidth] = c.image.width;
  s[Param::kHeight] = c.image.height;
  return s;
}

// Values are range-checked by validate_grid before they get here; the casts only narrow types.
void apply_setting(const ExploreSetting& s, Config* c) {
  c->background.frame = s[Param::kBackground];
  c->detect.threshold = static_cast<std::uint8_t>(s[Param::kThreshold]);
  c->detect.dilate_iterations = static_cast<std::uint16_t>(s[Param::kDilations]);
  c->image.point_colour = static_cast<std::uint8_t>(s[Param::kColour]);
  c->detect.min_area = s[Param::kMinArea];
  c->image.width = static_cast<std::uint16_t>(s[Param::kWidth]);
  c->image.height = static_cast<std::uint16_t>(s[Param::kHeight]);
}

std::string setting_text(const ExploreSetting& s) {
  char b[160];
  std::snprintf(b, sizeof b, "background %u, threshold %u, dilations %u, colour %u, min_area %u, %u x %u",
                s[Param::kBackground], s[Param::kThreshold], s[Param::kDilations], s[Param::kColour],
                s[Param::kMinArea], s[Param::kWidth], s[Param::kHeight]);
  return b;
}

std::size_t ExploreGrid::size() const {
  std::size_t n = 1;
  for (const auto& v : values) n *= v.size();
  return n;
}

ExploreSetting ExploreGrid::at(std::size_t index) const {
  ExploreSetting s;
  for (std::size_t p = kParamCount; p-- > 0;) {
    s.value[p] = values[p][index % values[p].size()];
    index /= values[p].size();
  }
  return s;
}

std::size_t ExploreGrid::index_of(const std::array<std::size_t, kParamCount>& axis) const {
  std::size_t i = 0;
  for (std::size_t p = 0; p < kParamCount; ++p) i = i * values[p].size() + axis[p];
  return i;
}

ExploreGrid ExploreGrid::single(const ExploreSetting& s) {
  ExploreGrid g;
  for (std::size_t p = 0; p < kParamCount; ++p) g.values[p] = {s.value[p]};
  return g;
}

ExploreGrid paper_ranges() {
  auto range = [](std::uint32_t lo, std::uint32_t hi, std::uint32_t step) {
    std::vector<std::uint32_t> v;
    for (std::uint32_t x = lo; x <= hi; x += step) v.push_back(x);
    return v;
  };
  ExploreGrid g;
  g[Param::kBackground] = range(1, 23, 1);
  g[Param::kThreshold] = range(5, 11, 1);
  g[Param::kDilations] = range(8, 13, 1);
  g[Param::kColour] = range(32, 42, 2);
  g[Param::kMinArea] = range(900, 1400, 100);
  g[Param::kWidth] = range(150, 200, 10);
  g[Param::kHeight] = range(150, 200, 10);
  return g;
}

bool validate_grid(const ExploreGrid& grid, const Config& base, std::string* error) {
  static constexpr std::uint32_t kLimit[kParamCount] = {kMaxBackgroundFrame, 255, kMaxDilateIterations, 255,
                                                        UINT32_MAX, kMaxImageWidth, kMaxImageHeight};
  if (base.background.update) {
    *error = "background.update: explore scores a fixed background model; turn the guarded update off";
    return false;
  }
  for (std::size_t p = 0; p < kParamCount; ++p) {
    const Param param = static_cast<Param>(p);
    if (grid.values[p].empty()) {
      *error = std::string(param_config_field(param)) + ": no values to explore";
      return false;
    }
    for (std::uint32_t v : grid.values[p]) {
      ExploreSetting s = setting_from_config(base);
      s.value[p] = v;
      Config c = base;
      apply_setting(s, &c);
      const Status st = v > kLimit[p] ? Status(StatusCode::kOutOfRange, "value out of range") : validate(c);
      if (!st.is_ok()) {
        // validate()'s reasons start with the field name already.
        const std::string field = param_config_field(param), reason = st.reason();
        *error = field + " = " + std::to_string(v) + ": " +
                 (reason.rfind(field + ": ", 0) == 0 ? reason.substr(field.size() + 2) : reason);
        return false;
      }
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Input: decoded once

namespace {
struct SweepBuffers {
  Sweep sweep;
  Point points[kMaxFramePoints];
};
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

bool load_explore_input(const std::string& pcap, const std::vector<LabelFrame>& labels, const Config& base,
                        ExploreInput* out, std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  ExploreInput in;
  in.base = base;
  Status st = pipeline_settings(base, &in.settings);
  auto buffers = std::make_unique<SweepBuffers>();
  if (st.is_ok()) st = buffers->sweep.configure(in.settings.sweep, Span<Point>(buffers->points, kMaxFramePoints));
  if (!st.is_ok()) {
    *error = std::string("config: ") + st.reason();
    return false;
  }
  CaptureFile file;
  if (!file.open(pcap, error)) return false;
  // The Pipeline's framing (Pipeline::on_datagram, flush) and its "fully seen" rule
  // (Pipeline::process): the golden background is only ever taken from such a frame.
  auto keep = [&](const Frame& f) {
    ExploreFrame ef;
    ef.t_us = f.stats.t_us;
    ef.stats = f.stats;
    ef.fully_seen = f.stats.points_dropped == 0 && f.stats.coverage_pct >= in.settings.calibration.min_coverage_pct;
    ef.points.resize(f.points.size());
    std::uint32_t cr = 0;
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      const Point& p = f.points[i];
      const bool inside = in.settings.cr.contains(p.x_mm, p.y_mm, p.z_mm);
      ef.points[i] = {p.x_mm, p.z_mm, p.y_mm, p.distance_mm, p.azimuth_cdeg, p.laser, inside};
      cr += inside ? 1u : 0u;
    }
    ef.stats.points = cr;  // (the Pipeline reports the CR's own points)
    in.points += cr;
    in.frames.push_back(std::move(ef));
  };
  UdpDatagram d;
  while (file.next_datagram(in.settings.net, &d)) {
    if (d.kind == PayloadKind::kPosition) {
      PositionPacket pos;
      buffers->sweep.feed_position(d.payload, &pos).ignore();  // timing only, as the Pipeline
      continue;
    }
    const FeedResult r = buffers->sweep.feed(d.payload);
    if (r.frame) keep(*r.frame);
  }
  if (const Frame* f = buffers->sweep.flush()) keep(*f);
  if (!file.end_error().empty()) {
    *error = file.end_error();
    return false;
  }
  if (in.frames.empty()) {
    *error = pcap + ": no frames (" +
             (buffers->sweep.model_status().is_ok() ? std::string("check lidar.source_ip and the ports")
                                                    : std::string(buffers->sweep.model_status().reason())) +
             ")";
    return false;
  }
  std::vector<std::uint32_t> times;
  for (const auto& f : in.frames) times.push_back(f.t_us);
  const std::vector<std::ptrdiff_t> lined_up = line_up_frames(labels, times);
  in.label_frames = labels.size();
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (lined_up[i] < 0) {
      ++in.unreported;
      continue;
    }
    std::vector<BoxXZ> targets;
    for (const auto& t : labels[i].targets) targets.push_back(target_box(t));
    in.frames[static_cast<std::size_t>(lined_up[i])].label_targets.push_back(std::move(targets));
  }
  in.decode_seconds = seconds_since(t0);
  *out = std::move(in);
  return true;
}

std::ptrdiff_t background_source(const ExploreInput& in, std::uint32_t background_frame) {
  for (std::size_t k = background_frame; k < in.frames.size(); ++k)
    if (in.frames[k].fully_seen) return static_cast<std::ptrdiff_t>(k);
  return -1;
}

// ---------------------------------------------------------------------------------------------
// Selection

namespace {

// A rate num/den compared exactly; den == 0 (undefined) ranks below everything defined.
struct Fraction {
  std::uint64_t num = 0, den = 0;
};
int compare(const Fraction& a, const Fraction& b) {
  if (a.den == 0 || b.den == 0) return (a.den != 0) - (b.den != 0);
  const unsigned __int128 l = static_cast<unsigned __int128>(a.num) * b.den;
  const unsigned __int128 r = static_cast<unsigned __int128>(b.num) * a.den;
  return (l > r) - (l < r);
}
Fraction sensitivity(const Confusion& c) { return {c.tp, c.tp + c.fn}; }
Fraction specificity(const Confusion& c) { return {c.tn, c.tn + c.fp()}; }
// F1 = 2PS / (P + S) = 2TP / (2TP + FP + FN); undefined where Confusion::f1() is (no precision
// or no sensitivity), so the ranking and the printed value agree.
Fraction f1(const Confusion& c) {
  if (c.tp + c.fp() == 0 || c.tp + c.fn == 0) return {0, 0};
  return {2 * c.tp, 2 * c.tp + c.fp() + c.fn};
}

}  // namespace

bool passes_f1_bar(const Confusion& c, std::uint32_t f1_bar_bp) {
  const Fraction f = f1(c);
  return f.den != 0 && compare(f, Fraction{f1_bar_bp, 10000}) > 0;
}

bool ranks_before(const Confusion& a, std::size_t ia, const Confusion& b, std::size_t ib,
                  std::uint32_t f1_bar_bp) {
  const bool pa = passes_f1_bar(a, f1_bar_bp), pb = passes_f1_bar(b, f1_bar_bp);
  if (pa != pb) return pa;
  const int by_sens = compare(sensitivity(a), sensitivity(b));
  const int by_f1 = compare(f1(a), f1(b));
  const int first = pa ? by_sens : by_f1;
  if (first != 0) return first > 0;
  const int second = pa ? by_f1 : by_sens;
  if (second != 0) return second > 0;
  const int by_spec = compare(specificity(a), specificity(b));
  if (by_spec != 0) return by_spec > 0;
  return ia < ib;
}

std::vector<std::size_t> rank_settings(const std::vector<Confusion>& scores, std::uint32_t f1_bar_bp) {
  std::vector<std::size_t> order(scores.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return ranks_before(scores[a], a, scores[b], b, f1_bar_bp);
  });
  return order;
}

Selection select_setting(const std::vector<Confusion>& scores, std::uint32_t f1_bar_bp) {
  Selection s;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    s.passed += passes_f1_bar(scores[i], f1_bar_bp);
    if (i > 0 && ranks_before(scores[i], i, scores[s.index], s.index, f1_bar_bp)) s.index = i;
  }
  s.bar_met = !scores.empty() && passes_f1_bar(scores[s.index], f1_bar_bp);
  return s;
}

// ---------------------------------------------------------------------------------------------
// The staged exploration

void stage_params(int stage, Param* row, Param* column) {
  static constexpr Param kRows[kStages] = {Param::kBackground, Param::kThreshold, Param::kColour, Param::kWidth};
  static constexpr Param kColumns[kStages] = {Param::kBackground, Param::kDilations, Param::kMinArea,
                                              Param::kHeight};
  *row = kRows[stage - 1];
  *column = kColumns[stage - 1];
}

bool run_staged(const ExploreInput& in, const StagedOptions& o, std::vector<StageResult>* out,
                ExploreSetting* chosen, std::string* error) {
  out->clear();
  ExploreSetting current = o.start;
  std::vector<std::uint32_t> backgrounds = {current[Param::kBackground]};
  const int first = o.only_stage ? o.only_stage : 1;
  const int last = o.only_stage ? o.only_stage : kStages;
  for (int stage = first; stage <= last; ++stage) {
    StageResult r;
    r.stage = stage;
    stage_params(stage, &r.row, &r.column);
    r.grid = ExploreGrid::single(current);
    r.grid[Param::kBackground] = stage == 1 ? o.ranges[Param::kBackground] : backgrounds;
    r.grid[r.row] = o.ranges[r.row];
    r.grid[r.column] = o.ranges[r.column];
    r.f1_bar_bp = stage == kStages ? o.last_f1_bar_bp : o.f1_bar_bp;
    const auto t0 = std::chrono::steady_clock::now();
    ExploreProgress progress;
    if (o.progress) progress = [&](std::size_t d, std::size_t t) { o.progress(stage, d, t); };
    if (!evaluate_grid(in, r.grid, o.threads, progress, &r.scores, error)) return false;
    r.seconds = seconds_since(t0);
    r.chosen = select_setting(r.scores, r.f1_bar_bp);
    current = r.grid.at(r.chosen.index);
    if (stage == 1) {
      // The K best background frames go on to the later stages, the best first.
      backgrounds.clear();
      for (std::size_t i : rank_settings(r.scores, r.f1_bar_bp)) {
        if (backgrounds.size() >= std::max<std::size_t>(1, o.keep_backgrounds)) break;
        backgrounds.push_back(r.grid.at(i)[Param::kBackground]);
      }
    }
    out->push_back(std::move(r));
  }
  *chosen = current;
  return true;
}

}  // namespace lxg::tools
