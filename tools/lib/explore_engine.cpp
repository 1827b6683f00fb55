// The grid engine of explore.h: the Pipeline's background schedule per setting, the models,
// and the per-frame scoring with the work shared across settings.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "lxguard/image/band.h"
#include "lxguard/site/calibrate.h"
#include "lxguard/scene/clusters.h"
#include "lxguard/image/detect.h"
#include "lxguard/image/imageops.h"
#include "lxguard/scene/isolated.h"
#include "lxguard/scene/objects.h"
#include "lxguard/scene/airborne.h"
#include "lxguard/scene/persistence.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/scene/shadow.h"
#include "lxguard/scene/tilt.h"
#include "lxguard/image/raster.h"
#include "tools/lib/evaluation.h"
#include "tools/lib/explore.h"

namespace lxg::tools {
namespace {

// One setting's objects of one frame behind a gate, kept for the sequential pass of the
// persistence rule (persistence.h: whether an object alarms depends on the sweeps before it, so
// those settings are scored in frame order after the parallel pass, as the Pipeline does).
struct Deferred {
  std::size_t setting = 0;
  std::size_t frame = 0;
  bool frame_ok = true;
  std::vector<Object> objects;  // the Pipeline's: the 3D segments under the kept boxes
  std::vector<BoxXZ> boxes;     // their boxes in the projection plane, as eval scores them
  std::vector<std::uint8_t> tilted;  // per object: tilt-explained (tilt.h), weak for the rule
};

// Everything one worker thread needs (about 1.1 MB, most of it the labelling scratch).
struct Worker {
  std::vector<Point> points;
  OwnedForegroundStage front;  // the Pipeline's front end: what w->raw was made of (front.result())
  std::vector<Point> front_work = std::vector<Point>(kMaxFramePoints);  // its foreground points
  std::uint8_t raw[kMaxImagePixels];
  std::uint8_t smoothed[kMaxImagePixels];
  std::uint8_t diff[kMaxImagePixels];
  DetectScratch detect;
  ComponentList components;
  std::vector<BoxXZ> component_boxes;
  std::vector<BoxXZ> detections;
  ObjectList objects;
  ObjectList segment_objects;
  std::vector<Deferred> deferred;
  std::vector<Confusion> scores;
  std::vector<char> empty_now;  // per schedule: frame k is scored with no detections
};

ImageView view_of(std::uint8_t* data, const RasterMap& m) { return ImageView{data, m.width, m.height, m.width}; }
ConstImageView cview_of(const std::vector<std::uint8_t>& v, const RasterMap& m) {
  return ConstImageView(v.data(), m.width, m.height, m.width);
}

// Frame k's points: the CR's (as the Pipeline keeps them), or with `guard` also those of the
// range gate's guard band (what the gate learns from).
void load_points(const ExploreInput& in, std::size_t frame, std::vector<Point>* out, bool guard = false) {
  const ExploreFrame& f = in.frames[frame];
  out->resize(f.points.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    if (!guard && !f.points[i].in_cr) continue;
    Point& p = (*out)[n++];
    p.x_mm = f.points[i].x_mm;
    p.y_mm = f.points[i].y_mm;
    p.z_mm = f.points[i].z_mm;
    p.distance_mm = f.points[i].distance_mm;
    p.azimuth_cdeg = f.points[i].azimuth_cdeg;
    p.laser = f.points[i].laser;
  }
  out->resize(n);
}

// Frame k's raster, of what the Pipeline's front end (foreground.h) leaves behind `gate` (every
// CR point when null).
Status raster_frame(const ExploreInput& in, std::size_t k, const RasterMap& m, std::uint8_t colour, Worker* w,
                    const RangeGate* gate = nullptr) {
  load_points(in, k, &w->points);
  const Foreground& fg = w->front.run(Span<const Point>(w->points.data(), w->points.size()),
                                      Span<Point>(w->front_work.data(), w->front_work.size()), gate,
                                      foreground_params(in.settings), m);
  return raster_points(fg.points, m, colour, view_of(w->raw, m));
}

// A background model as the Pipeline's calibration made it, for one geometry: the smoothed
// reference, whether it learned a tolerance, and per threshold of the grid its band (band.h)
// and "lower > 0" mask, where the engine needs them.
struct Model {
  std::vector<std::uint8_t> smoothed;
  bool learned = false;
  int gate = -1;  // the range gate its sweeps went through (GridPlan::gate), -1 none
  std::vector<std::vector<std::uint8_t>> lower, upper;  // per threshold index
  std::vector<std::shared_ptr<BitImage>> above;
};

// What the Pipeline does with its background for one setting: frames up to `model_set` are
// calibrating (not scored) except `empty_frames` (faults before the model: not fully seen, or
// the frame a refused calibration ended on), scored with no detections; later frames are
// detected against `model`.
struct Schedule {
  std::ptrdiff_t model_set = -1;  // -1: no model ever (only empty_frames are scored)
  int model = -1;
  std::vector<std::size_t> empty_frames;
};

class GridPlan {
 public:
  GridPlan(const ExploreInput& in, const ExploreGrid& g) : in_(in), g_(g) {
    const CalibrationParams& cp = in.settings.calibration;
    // Only the leave-one-out self-check (3 sweeps or more) depends on the detection settings.
    per_setting_ = calibration_sweeps(cp) >= 3;
    fused_ = g[Param::kBackground].size() == 1 && g[Param::kThreshold].size() == 1;
  }
  const ExploreGrid& grid() const { return g_; }
  bool fused() const { return fused_; }
  std::size_t geometries() const {
    return g_[Param::kWidth].size() * g_[Param::kHeight].size() * g_[Param::kColour].size();
  }
  std::size_t geometry(std::size_t wi, std::size_t hi, std::size_t ci) const {
    return (wi * g_[Param::kHeight].size() + hi) * g_[Param::kColour].size() + ci;
  }
  RasterMap map(std::size_t wi, std::size_t hi) const {
    RasterMap m = in_.settings.map;
    m.width = static_cast<std::uint16_t>(g_[Param::kWidth][wi]);
    m.height = static_cast<std::uint16_t>(g_[Param::kHeight][hi]);
    return m;
  }
  const Schedule& schedule_of(std::size_t setting) const { return schedules_[schedule_index_[setting]]; }
  std::uint32_t schedule_index(std::size_t setting) const { return schedule_index_[setting]; }
  std::size_t schedules() const { return schedules_.size(); }
  const Model& model(int i) const { return *models_[static_cast<std::size_t>(i)]; }
  const RangeGate* gate(int i) const { return i < 0 ? nullptr : gates_[static_cast<std::size_t>(i)].get(); }
  const std::vector<std::uint32_t>& empty_at(std::size_t frame) const { return empty_at_[frame]; }
  // The earliest frame after which some setting of geometry `geo` detects.
  std::ptrdiff_t first_model_set(std::size_t geo) const { return first_set_[geo]; }

  // Runs the Pipeline's calibration for every schedule the grid needs.
  bool prepare(Worker* w, std::string* error) {
    auto cal = std::make_unique<OwnedCalibrator>();
    learner_ = std::make_unique<OwnedRangeGateLearner>();
    auto bg = std::make_unique<Background>();
    schedule_index_.assign(g_.size(), 0);
    first_set_.assign(geometries(), PTRDIFF_MAX);
    std::array<std::size_t, kParamCount> ax{};
    auto& [bi, ti, ni, ci, ai, wi, hi] = ax;
    for (wi = 0; wi < g_[Param::kWidth].size(); ++wi)
      for (hi = 0; hi < g_[Param::kHeight].size(); ++hi)
        for (ci = 0; ci < g_[Param::kColour].size(); ++ci) {
          const std::size_t geo = geometry(wi, hi, ci);
          // (first sweep of the gate or -1, first sweep of the band) -> model
          std::vector<std::pair<std::pair<std::ptrdiff_t, std::size_t>, int>> models_of_geo;
          for (bi = 0; bi < g_[Param::kBackground].size(); ++bi) {
            std::uint32_t shared = UINT32_MAX;  // the (geometry, background) schedule, when shared
            for (ti = 0; ti < g_[Param::kThreshold].size(); ++ti)
              for (ni = 0; ni < g_[Param::kDilations].size(); ++ni)
                for (ai = 0; ai < g_[Param::kMinArea].size(); ++ai) {
                  if (per_setting_ || shared == UINT32_MAX) {
                    Schedule s;
                    std::pair<std::ptrdiff_t, std::size_t> first_sweep{-1, 0};
                    int gate = -1;
                    const Status st = simulate(map(wi, hi), ax, w, cal.get(), bg.get(), &s, &first_sweep, &gate);
                    if (!st.is_ok()) {
                      *error = std::string("calibration: ") + st.reason();
                      return false;
                    }
                    if (s.model_set >= 0) {
                      // The same sweeps make the same model: keep one per first sweep.
                      auto it = std::find_if(models_of_geo.begin(), models_of_geo.end(),
                                             [&](const auto& p) { return p.first == first_sweep; });
                      if (it == models_of_geo.end()) {
                        models_.push_back(make_model(bg.get(), map(wi, hi), error));
                        if (!models_.back()) return false;
                        models_.back()->gate = gate;
                        it = models_of_geo.insert(models_of_geo.end(),
                                                  {first_sweep, static_cast<int>(models_.size() - 1)});
                      }
                      s.model = it->second;
                      first_set_[geo] = std::min(first_set_[geo], s.model_set);
                    }
                    shared = static_cast<std::uint32_t>(schedules_.size());
                    schedules_.push_back(std::move(s));
                  }
                  schedule_index_[g_.index_of(ax)] = shared;
                }
          }
        }
    empty_at_.assign(in_.frames.size(), {});
    for (std::size_t i = 0; i < schedules_.size(); ++i)
      for (std::size_t k : schedules_[i].empty_frames) empty_at_[k].push_back(static_cast<std::uint32_t>(i));
    return true;
  }

 private:
  // The Pipeline's calibration (Pipeline::process, calibrate_with) for one setting, frame by
  // frame from the start, until a model is set; *bg gets the model, *first_sweep its first frame.
  Status simulate(const RasterMap& m, const std::array<std::size_t, kParamCount>& ax, Worker* w, Calibrator* cal,
                  Background* bg, Schedule* out, std::pair<std::ptrdiff_t, std::size_t>* first_sweep, int* gate_out) {
    const auto value = [&](Param p) { return g_[p][ax[param_index(p)]]; };
    const std::uint32_t from = value(Param::kBackground);
    DetectParams dp;
    dp.threshold = static_cast<std::uint8_t>(value(Param::kThreshold));
    dp.dilate_iterations = static_cast<std::uint16_t>(value(Param::kDilations));
    ObjectParams op;
    op.min_area = value(Param::kMinArea);
    op.area_measure = in_.base.detect.area_measure;
    const bool want_gate =
        in_.settings.range_gate.enabled && in_.settings.calibration.mode == BackgroundMode::kLearned;
    int gate = -1;  // the gate learned so far (phase 2 when set)
    cal->abort();
    learner_->abort();
    for (std::size_t k = 0; k < in_.frames.size(); ++k) {
      const ExploreFrame& f = in_.frames[k];
      if (!f.fully_seen) {  // a fault: scored, and it breaks a collection of sweeps
        out->empty_frames.push_back(k);
        if (k >= from) {
          cal->abort();
          learner_->abort();
        }
        continue;
      }
      if (k < from) continue;
      if (want_gate && gate < 0) {  // phase 1 (Pipeline::calibrate_with)
        if (!learner_->started() &&
            !learner_->begin(in_.settings.range_gate, in_.settings.calibration.frames).is_ok()) {
          out->empty_frames.push_back(k);  // (a fault; validate() makes this unreachable)
          continue;
        }
        load_points(in_, k, &w->points, true);
        LXG_TRY(learner_->add_sweep(Span<const Point>(w->points.data(), w->points.size()),
                                    static_cast<std::uint32_t>(k)));
        if (learner_->complete()) {
          gate = gate_from(k + 1 - learner_->report().sweeps);
          if (gate < 0) return Status(StatusCode::kInternal, "explore: range gate refused its sweeps");
          learner_->abort();
        }
        continue;
      }
      if (!cal->started() && !cal->begin(in_.settings.calibration, m.width, m.height, dp, op).is_ok()) {
        out->empty_frames.push_back(k);  // (a fault; validate() makes this unreachable)
        continue;
      }
      LXG_TRY(raster_frame(in_, k, m, static_cast<std::uint8_t>(value(Param::kColour)), w, this->gate(gate)));
      Status st = cal->add_sweep(ConstImageView(view_of(w->raw, m)), f.stats, static_cast<std::uint32_t>(k),
                                 &w->detect.gaussian);
      if (st.is_ok() && cal->complete()) {
        st = cal->finish(bg, &w->detect);
        if (st.is_ok()) {
          out->model_set = static_cast<std::ptrdiff_t>(k);
          *first_sweep = {gate < 0 ? -1 : gate_first_[static_cast<std::size_t>(gate)], cal->report().sweep[0].frame};
          // The Pipeline's gate counts the band model's sweeps too (range_gate.h step 5).
          if (gate >= 0) {
            gate = gate_with_band(gate, cal->report(), w);
            if (gate < 0) return Status(StatusCode::kInternal, "explore: range gate refused its sweeps");
          }
          *gate_out = gate;
          cal->abort();
          return Status::ok();
        }
      }
      if (!st.is_ok()) {  // refused: this frame is a fault, the next one starts again (gate first)
        out->empty_frames.push_back(k);
        cal->abort();
        gate = -1;
      }
    }
    return Status::ok();
  }

  // The gate the learner just learned from the sweeps starting at `first`: one per first sweep
  // (the same sweeps make the same gate). -1 if finish() refused (never expected).
  int gate_from(std::size_t first) {
    for (std::size_t i = 0; i < gate_first_.size(); ++i)
      if (gate_first_[i] == static_cast<std::ptrdiff_t>(first) && !band_gates_[i]) return static_cast<int>(i);
    auto g = std::make_unique<RangeGate>();
    if (!learner_->finish(g.get()).is_ok()) return -1;
    gates_.push_back(std::move(g));
    gate_first_.push_back(static_cast<std::ptrdiff_t>(first));
    band_first_.push_back(-1);
    band_gates_.push_back(false);
    return static_cast<int>(gates_.size() - 1);
  }

  // The gate `gate` completed with the return counts of the band model's sweeps (its unsteady
  // table, range_gate.h step 5), as the Pipeline ends its calibration: one per (gate sweeps,
  // band sweeps). The learner learns the gate again from its sweeps (the same sweeps give the
  // same table) to have the gate sweeps' counts. -1 if the learner refused (never expected).
  int gate_with_band(int gate, const CalibrationReport& band, Worker* w) {
    const std::ptrdiff_t first = gate_first_[static_cast<std::size_t>(gate)];
    const std::ptrdiff_t band_first = band.sweep[0].frame;
    for (std::size_t i = 0; i < band_first_.size(); ++i)
      if (band_first_[i] == band_first && gate_first_[i] == first && band_gates_[i]) return static_cast<int>(i);
    const std::uint16_t n = in_.settings.calibration.frames;
    learner_->abort();
    if (!learner_->begin(in_.settings.range_gate, n).is_ok()) return -1;
    for (std::uint16_t j = 0; j < n; ++j) {
      const std::size_t f = static_cast<std::size_t>(first) + j;
      load_points(in_, f, &w->points, true);
      if (!learner_->add_sweep(Span<const Point>(w->points.data(), w->points.size()), static_cast<std::uint32_t>(f)).is_ok())
        return -1;
    }
    auto g = std::make_unique<RangeGate>();
    if (!learner_->finish(g.get()).is_ok()) return -1;
    for (std::uint16_t j = 0; j < band.sweeps; ++j) {
      load_points(in_, band.sweep[j].frame, &w->points, true);
      learner_->add_band_sweep(Span<const Point>(w->points.data(), w->points.size()));
    }
    const Status st = learner_->finish_unsteady(g.get());
    learner_->abort();
    if (!st.is_ok()) return -1;
    gates_.push_back(std::move(g));
    gate_first_.push_back(first);
    band_first_.push_back(band_first);
    band_gates_.push_back(true);
    return static_cast<int>(gates_.size() - 1);
  }

  std::unique_ptr<Model> make_model(Background* bg, const RasterMap& m, std::string* error) const {
    auto model = std::make_unique<Model>();
    const std::size_t n = std::size_t{m.width} * m.height;
    model->smoothed.assign(bg->smoothed, bg->smoothed + n);
    model->learned = bg->learned;
    // Bands per threshold: always for a learned model; for the paper's golden frame only for
    // the fused kernel (otherwise absdiff + threshold_bits, the same bits: band.h).
    if (!model->learned && !fused_) return model;
    for (std::uint32_t t : g_[Param::kThreshold]) {
      const Status st = background_prepare(bg, static_cast<std::uint8_t>(t));
      if (!st.is_ok()) {
        *error = std::string("background: ") + st.reason();
        return nullptr;
      }
      model->lower.emplace_back(bg->lower, bg->lower + n);
      model->upper.emplace_back(bg->upper, bg->upper + n);
      model->above.push_back(std::make_shared<BitImage>(bg->above));
    }
    return model;
  }

  const ExploreInput& in_;
  const ExploreGrid& g_;
  bool per_setting_ = false;
  bool fused_ = false;
  std::vector<std::unique_ptr<Model>> models_;
  std::unique_ptr<OwnedRangeGateLearner> learner_;
  std::vector<std::unique_ptr<RangeGate>> gates_;
  std::vector<std::ptrdiff_t> gate_first_;  // per gate: its first sweep
  std::vector<std::ptrdiff_t> band_first_;  // per gate: the band's first sweep (gate_with_band)
  std::vector<bool> band_gates_;            // per gate: made by gate_with_band
  std::vector<Schedule> schedules_;
  std::vector<std::uint32_t> schedule_index_;  // per setting
  std::vector<std::vector<std::uint32_t>> empty_at_;  // per frame: schedules scoring it empty
  std::vector<std::ptrdiff_t> first_set_;             // per geometry
};

// Behind a gate with the persistence rule: the Pipeline's objects of this frame (measured, then
// the 3D segments under them, segments.h), kept for the sequential pass.
Status defer_objects(const ExploreInput& in, std::size_t setting, std::size_t k, bool frame_ok, const RasterMap& m,
                     const ObjectParams& op, const RangeGate* gate, Worker* w) {
  const Foreground& fg = w->front.result();
  const Status os = measure_objects(w->components.span(), fg.points, m, op, &w->objects, fg.evidence);
  if (!os.is_ok() && os.code() != StatusCode::kResourceExhausted) return os;
  Span<const Object> objects = w->objects.span();
  if (fg.segments != nullptr && !fg.segments_overflow) {
    const Status ss = w->front.segmenter().make_objects(w->objects.span(), m, in.settings.segments, &w->segment_objects);
    if (!ss.is_ok() && ss.code() != StatusCode::kResourceExhausted) return ss;
    objects = w->segment_objects.span();
  }
  // The airborne rule (airborne.h), as the Pipeline applies it: after the segments.
  ObjectList& list = fg.segments != nullptr && !fg.segments_overflow ? w->segment_objects : w->objects;
  if (gate != nullptr) drop_airborne(&list, fg.points, *gate, airborne_scene(in.settings), in.settings.airborne);
  if (fg.gated) join_shadows(&list, fg.points);  // (shadow.h, as the Pipeline does)
  objects = list.span();
  Deferred d;
  d.setting = setting;
  d.frame = k;
  d.frame_ok = frame_ok;
  d.objects.assign(objects.begin(), objects.end());
  for (const Object& o : objects) {
    d.boxes.push_back(pixel_box_to_mm(m, o.box_x, o.box_y, o.box_w, o.box_h));
    d.tilted.push_back(gate != nullptr && tilt_explained(o, fg.points, *gate) ? 1 : 0);
  }
  w->deferred.push_back(std::move(d));
  return Status::ok();
}

// The sequential pass: each deferred setting's frames in order through its own persistence rule,
// then scored as score_mask scores the others.
Status score_deferred(const ExploreInput& in, const std::vector<std::unique_ptr<Worker>>& workers,
                      std::vector<Confusion>* out) {
  std::vector<const Deferred*> all;
  for (const auto& w : workers)
    for (const Deferred& d : w->deferred) all.push_back(&d);
  std::sort(all.begin(), all.end(), [](const Deferred* a, const Deferred* b) {
    return a->setting != b->setting ? a->setting < b->setting : a->frame < b->frame;
  });
  Persistence rule;
  std::size_t setting = SIZE_MAX;
  std::vector<BoxXZ> detections;
  bool alarm_now[kMaxObjects];
  for (const Deferred* d : all) {
    if (d->setting != setting) {
      LXG_TRY(rule.configure(in.settings.persistence, persistence_cr(in.settings)));
      setting = d->setting;
    }
    bool tilted[kMaxObjects];
    for (std::size_t i = 0; i < d->objects.size(); ++i) tilted[i] = d->tilted[i] != 0;
    rule.step(Span<const Object>(d->objects.data(), d->objects.size()), d->frame_ok, alarm_now, tilted);
    detections.clear();
    for (std::size_t i = 0; i < d->objects.size(); ++i)
      if (alarm_now[i]) detections.push_back(d->boxes[i]);
    for (const auto& targets : in.frames[d->frame].label_targets)
      (*out)[d->setting].add(classify_frame(targets, detections));
  }
  return Status::ok();
}

// Dilations, labelling and the min-area filter of one mask (w->detect.binary), for the
// settings of the current (geometry, background, threshold) that detect with model `m`.
Status score_mask(const ExploreInput& in, const GridPlan& plan, std::size_t k, const RasterMap& m, int model,
                  std::array<std::size_t, kParamCount>* ax, Worker* w) {
  const ExploreGrid& g = plan.grid();
  const ExploreFrame& f = in.frames[k];
  std::size_t& ni = (*ax)[param_index(Param::kDilations)];
  std::size_t& ai = (*ax)[param_index(Param::kMinArea)];
  auto detects = [&] {
    const Schedule& s = plan.schedule_of(g.index_of(*ax));
    return s.model == model && static_cast<std::ptrdiff_t>(k) > s.model_set;
  };
  // The front end's (foreground.h): the small-object rule acts behind a gate only.
  const Foreground& fg = w->front.result();
  ObjectParams op = fg.objects;
  const bool small = op.small_size_mm > 0;
  // (The airborne rule drops objects after the segments, as the Pipeline does: the same path.)
  const bool persist = fg.gated && (in.settings.persistence.enabled() || in.settings.airborne.enabled());
  for (ni = 0; ni < g[Param::kDilations].size(); ++ni) {
    bool any = false;
    for (ai = 0; ai < g[Param::kMinArea].size() && !any; ++ai) any = detects();
    if (!any) continue;
    LXG_TRY(dilate_bits(w->detect.binary, &w->detect.dilated, g[Param::kDilations][ni], &w->detect.dilate));
    // Overflow keeps the first kMaxComponents (a fault frame, still scored with them), as the
    // Pipeline does.
    const Status cs = find_external_components(w->detect.dilated, &w->detect.ccl, &w->components);
    if (!cs.is_ok() && cs.code() != StatusCode::kResourceExhausted) return cs;
    const std::uint32_t dropped_before = w->components.dropped();
    append_clusters(fg, &w->components);
    // The Pipeline's "fully seen" for the persistence rule: no fault of the sweep, the labelling,
    // the clusters or the segmenter.
    const bool frame_ok = f.fully_seen && cs.is_ok() && w->components.dropped() == dropped_before && !fg.segments_overflow;
    w->component_boxes.clear();
    for (const Component& c : w->components) w->component_boxes.push_back(pixel_box_to_mm(m, c.x, c.y, c.w, c.h));
    for (ai = 0; ai < g[Param::kMinArea].size(); ++ai) {
      if (!detects()) continue;
      op.min_area = g[Param::kMinArea][ai];
      // The Pipeline's objects: the first kMaxObjects kept components, in ccl order; with the
      // small-object rule, measure_objects itself (it needs the points).
      w->detections.clear();
      if (persist) {
        LXG_TRY(defer_objects(in, g.index_of(*ax), k, frame_ok, m, op, plan.gate(plan.model(model).gate), w));
        continue;
      }
      if (small) {
        const Status os = measure_objects(w->components.span(), fg.points, m, op, &w->objects, fg.evidence);
        if (!os.is_ok() && os.code() != StatusCode::kResourceExhausted) return os;
        for (const Object& o : w->objects) w->detections.push_back(w->component_boxes[o.component]);
      } else {
        for (std::size_t i = 0; i < w->components.size() && w->detections.size() < kMaxObjects; ++i)
          if (component_kept(w->components[i], op)) w->detections.push_back(w->component_boxes[i]);
      }
      Confusion& score = w->scores[g.index_of(*ax)];
      for (const auto& targets : f.label_targets) score.add(classify_frame(targets, w->detections));
    }
  }
  return Status::ok();
}

// Scores every setting of the grid on frame k into w->scores.
Status score_frame(const ExploreInput& in, const GridPlan& plan, std::size_t k, Worker* w) {
  const ExploreFrame& f = in.frames[k];
  // (Unlabelled frames still feed the persistence rule's memory.)
  if (f.label_targets.empty() && !in.settings.persistence.enabled()) return Status::ok();
  const ExploreGrid& g = plan.grid();
  const std::vector<std::uint32_t>& empties = plan.empty_at(k);
  for (std::uint32_t s : empties) w->empty_now[s] = 1;
  std::array<std::size_t, kParamCount> ax{};
  auto& [bi, ti, ni, ci, ai, wi, hi] = ax;
  for (wi = 0; wi < g[Param::kWidth].size(); ++wi)
    for (hi = 0; hi < g[Param::kHeight].size(); ++hi) {
      const RasterMap m = plan.map(wi, hi);
      for (ci = 0; ci < g[Param::kColour].size(); ++ci) {
        const std::size_t geo = plan.geometry(wi, hi, ci);
        const bool detect = static_cast<std::ptrdiff_t>(k) > plan.first_model_set(geo);
        if (!detect && empties.empty()) continue;
        int raster_gate = -2;  // the gate w->raw was made behind (-1 none; -2 not made yet)
        bool smoothed = false;
        int diff_of = -1;  // the model w->diff was computed against
        for (bi = 0; bi < g[Param::kBackground].size(); ++bi)
          for (ti = 0; ti < g[Param::kThreshold].size(); ++ti) {
            // The models the settings of (geometry, background, threshold) detect with (one,
            // unless learned calibrations were refused for some settings and not others), and
            // the settings that score this frame empty.
            int models[4];
            std::size_t nm = 0;
            bool overflow = false;
            for (ni = 0; ni < g[Param::kDilations].size(); ++ni)
              for (ai = 0; ai < g[Param::kMinArea].size(); ++ai) {
                const std::size_t i = g.index_of(ax);
                const Schedule& s = plan.schedule_of(i);
                if (s.model >= 0 && static_cast<std::ptrdiff_t>(k) > s.model_set) {
                  if (std::find(models, models + nm, s.model) != models + nm) continue;
                  if (nm < 4) models[nm++] = s.model;
                  else overflow = true;
                } else if (w->empty_now[plan.schedule_index(i)]) {
                  for (const auto& targets : f.label_targets) w->scores[i].add(classify_frame(targets, {}));
                }
              }
            if (overflow) return Status(StatusCode::kResourceExhausted, "explore: too many background models");
            for (std::size_t mi = 0; mi < nm; ++mi) {
              const Model& md = plan.model(models[mi]);
              if (raster_gate != md.gate) {  // (one gate per geometry, unless calibrations differ)
                LXG_TRY(raster_frame(in, k, m, static_cast<std::uint8_t>(g[Param::kColour][ci]), w, plan.gate(md.gate)));
                raster_gate = md.gate;
                smoothed = false;
                diff_of = -1;
              }
              const ConstImageView raw(view_of(w->raw, m));
              if (plan.fused() && nm == 1) {
                // One model and one threshold here: the Pipeline's own fused pass.
                LXG_TRY(gaussian_band_bits(raw, cview_of(md.lower[0], m), cview_of(md.upper[0], m), *md.above[0],
                                           &w->detect.binary, &w->detect.gaussian));
              } else {
                if (!smoothed) LXG_TRY(gaussian11(raw, view_of(w->smoothed, m), &w->detect.gaussian));
                smoothed = true;
                const ConstImageView sm(view_of(w->smoothed, m));
                if (md.learned) {
                  LXG_TRY(band_bits(sm, cview_of(md.lower[ti], m), cview_of(md.upper[ti], m), &w->detect.binary));
                } else {
                  // Golden frame: |v - b| > t, the band [b - t, b + t] bit for bit (band.h); the
                  // difference is shared by the thresholds.
                  if (diff_of != models[mi]) LXG_TRY(absdiff(sm, cview_of(md.smoothed, m), view_of(w->diff, m)));
                  diff_of = models[mi];
                  LXG_TRY(threshold_bits(ConstImageView(view_of(w->diff, m)),
                                         static_cast<std::uint8_t>(g[Param::kThreshold][ti]), &w->detect.binary));
                }
              }
              LXG_TRY(score_mask(in, plan, k, m, models[mi], &ax, w));
            }
          }
      }
    }
  for (std::uint32_t s : empties) w->empty_now[s] = 0;
  return Status::ok();
}

}  // namespace

bool evaluate_grid(const ExploreInput& in, const ExploreGrid& grid, unsigned threads,
                   const ExploreProgress& progress, std::vector<Confusion>* out, std::string* error) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  GridPlan plan(in, grid);
  std::vector<std::unique_ptr<Worker>> workers;
  for (unsigned i = 0; i < threads; ++i) workers.push_back(std::make_unique<Worker>());
  if (!plan.prepare(workers[0].get(), error)) return false;
  for (auto& w : workers) {
    w->scores.assign(grid.size(), Confusion{});
    w->empty_now.assign(plan.schedules(), 0);
  }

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
  const Status st = score_deferred(in, workers, out);
  if (!st.is_ok()) {
    *error = std::string("persistence: ") + st.reason();
    return false;
  }
  return true;
}

}  // namespace lxg::tools
