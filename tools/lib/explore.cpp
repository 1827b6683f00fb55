#include "tools/lib/explore.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>

#include "lxguard/ccl.h"
#include "lxguard/detect.h"
#include "lxguard/imageops.h"
#include "lxguard/objects.h"
#include "lxguard/raster.h"
#include "lxguard/sweep.h"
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
    ef.fully_seen = f.stats.points_dropped == 0 && f.stats.coverage_pct >= in.settings.min_coverage_pct;
    ef.points.resize(f.points.size());
    for (std::size_t i = 0; i < f.points.size(); ++i) ef.points[i] = {f.points[i].x_mm, f.points[i].z_mm};
    in.points += f.points.size();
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
// The grid engine

namespace {

// Everything one worker thread needs (about 1.2 MB, most of it the labelling scratch).
struct Worker {
  std::vector<Point> points;
  std::uint8_t raw[kMaxImagePixels];
  std::uint8_t smoothed[kMaxImagePixels];
  std::uint8_t diff[kMaxImagePixels];
  GaussianScratch gaussian;
  BitImage binary;
  BitImage dilated;
  BitDilateScratch dilate;
  CclScratch ccl;
  ComponentList components;
  std::vector<BoxXZ> component_boxes;
  std::vector<BoxXZ> detections;
  std::vector<Confusion> scores;
};

ImageView view_of(std::uint8_t* data, const RasterMap& m) { return ImageView{data, m.width, m.height, m.width}; }

void load_points(const ExploreInput& in, std::size_t frame, std::vector<Point>* out) {
  const ExploreFrame& f = in.frames[frame];
  out->resize(f.points.size());
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    (*out)[i].x_mm = f.points[i].x_mm;
    (*out)[i].z_mm = f.points[i].z_mm;
  }
}

// The grid's golden backgrounds, smoothed once per geometry (width, height, colour), and how
// the frames are smoothed: with one background and one threshold per geometry (stages 3 and 4)
// the fused sparse kernel smooths, subtracts and thresholds in one pass, exactly what the
// Pipeline runs; with several, each frame is smoothed once and only the difference and the
// threshold are repeated.
class GridPlan {
 public:
  GridPlan(const ExploreInput& in, const ExploreGrid& g) : in_(in), g_(g) {
    for (std::uint32_t b : g[Param::kBackground]) sources_.push_back(background_source(in, b));
    fused_ = g[Param::kBackground].size() == 1 && g[Param::kThreshold].size() == 1;
  }
  const ExploreGrid& grid() const { return g_; }
  bool fused() const { return fused_; }
  // Frame k is scored for background bi when it comes after the background's source frame.
  bool scored(std::size_t k, std::size_t bi) const {
    return sources_[bi] >= 0 && static_cast<std::ptrdiff_t>(k) > sources_[bi];
  }

  RasterMap map(std::size_t wi, std::size_t hi) const {
    RasterMap m = in_.settings.map;
    m.width = static_cast<std::uint16_t>(g_[Param::kWidth][wi]);
    m.height = static_cast<std::uint16_t>(g_[Param::kHeight][hi]);
    return m;
  }
  std::size_t geometry(std::size_t wi, std::size_t hi, std::size_t ci) const {
    return (wi * g_[Param::kHeight].size() + hi) * g_[Param::kColour].size() + ci;
  }

  bool prepare_backgrounds(Worker* w, std::string* error) {
    const std::size_t nb = g_[Param::kBackground].size();
    slots_.assign(g_[Param::kWidth].size() * g_[Param::kHeight].size() * g_[Param::kColour].size() * nb, {});
    for (std::size_t wi = 0; wi < g_[Param::kWidth].size(); ++wi)
      for (std::size_t hi = 0; hi < g_[Param::kHeight].size(); ++hi)
        for (std::size_t ci = 0; ci < g_[Param::kColour].size(); ++ci)
          for (std::size_t bi = 0; bi < nb; ++bi) {
            if (sources_[bi] < 0) continue;
            const std::size_t geo = geometry(wi, hi, ci);
            // Background frames that resolve to the same source share one image.
            const std::size_t first = static_cast<std::size_t>(
                std::find(sources_.begin(), sources_.end(), sources_[bi]) - sources_.begin());
            if (first < bi) {
              slots_[geo * nb + bi] = slots_[geo * nb + first];
              continue;
            }
            const Status st = prepare(map(wi, hi), static_cast<std::uint8_t>(g_[Param::kColour][ci]),
                                      static_cast<std::size_t>(sources_[bi]), w, &slots_[geo * nb + bi]);
            if (!st.is_ok()) {
              *error = std::string("background: ") + st.reason();
              return false;
            }
          }
    return true;
  }
  ConstImageView background(std::size_t geo, std::size_t bi, const RasterMap& m) const {
    return ConstImageView(slots_[geo * g_[Param::kBackground].size() + bi].smoothed->data(), m.width, m.height, m.width);
  }
  // threshold_bits(background, t) for the grid's one threshold (fused plans only).
  const BitImage& background_above(std::size_t geo, std::size_t bi) const {
    return *slots_[geo * g_[Param::kBackground].size() + bi].above;
  }

 private:
  struct Slot {
    std::shared_ptr<std::vector<std::uint8_t>> smoothed;
    std::shared_ptr<BitImage> above;
  };
  Status prepare(const RasterMap& m, std::uint8_t colour, std::size_t source, Worker* w, Slot* slot) const {
    load_points(in_, source, &w->points);
    slot->smoothed = std::make_shared<std::vector<std::uint8_t>>(std::size_t{m.width} * m.height, 0);
    const ImageView img = view_of(slot->smoothed->data(), m);
    LXG_TRY(raster_points(Span<const Point>(w->points.data(), w->points.size()), m, colour, view_of(w->raw, m)));
    LXG_TRY(gaussian11(view_of(w->raw, m), img, &w->gaussian));
    if (!fused_) return Status::ok();
    slot->above = std::make_shared<BitImage>();
    return threshold_bits(img, static_cast<std::uint8_t>(g_[Param::kThreshold][0]), slot->above.get());
  }

  const ExploreInput& in_;
  const ExploreGrid& g_;
  std::vector<std::ptrdiff_t> sources_;
  bool fused_ = false;
  std::vector<Slot> slots_;
};

// Dilations, labelling and the min-area filter of one threshold mask (w->binary), for every
// dilation count and min area of the grid; ax holds the other axes' indexes.
Status score_mask(const ExploreFrame& f, const ExploreGrid& g, const RasterMap& m, AreaMeasure measure,
                  std::array<std::size_t, kParamCount>* ax, Worker* w) {
  std::size_t& ni = (*ax)[param_index(Param::kDilations)];
  std::size_t& ai = (*ax)[param_index(Param::kMinArea)];
  ObjectParams op;
  op.area_measure = measure;
  for (ni = 0; ni < g[Param::kDilations].size(); ++ni) {
    LXG_TRY(dilate_bits(w->binary, &w->dilated, g[Param::kDilations][ni], &w->dilate));
    // Overflow keeps the first kMaxComponents (a fault frame, still scored with them), as the
    // Pipeline does.
    const Status cs = find_external_components(w->dilated, &w->ccl, &w->components);
    if (!cs.is_ok() && cs.code() != StatusCode::kResourceExhausted) return cs;
    w->component_boxes.clear();
    for (const Component& c : w->components) w->component_boxes.push_back(pixel_box_to_mm(m, c.x, c.y, c.w, c.h));
    for (ai = 0; ai < g[Param::kMinArea].size(); ++ai) {
      op.min_area = g[Param::kMinArea][ai];
      // The Pipeline's objects: the first kMaxObjects kept components, in ccl order.
      w->detections.clear();
      for (std::size_t i = 0; i < w->components.size() && w->detections.size() < kMaxObjects; ++i)
        if (component_kept(w->components[i], op)) w->detections.push_back(w->component_boxes[i]);
      Confusion& score = w->scores[g.index_of(*ax)];
      for (const auto& targets : f.label_targets) score.add(classify_frame(targets, w->detections));
    }
  }
  return Status::ok();
}

// Scores every setting of the grid on frame k into w->scores.
Status score_frame(const ExploreInput& in, const GridPlan& plan, std::size_t k, Worker* w) {
  const ExploreFrame& f = in.frames[k];
  const ExploreGrid& g = plan.grid();
  const std::size_t nb = g[Param::kBackground].size();
  if (f.label_targets.empty()) return Status::ok();
  bool any = false;
  for (std::size_t b = 0; b < nb; ++b) {
    any = any || plan.scored(k, b);
    // Before its golden background the Pipeline reports a frame it did not fully see as a fault,
    // not as calibrating, with no detections; eval scores it so (a hidden target is a miss).
    if (plan.scored(k, b) || f.fully_seen) continue;
    const std::size_t block = g.size() / nb;  // the settings of background b are contiguous
    for (std::size_t i = b * block; i < (b + 1) * block; ++i)
      for (const auto& targets : f.label_targets) w->scores[i].add(classify_frame(targets, {}));
  }
  if (!any) return Status::ok();
  load_points(in, k, &w->points);
  const Span<const Point> pts(w->points.data(), w->points.size());
  const AreaMeasure measure = in.base.detect.area_measure;
  std::array<std::size_t, kParamCount> ax{};
  std::size_t& bi = ax[param_index(Param::kBackground)];
  std::size_t& ti = ax[param_index(Param::kThreshold)];
  std::size_t& ci = ax[param_index(Param::kColour)];
  std::size_t& wi = ax[param_index(Param::kWidth)];
  std::size_t& hi = ax[param_index(Param::kHeight)];
  for (wi = 0; wi < g[Param::kWidth].size(); ++wi)
    for (hi = 0; hi < g[Param::kHeight].size(); ++hi) {
      const RasterMap m = plan.map(wi, hi);
      const ImageView raw = view_of(w->raw, m), smoothed = view_of(w->smoothed, m), diff = view_of(w->diff, m);
      for (ci = 0; ci < g[Param::kColour].size(); ++ci) {
        const std::size_t geo = plan.geometry(wi, hi, ci);
        LXG_TRY(raster_points(pts, m, static_cast<std::uint8_t>(g[Param::kColour][ci]), raw));
        if (plan.fused()) {
          LXG_TRY(gaussian_absdiff_threshold_bits(raw, plan.background(geo, 0, m), plan.background_above(geo, 0),
                                                  static_cast<std::uint8_t>(g[Param::kThreshold][0]), &w->binary,
                                                  &w->gaussian));
          LXG_TRY(score_mask(f, g, m, measure, &ax, w));
          continue;
        }
        LXG_TRY(gaussian11(raw, smoothed, &w->gaussian));
        for (bi = 0; bi < nb; ++bi) {
          if (!plan.scored(k, bi)) continue;  // calibrating for this background
          LXG_TRY(absdiff(smoothed, plan.background(geo, bi, m), diff));
          for (ti = 0; ti < g[Param::kThreshold].size(); ++ti) {
            LXG_TRY(threshold_bits(diff, static_cast<std::uint8_t>(g[Param::kThreshold][ti]), &w->binary));
            LXG_TRY(score_mask(f, g, m, measure, &ax, w));
          }
        }
        bi = 0;
      }
    }
  return Status::ok();
}

}  // namespace

bool evaluate_grid(const ExploreInput& in, const ExploreGrid& grid, unsigned threads,
                   const ExploreProgress& progress, std::vector<Confusion>* out, std::string* error) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  GridPlan plan(in, grid);
  std::vector<std::unique_ptr<Worker>> workers;
  for (unsigned i = 0; i < threads; ++i) {
    workers.push_back(std::make_unique<Worker>());
    workers.back()->scores.assign(grid.size(), Confusion{});
  }
  if (!plan.prepare_backgrounds(workers[0].get(), error)) return false;

  constexpr std::size_t kChunk = 4;  // frames taken at a time: small, so the threads finish together
  const std::size_t total = in.frames.size();
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  auto work = [&](Worker* w) {
    for (;;) {
      const std::size_t k0 = next.fetch_add(kChunk);
      if (k0 >= total || failed) return;
      for (std::size_t k = k0; k < std::min(total, k0 + kChunk); ++k) {
        const Status st = score_frame(in, plan, k, w);
        if (!st.is_ok()) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!failed.exchange(true)) *error = "frame " + std::to_string(k) + ": " + st.reason();
          return;
        }
        ++done;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < threads; ++i) pool.emplace_back(work, workers[i].get());
  // The calling thread reports progress while the workers run (it does no scoring itself).
  if (progress) {
    auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    while (done < total && !failed) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last >= std::chrono::milliseconds(100)) {
        progress(done, total);
        last = now;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  for (auto& t : pool) t.join();
  if (failed) return false;
  if (progress) progress(total, total);
  out->assign(grid.size(), Confusion{});
  for (const auto& w : workers)
    for (std::size_t i = 0; i < grid.size(); ++i) {
      Confusion& c = (*out)[i];
      const Confusion& s = w->scores[i];
      c.tp += s.tp;
      c.tn += s.tn;
      c.fp_empty += s.fp_empty;
      c.fp_nonempty += s.fp_nonempty;
      c.fn += s.fn;
    }
  return true;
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
