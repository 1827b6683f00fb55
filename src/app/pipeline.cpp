#include "lxguard/app/pipeline.h"

#include <cstddef>

#include "lxguard/base/lidar_time.h"
#include "lxguard/scene/shadow.h"
#include "lxguard/scene/tilt.h"

namespace lxg {

// The segment lists carry from the segmenter's run() to make_objects() in the shared phase
// storage; the guarded update's frame, written after both, must not reach them (segments.h).
static_assert(offsetof(ForegroundScratch, segments) + offsetof(SegmenterScratch, segments) >= kMaxImagePixels,
              "the guarded update's frame overlaps the segment lists");

Status pipeline_settings(const Config& c, PipelineSettings* out) {
  LXG_TRY(validate(c));
  PipelineSettings s;
  s.net.source_ip = c.lidar.source_ip;
  s.net.data_port = c.lidar.data_port;
  s.net.position_port = c.lidar.position_port;

  double rotation_deg[3];
  for (int i = 0; i < 3; ++i) rotation_deg[i] = c.pose.rotation_cdeg[i] / 100.0;
  auto pose = make_pose(rotation_deg, c.pose.translation_mm);
  if (!pose.is_ok()) return pose.status();
  s.sweep.pose = *pose;
  // Config: [start, end) with end 36000 allowed; the sweep's window takes end modulo a turn
  // (start == end there means the full circle, which the config spells [0, 36000)).
  s.sweep.fov.start_cdeg = c.fov.start_cdeg;
  s.sweep.fov.end_cdeg = static_cast<std::uint16_t>(c.fov.end_cdeg % kFullTurnCdeg);
  s.cr = CropBox{c.cr.x.min_mm, c.cr.x.max_mm, c.cr.y.min_mm,
                 c.cr.y.max_mm, c.cr.z.min_mm, c.cr.z.max_mm};
  s.sweep.crop = s.cr;
  if (range_gate_active(c)) {
    constexpr std::int32_t g = kRangeGateGuardMm;  // (validate() bounds the CR to +-100 m)
    s.sweep.crop = CropBox{s.cr.x_min_mm - g, s.cr.x_max_mm + g, s.cr.y_min_mm - g,
                           s.cr.y_max_mm + g, s.cr.z_min_mm - g, s.cr.z_max_mm + g};
  }
  s.map = RasterMap{c.cr.x.min_mm, c.cr.x.max_mm, c.cr.z.min_mm,
                    c.cr.z.max_mm, c.image.width,  c.image.height};
  s.point_colour = c.image.point_colour;
  s.detect.threshold = c.detect.threshold;
  s.detect.dilate_iterations = c.detect.dilate_iterations;
  s.objects = object_params(c);
  s.tracker = tracker_params(c);
  s.segments = segment_params(c);
  s.alarm = alarm_params(c);
  s.background_frame = c.background.frame;
  s.calibration = calibration_params(c);
  s.update = update_params(c);
  s.range_gate = range_gate_params(c);
  s.isolated = isolated_params(c);
  s.persistence = persistence_params(c);
  s.airborne = airborne_params(c);
  s.geometry = calibration_geometry(c);
  *out = s;
  return Status::ok();
}

Status Pipeline::configure(const PipelineSettings& s) {
  configured_ = false;
  if (!s.map.valid() || s.map.width > kMaxImageWidth || s.map.height > kMaxImageHeight)
    return Status(StatusCode::kInvalidArgument, "image: size must be 1.." LXG_STRINGIFY(LXG_MAX_IMAGE_WIDTH) " x 1.." LXG_STRINGIFY(LXG_MAX_IMAGE_HEIGHT));
  if (!s.cr.valid()) return Status(StatusCode::kInvalidArgument, "cr_mm: min must be below max");
  // The sweep crops to the CR itself too (fit_sweep_crop): it must fit the points (point.h).
  if (!LXG_WIDE_POINTS && !s.cr.within(kMaxPointCoordMm))
    return Status(StatusCode::kInvalidArgument, "cr_mm: beyond the points' 16-bit coordinates (LXG_WIDE_POINTS=1 for more)");
  LXG_TRY(validate(s.calibration));
  LXG_TRY(validate(s.update));
  LXG_TRY(validate(s.range_gate));
  LXG_TRY(validate(s.isolated));
  LXG_TRY(validate(s.segments));
  LXG_TRY(validate(s.airborne));
  LXG_TRY(validate(s.objects));
  if (s.frame_points > kMaxFramePoints)
    return Status(StatusCode::kInvalidArgument, "frame_points: above the build's kMaxFramePoints (LXG_MAX_FRAME_POINTS)");
  if (s.range_gate.enabled && s.calibration.mode == BackgroundMode::kLearned)
    LXG_TRY(validate_gate_sweeps(s.range_gate, s.calibration.frames));
  // The range gate's tables cover the FoV's window (range_gate.h): a FoV wider than they hold
  // takes no gate (refused here when one is wanted, and in a calibration file).
  RangeGateWindow window;
  const Status window_fits = RangeGateWindow::for_fov(s.sweep.fov.start_cdeg, s.sweep.fov.width_cdeg(), &window);
  if (!window_fits.is_ok() && s.range_gate.enabled && s.calibration.mode == BackgroundMode::kLearned)
    return window_fits;
  LXG_TRY(sweep_.configure(s.sweep, Span<Point>(frame_points(), s.frame_points == 0 ? kMaxFramePoints : s.frame_points)));
  sweep_.set_room_maker(&Pipeline::make_room, this);
  packing_ = Packing{};
  gate_.set_window(window);
  tracker_ = Tracker{};  // a new configuration is a new life: track IDs from 1 again
  LXG_TRY(tracker_.configure(s.tracker));
  LXG_TRY(alarm_.configure(s.alarm));
  LXG_TRY(persistence_.configure(s.persistence, persistence_cr(s)));
  settings_ = s;
  net_counters_ = NetCounters{};
  frames_ = 0;
  last_points_ = {};
  last_xyz_ = {};
  forget_model(s.background_frame);
  configured_ = true;
  return Status::ok();
}

Status Pipeline::set_background_raw(ConstImageView raw) {
  if (raw.width != settings_.map.width || raw.height != settings_.map.height)
    return Status(StatusCode::kInvalidArgument, "background: size differs from image.width x height");
  LXG_TRY(background_from_raw(raw, &background_, &scratch_.gaussian));
  gate_.clear();
  model_adopted(BackgroundMode::kGolden, true);
  fit_sweep_crop();
  return Status::ok();
}

Status Pipeline::set_background_smoothed(ConstImageView smoothed) {
  if (smoothed.width != settings_.map.width || smoothed.height != settings_.map.height)
    return Status(StatusCode::kInvalidArgument, "background: size differs from image.width x height");
  LXG_TRY(background_from_smoothed(smoothed, &background_));
  gate_.clear();
  model_adopted(BackgroundMode::kGolden, true);
  fit_sweep_crop();
  return Status::ok();
}

Status Pipeline::load_calibration(ByteSpan file, CalibrationFileInfo* info) {
  if (!configured_) return Status(StatusCode::kFailedPrecondition, "pipeline: not configured");
  CalibrationFileInfo got;
  LXG_TRY(decode_calibration_file(file, settings_.geometry, &background_, &got, &gate_));
  model_adopted(got.mode, true);
  fit_sweep_crop();
  if (info) *info = got;
  return Status::ok();
}

void Pipeline::start_calibration() { forget_model(frames_); }

void Pipeline::forget_model(std::uint32_t calibrate_from) {
  background_.width = background_.height = 0;  // (not a fresh object: it is large)
  gate_.clear();
  gate_learner_.abort();
  calibrate_from_ = calibrate_from;
  tracker_.reset();
  alarm_.reset();
  persistence_.reset();
  model_adopted(settings_.calibration.mode, false);
  fit_sweep_crop();
}

void Pipeline::restart_stream() {
  sweep_.reset();
  packing_ = Packing{};  // (the frame it was packing is gone)
  tracker_.reset();
  alarm_.reset();
  persistence_.reset();
  quiet_us_ = 0;
  have_prev_t_ = false;
  if (!background_.valid() && !background_given_) {
    calibrator_.abort();
    gate_learner_.abort();
    gate_.clear();
    if (calibrate_from_ < frames_) calibrate_from_ = frames_;
  }
}

void Pipeline::model_adopted(BackgroundMode mode, bool given) {
  background_mode_ = mode;
  background_given_ = given;
  calibrator_.abort();
  // (A model given while the band phase counted returns: the count would hold the phase
  // buffers for good, and monitoring's clusters, segments and update would never run.)
  gate_learner_.abort();
  quiet_us_ = 0;
  since_update_us_ = 0;
  have_prev_t_ = false;
  updates_ = 0;
  last_update_t_us_ = 0;
}

ConstImageView Pipeline::last_raw() const {
  return ConstImageView(raw_, settings_.map.width, settings_.map.height, settings_.map.width);
}

const FrameReport* Pipeline::on_ethernet_frame(ByteSpan frame) {
  if (!configured_) return nullptr;
  UdpDatagram d;
  if (!parse_frame(frame, settings_.net, &net_counters_, &d).is_ok()) return nullptr;
  return on_datagram(d.kind, d.payload);
}

const FrameReport* Pipeline::on_datagram(PayloadKind kind, ByteSpan payload) {
  if (!configured_) return nullptr;
  if (kind == PayloadKind::kPosition) {
    PositionPacket p;
    sweep_.feed_position(payload, &p).ignore();  // counted by the sweep; timing only
    return nullptr;
  }
  const FeedResult r = sweep_.feed(payload);
  return r.frame ? process(*r.frame, true) : nullptr;
}

const FrameReport* Pipeline::on_received_datagram(std::uint32_t source_ip,
                                                  std::uint16_t destination_port, ByteSpan payload) {
  if (!configured_) return nullptr;
  PayloadKind kind;
  if (!classify_datagram(settings_.net, source_ip, destination_port, &net_counters_, &kind).is_ok())
    return nullptr;
  return on_datagram(kind, payload);
}

const FrameReport* Pipeline::flush() {
  if (!configured_) return nullptr;
  const Frame* f = sweep_.flush();
  return f ? process(*f, true) : nullptr;
}

const FrameReport* Pipeline::on_frame(const Frame& frame) {
  return configured_ ? process(frame, false) : nullptr;
}

// One frame, step by step: crop, front end (range gate), faults, raster, then either a step of
// the calibration (no model yet) or detection, objects, tracking, alarm and the guarded update.
const FrameReport* Pipeline::process(const Frame& frame, bool from_sweep) {
  FrameReport& r = report_;
  r = FrameReport{};
  r.frame = frames_++;
  r.t_us = frame.stats.t_us;
  r.sweep = frame.stats;
  classify_faults(frame.stats, &r);
  // A frame the sweep filled was packed as it came (pack()): for the state it was collected in.
  // Should a model have come or gone since, it is not what this frame needs: a fault, never used.
  const FrameForm packed = from_sweep ? packing_.form : FrameForm::kPoints;
  const bool stale = packed != FrameForm::kPoints &&
                     (packed != packing_form() || packing_.fed_learner != feeds_learner(r.frame));
  if (stale) {
    r.fault = FaultCode::kInternal;
    r.fault_reason = "frame: packed for the model it was collected under, which changed";
  } else if (packed == FrameForm::kForeground && r.fault == FaultCode::kOverload) {
    r.fault_reason = "frame: more foreground points than the frame buffer holds";
  }
  const bool had_model = background_.valid();
  // A frame partly decoded with the CR's crop before the model was dropped lacks guard-band
  // points (fit_sweep_crop): calibration starts with the next one.
  if (!had_model && from_sweep && frame.stats.crop_changed && calibrate_from_ <= r.frame) calibrate_from_ = r.frame + 1;
  const bool calibrating = !had_model && !background_given_ && r.frame >= calibrate_from_;
  // The range gate learns from the guard band's points too, which the crop drops in place: its
  // sweep is added first (its result is acted on in calibrate_step, after the front end).
  // (A packed frame gave the learner its points as they came: its sweep is committed below.)
  Status gate_sweep = Status::ok();
  const bool learns = calibrating && r.fault == FaultCode::kNone && (gate_phase() || gate_learner_.counting_band());
  if (learns && packed == FrameForm::kPoints && gate_phase()) gate_sweep = add_gate_sweep(frame.points, r.frame);
  else if (learns && packed == FrameForm::kPoints)
    gate_learner_.add_band_sweep(frame.points);  // how often each ray returns (range_gate.h step 5)
  last_xyz_ = {};
  ImageView raw;
  if (packed == FrameForm::kPoints) {
    last_points_ = crop_to_cr(frame, from_sweep, &r);
    if (cr_observer_ != nullptr) cr_observer_(cr_observer_context_, last_points_, true);
    run_front_end(last_points_, &r);
    raw = rasterise(front_.result().points);
  } else {
    last_points_ = finish_packing(frame, stale, &r);
    if (learns) gate_sweep = packing_.learner.is_ok() ? gate_learner_.commit_sweep() : packing_.learner;
    run_front_end(last_points_, &r);
    r.gated_points += packing_.gated;
    raw = packed == FrameForm::kXyz && !stale ? rasterise(last_xyz_) : rasterise(front_.result().points);
  }
  if (from_sweep) packing_ = Packing{};
  if (!had_model) {
    if (calibrating) calibrate_step(gate_sweep, raw, &r);
  } else {
    detect_objects(raw, &r);
    track_and_alarm(frame.stats.t_us, &r);
    guarded_update(raw, frame.stats.t_us, &r);
  }
  finish_report(had_model, &r);
  fit_sweep_crop();
  return &r;
}

// With a model the guard band is of no use (only calibration learns from it: range_gate.h), so
// the sweep crops to the CR itself: the guard band's returns are never made into points, and
// crop_to_cr has nothing to do. Without one (calibrating) it crops with the guard band.
void Pipeline::fit_sweep_crop() { sweep_.set_crop(background_.valid() ? settings_.cr : settings_.sweep.crop); }

// While calibrating with the gate on, the sweep crops to the CR grown by the range gate's guard
// band (what the gate learns from); everything else sees the CR's own points only. With a model
// the sweep crops to the CR (fit_sweep_crop) and a frame wholly decoded so needs nothing here. The sweep's frame is in our
// buffer (released at the next feed), so it is filtered there in place: one frame buffer, no
// copy. A frame from on_frame() is filtered into that buffer; beyond its capacity the frame is
// an overload fault and the rest is not looked at (never an overflow).
Span<const Point> Pipeline::crop_to_cr(const Frame& frame, bool from_sweep, FrameReport* r) {
  const Span<const Point> points = frame.points;
  const bool cropped = from_sweep ? sweep_.config().crop == settings_.cr && !frame.stats.crop_changed
                                  : settings_.sweep.crop == settings_.cr;
  if (cropped) return points;
  const CropBox& b = settings_.cr;
  std::size_t n = 0;
  std::size_t overflow = 0;
  for (const Point& p : points) {
    if (!b.contains(p.x_mm, p.y_mm, p.z_mm)) continue;
    if (n == frame_capacity()) {
      ++overflow;
      continue;
    }
    frame_points()[n++] = p;  // n <= the index read: in place, never ahead of the reader
  }
  r->sweep.points = static_cast<std::uint32_t>(n);
  if (overflow > 0) {
    r->sweep.points_dropped += static_cast<std::uint32_t>(overflow);
    if (r->fault == FaultCode::kNone) {
      r->fault = FaultCode::kOverload;
      r->fault_reason = "frame: more CR points than the frame buffer holds";
    }
  }
  return Span<const Point>(frame_points(), n);
}

// A frame that fills the frame buffer is packed to what process() will read of it in the state
// the Pipeline is in (packing_form(), pipeline.h): behind a gate (a model with one, or the band
// calibration) its foreground, otherwise (golden mode, learned mode without a gate, the gate's
// first phase, frames before a calibration) its x, y and z. The gate's calibration reads every
// point of its crop (the learner's nearest ranges, the band phase's return counts): a frame of
// it gives the learner its points as they come, before they are packed.
bool Pipeline::feeds_learner(std::uint32_t frame) const {
  return gate_wanted() && !background_.valid() && !background_given_ && frame >= calibrate_from_;
}

std::size_t Pipeline::make_room(void* pipeline, std::size_t count) { return static_cast<Pipeline*>(pipeline)->pack(count); }

// The sweep's frame filled the buffer (sweep.h, set_room_maker): the points not yet packed, up
// to `count`, are cropped to the CR and shown to the observer, then gated (the foreground stays,
// in order, behind the packed part) or made XyzPoints (written after the packed ones: XyzPoint k
// lies at or before Point k / 2, never ahead of the reader). Returns the first free slot.
std::size_t Pipeline::pack(std::size_t count) {
  if (packing_.form == FrameForm::kPoints) {
    packing_.form = packing_form();
    // (The frame being collected is the next one: frames_.)
    packing_.fed_learner = feeds_learner(frames_);
    if (packing_.fed_learner) {
      if (gate_phase() && !gate_learner_.started())
        packing_.learner = gate_learner_.begin(settings_.range_gate, settings_.calibration.frames, gate_.window());
      if (packing_.learner.is_ok())
        packing_.learner = gate_phase() ? gate_learner_.open_sweep(frames_) : gate_learner_.open_band_sweep();
    }
  }
  const auto unpacked = [&] { return packing_.form == FrameForm::kXyz ? (packing_.packed + 1) / 2 : packing_.packed; };
  Point* const pts = frame_points();
  const std::size_t from = unpacked();
  if (packing_.fed_learner && packing_.learner.is_ok()) gate_learner_.add_points(Span<const Point>(pts + from, count - from));
  std::size_t n = from;
  for (std::size_t i = from; i < count; ++i)
    if (settings_.cr.contains(pts[i].x_mm, pts[i].y_mm, pts[i].z_mm)) pts[n++] = pts[i];
  const Span<const Point> cr(pts + from, n - from);
  packing_.cr_points += static_cast<std::uint32_t>(cr.size());
  if (cr_observer_ != nullptr) {
    cr_observer_(cr_observer_context_, cr, !packing_.observed);
    packing_.observed = true;
  }
  if (packing_.form == FrameForm::kForeground) {
    const std::size_t kept = gate_.filter(cr, pts + packing_.packed);  // (writes at or before each read)
    packing_.gated += static_cast<std::uint32_t>(cr.size() - kept);
    packing_.packed += kept;
  } else {
    XyzPoint* const xyz = frame_xyz();
    for (const Point& p : cr) {
      const XyzPoint q{p.x_mm, p.y_mm, p.z_mm};
      xyz[packing_.packed++] = q;
    }
  }
  return unpacked();
}

// A packed frame at its end: the rest packed the same way, then its CR points as process() reads
// them (the foreground behind a gate; none without one: last_xyz_ holds them). A stale one
// (process()) is used for nothing.
Span<const Point> Pipeline::finish_packing(const Frame& frame, bool stale, FrameReport* r) {
  pack(frame.points.size());
  r->sweep.points = packing_.cr_points;
  if (stale) {
    packing_.gated = 0;
    return {};
  }
  if (packing_.form == FrameForm::kXyz) {
    last_xyz_ = Span<const XyzPoint>(frame_xyz(), packing_.packed);
    return {};
  }
  return Span<const Point>(frame_points(), packing_.packed);
}

// Learned mode's front end (foreground.h): the range gate, the isolated filter, the clusters.
void Pipeline::run_front_end(Span<const Point> cr_points, FrameReport* r) {
  // In place: behind a gate the foreground overwrites the CR points in the frame buffer.
  ForegroundParams params = foreground_params(settings_);
  params.clusters = phase_buffers_free(Phase::kFrontEnd).is_ok();  // not while calibrating
  const Foreground& fg = front_.run(cr_points, Span<Point>(frame_points(), frame_capacity()), &gate_, params, settings_.map);
  if (fg.gated) last_points_ = fg.points;
  r->range_gate = fg.gated;
  r->gated_points = fg.gated_points;
  r->isolated_points = fg.isolated_points;
}

// What makes a frame not fully seen, most specific reason first.
void Pipeline::classify_faults(const FrameStats& stats, FrameReport* r) const {
  if (stats.points_dropped > 0) {
    r->fault = FaultCode::kOverload;
    r->fault_reason = "frame: more CR points than the frame buffer holds";
  } else if (stats.coverage_pct < settings_.calibration.min_coverage_pct) {
    r->fault = FaultCode::kFovCoverage;
    r->fault_reason = "frame: the sweep covered too little of the field of view";
  }
}

template <typename P>
ImageView Pipeline::rasterise(Span<const P> points) {
  const ImageView raw{raw_, settings_.map.width, settings_.map.height, settings_.map.width};
  raster_points(points, settings_.map, settings_.point_colour, raw).ignore();  // sizes checked in configure
  return raw;
}

// The image chain's components, the front end's clusters, then the objects they make.
void Pipeline::detect_objects(ConstImageView raw, FrameReport* r) {
  DetectStats ds;
  const Status det = detect_components(raw, &background_, settings_.detect, &scratch_, &components_, &ds);
  r->components = ds.ccl.external;
  if (!det.is_ok() && r->fault == FaultCode::kNone) {
    r->fault = det.code() == StatusCode::kResourceExhausted ? FaultCode::kOverload : FaultCode::kInternal;
    r->fault_reason = det.reason();
  }
  const Foreground& fg = front_.result();
  const std::uint32_t dropped_before = components_.dropped();
  append_clusters(fg, &components_);
  if (components_.dropped() > dropped_before && r->fault == FaultCode::kNone) {
    r->fault = FaultCode::kOverload;
    r->fault_reason = "clusters: more components than kMaxComponents";
  }
  // (A frame packed to x, y, z has no gate, so no evidence: the small-object rule is off.)
  const Status obj = last_xyz_.empty() ? measure_objects(components_.span(), fg.points, settings_.map, fg.objects, &objects_, fg.evidence)
                                       : measure_objects(components_.span(), last_xyz_, settings_.map, fg.objects, &objects_);
  if (!obj.is_ok() && obj.code() != StatusCode::kResourceExhausted && r->fault == FaultCode::kNone) {
    r->fault = FaultCode::kInternal;
    r->fault_reason = obj.reason();
  }
  r->objects_dropped = objects_.dropped();
  split_into_segments(r);
  drop_airborne_objects(r);
  // Behind a gate, a small object on the rays just past a nearer one's silhouette joins it
  // (shadow.h: mixed pixels at its edge, rays through its windows).
  if (front_.result().gated) join_shadows(&objects_, front_.result().points);
  hold_weak_objects(r);
}

// Behind a gate, small objects with free space under them are weather (airborne.h): left out
// before the persistence rule and the tracker, counted.
void Pipeline::drop_airborne_objects(FrameReport* r) {
  const Foreground& fg = front_.result();
  if (!fg.gated) return;
  r->airborne_objects = static_cast<std::uint32_t>(
      drop_airborne(&objects_, fg.points, gate_, airborne_scene(settings_), settings_.airborne));
}

// Behind a gate, weak objects wait until they persist (persistence.h): those held leave the
// frame's objects (they raise nothing, and the segments split only what alarms) and are counted.
void Pipeline::hold_weak_objects(FrameReport* r) {
  if (!front_.result().gated || !persistence_.params().enabled()) return;
  bool alarm_now[kMaxObjects];
  bool tilted[kMaxObjects];  // (tilt.h: what a shaken mast explains must persist too)
  mark_tilt_explained(objects_.span(), front_.result().points, gate_, tilted);
  r->held_objects = static_cast<std::uint32_t>(
      persistence_.step(objects_.span(), r->fault == FaultCode::kNone, alarm_now, tilted));
  if (r->held_objects == 0) return;
  std::size_t n = 0;
  for (std::size_t i = 0; i < objects_.size(); ++i)
    if (alarm_now[i]) objects_[n++] = objects_[i];
  while (objects_.size() > n) objects_.pop_back();
}

// Behind a gate, the objects the chain kept are replaced by the 3D segments under them
// (segments.h); a frame the segmenter could not hold keeps the chain's objects and is a fault.
void Pipeline::split_into_segments(FrameReport* r) {
  const Foreground& fg = front_.result();
  if (fg.segments == nullptr) return;
  if (fg.segments_overflow) {
    if (r->fault == FaultCode::kNone) {
      r->fault = FaultCode::kOverload;
      r->fault_reason = "segments: more foreground returns or segments than segments.h holds";
    }
    return;
  }
  chain_objects_ = objects_;
  const Status st = front_.segmenter().make_objects(chain_objects_.span(), settings_.map, settings_.segments, &objects_);
  objects_.add_dropped(chain_objects_.dropped());
  if (!st.is_ok() && st.code() != StatusCode::kResourceExhausted && r->fault == FaultCode::kNone) {
    r->fault = FaultCode::kInternal;
    r->fault_reason = st.reason();
  }
  r->objects_dropped = objects_.dropped();
}

// The tracker takes the objects (a frame not fully seen only coasts its tracks), then the alarm.
void Pipeline::track_and_alarm(std::uint32_t t_us, FrameReport* r) {
  const bool frame_ok = r->fault == FaultCode::kNone;
  // Behind a gate the objects are the segments (segments.h), followed with the growing-memory
  // start (tracker.h); golden mode keeps the paper's chain and its two-point start. (A model
  // from a file may bring a gate whatever the config's mode: asked per frame.)
  const bool schedule = front_.result().gated;
  if (tracker_.params().schedule != schedule) {
    TrackerParams tp = tracker_.params();
    tp.schedule = schedule;
    tracker_.configure(tp).ignore();  // (validated in configure())
  }
  const Status tracked = tracker_.update(&objects_, t_us, frame_ok);
  if (!tracked.is_ok() && frame_ok) {
    r->fault = FaultCode::kInternal;
    r->fault_reason = tracked.reason();
  }
  const std::uint32_t detections = static_cast<std::uint32_t>(objects_.size()) + objects_.dropped();
  r->alarm_status = alarm_.update(r->fault == FaultCode::kNone, t_us, detections, tracker_.tracks());
  r->alarm = r->alarm_status.alarm;
  r->objects = objects_.span();
  r->object_ids = tracker_.object_ids();
  r->tracks = tracker_.tracks();
}

// The state every report ends with. A frame that had no model is calibrating (also the one that
// completed the calibration: nothing was detected in it), never clear.
void Pipeline::finish_report(bool had_model, FrameReport* r) {
  r->background_mode = background_mode_;
  if (!had_model) {
    r->state = r->fault == FaultCode::kNone ? NodeState::kCalibrating : NodeState::kFault;
    r->alarm_status = alarm_.status();
    return;
  }
  r->state = r->fault == FaultCode::kNone ? NodeState::kMonitor : NodeState::kFault;
}

// One frame of a calibration in progress (no model yet). Frames not fully seen restart it.
// Phase 1's sweep (the range gate, from every point of the crop with its guard band); its status
// is calibrate_step's to act on.
Status Pipeline::add_gate_sweep(Span<const Point> with_guard_band, std::uint32_t frame) {
  Status st = Status::ok();
  if (!gate_learner_.started()) st = gate_learner_.begin(settings_.range_gate, settings_.calibration.frames, gate_.window());
  if (st.is_ok()) st = gate_learner_.add_sweep(with_guard_band, frame);
  return st;
}

void Pipeline::calibrate_step(Status gate_sweep, ConstImageView raw, FrameReport* r) {
  if (r->fault != FaultCode::kNone) {  // restarts the phase in progress
    calibrator_.abort();
    if (gate_phase()) gate_learner_.abort();
    else gate_learner_.restart_band();
    return;
  }
  if (gate_phase()) {  // phase 1: the range gate (its sweep added by add_gate_sweep)
    Status st = gate_sweep;
    if (st.is_ok() && gate_learner_.complete()) {
      st = gate_learner_.finish(&gate_);  // (the learner goes on counting returns: step 5)
      if (st.is_ok()) r->range_gate_learned = &gate_learner_.report();
    }
    if (!st.is_ok()) {
      r->fault = FaultCode::kBackground;
      r->fault_reason = st.reason();
      gate_learner_.abort();
    }
    return;
  }
  if (!calibrator_.started()) {
    const Status st = calibrator_.begin(settings_.calibration, settings_.map.width, settings_.map.height,
                                        settings_.detect, settings_.objects);
    if (!st.is_ok()) {
      r->fault = FaultCode::kBackground;
      r->fault_reason = st.reason();
      return;
    }
  }
  Status st = calibrator_.add_sweep(raw, r->sweep, r->frame, &scratch_.gaussian);
  if (st.is_ok() && calibrator_.complete()) {
    st = calibrator_.finish(&background_, &scratch_);
    r->calibration = &calibrator_.report();
    if (st.is_ok() && gate_learner_.counting_band()) {
      st = gate_learner_.finish_unsteady(&gate_);
      gate_learner_.abort();  // (the report stays readable)
    }
    if (st.is_ok()) {
      model_adopted(settings_.calibration.mode, false);  // (ends the calibration)
      r->background_learned = background_.learned;
      return;
    }
  }
  if (!st.is_ok()) {
    r->calibration = &calibrator_.report();
    r->fault = FaultCode::kBackground;
    r->fault_reason = st.reason();
    calibrator_.abort();  // the report stays readable until the next begin()
    gate_.clear();        // and the gate is learned again first
    gate_learner_.abort();
  }
}

// Whether monitoring's scratch (`phase`) may use the phase buffers (pipeline.h): neither the
// range gate's learning nor the band calibration holds them. Never otherwise by construction (no
// cluster or update runs while calibrating); a breach is refused, never two users writing one
// storage.
Status Pipeline::phase_buffers_free(Phase phase) const {
  if (phase != Phase::kGate && (gate_learner_.started() || gate_learner_.counting_band()))
    return Status(StatusCode::kInternal, "phase buffers: the range gate's learning holds them");
  if (phase != Phase::kGate && calibrator_.started())
    return Status(StatusCode::kInternal, "phase buffers: the band calibration holds them");
  return Status::ok();
}

// The guarded update of the reference (see pipeline.h), and the background fields of the report.
// Any fault, detection, track or alarm restarts the quiet time: a stalled car is never absorbed.
void Pipeline::guarded_update(ConstImageView raw, std::uint32_t t_us, FrameReport* r) {
  const bool busy = r->fault != FaultCode::kNone || !objects_.empty() || objects_.dropped() > 0 || r->held_objects > 0 ||
                    !tracker_.tracks().empty() || r->alarm || r->alarm_status.state != AlarmState::kClear;
  const std::uint32_t dt = have_prev_t_ && lidar_time_valid(prev_t_us_) && lidar_time_valid(t_us)
                               ? lidar_elapsed_us(prev_t_us_, t_us) : 0;
  prev_t_us_ = t_us;
  have_prev_t_ = true;
  since_update_us_ += dt;
  quiet_us_ = busy ? 0 : quiet_us_ + dt;
  const UpdateParams& u = settings_.update;
  if (u.enabled && !busy && quiet_us_ >= std::uint64_t{u.quiet_s} * 1000000u &&
      since_update_us_ >= std::uint64_t{u.interval_s} * 1000000u && phase_buffers_free(Phase::kUpdate).is_ok()) {
    const ImageView smoothed{phase_.update_frame, raw.width, raw.height, raw.width};
    if (gaussian11(raw, smoothed, &scratch_.gaussian).is_ok()) {
      background_update(&background_, smoothed, scratch_.dilated, u.step);
      ++updates_;
      last_update_t_us_ = t_us;
      since_update_us_ = 0;
      r->background_updated = true;
    }
  }
  r->background_learned = background_.learned;
  r->background_updates = updates_;
  r->background_last_update_t_us = last_update_t_us_;
}

void fill_alert(const FrameReport& r, Alert* a) {
  // A stamp at or past the hour is no lidar time (a broken or foreign packet): the alert says so
  // (check_alert wants 0 then) rather than carrying one the receiver refuses.
  a->lidar_time_valid = lidar_time_valid(r.t_us);
  a->lidar_t_us = a->lidar_time_valid ? r.t_us : 0;
  a->frame = r.frame;
  a->state = r.state;
  a->alarm = r.alarm;
  a->fault = r.fault;
  a->objects.clear();
  a->objects_truncated = r.objects_dropped > 0;
  // Tracks first (they carry velocity and dwell, and include coasting ones: an object that
  // vanished for a frame is still reported), then objects no track could take.
  for (const Track& t : r.tracks) {
    AlertObject o;
    o.id = t.id;
    o.centroid_mm = t.position_mm;
    o.velocity_mm_s = t.velocity_mm_s;
    o.dwell_ms = static_cast<std::uint32_t>(t.dwell_us / 1000u > UINT32_MAX ? UINT32_MAX : t.dwell_us / 1000u);
    o.unseen_frames = static_cast<std::uint16_t>(t.missed > 0xFFFFu ? 0xFFFFu : t.missed);
    o.in_cr = true;  // tracks only ever come from CR points
    if (t.object >= 0 && static_cast<std::size_t>(t.object) < r.objects.size()) {
      const Object& ob = r.objects[static_cast<std::size_t>(t.object)];
      o.points = ob.points;
      o.bbox_mm = ob.bbox_mm;
    } else {
      o.bbox_mm = {t.position_mm[0], t.position_mm[1], t.position_mm[2],
                   t.position_mm[0], t.position_mm[1], t.position_mm[2]};
    }
    if (!a->objects.push_back(o).is_ok()) a->objects_truncated = true;
  }
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    if (i < r.object_ids.size() && r.object_ids[i] != 0) continue;
    AlertObject o;
    o.points = r.objects[i].points;
    o.bbox_mm = r.objects[i].bbox_mm;
    o.centroid_mm = r.objects[i].centroid_mm;
    o.in_cr = true;
    if (!a->objects.push_back(o).is_ok()) a->objects_truncated = true;
  }
}

}  // namespace lxg
