// The detection pipeline of one node: UDP payloads in, one report per field-of-view frame out.
//
//   net -> sweep (vlp16 decode, geom pose + CR crop, FoV frames) -> raster -> detect (gaussian,
//   absdiff vs the smoothed background, threshold, dilate, ccl) -> objects -> tracker -> alarm
//
// The Pipeline owns every buffer it needs, sized by the build's capacities (limits.h: about
// 0.8 MB at the firmware's, 13 MB at the host's; `make bench` lists every buffer): make it a
// static object. One frame buffer: the sweep collects into it, the CR crop and the front end
// filter it in place (last_points()). A frame that fills it is packed to what is read after the
// crop (the frame area, limits.h): behind a range gate its foreground (gated in place, in
// order), without one its x, y and z (XyzPoints in the same bytes: last_xyz_points()); the gate's
// calibration reads every point and packs nothing. Nothing allocates, nothing throws, nothing touches
// hardware; the node's state machine (app) and the host tools drive it.
//
// Background: either given (set_background_* or load_calibration: from a calibration file) or
// calibrated from the input itself (calibrate.h), from frame `background_frame` on: in golden
// mode that one frame, as the paper does; in learned mode `calibration.frames` fully seen
// sweeps, self-checked. Frames until the model is set are reported in state kCalibrating and
// never as clear; a refused calibration is reported as a kBackground fault on the frame that
// ended it (FrameReport::calibration says why and which sweep) and starts again with the next
// frame. start_calibration() is the node's CALIBRATE command: drop the model, learn a new one.
// A frame that is not fully seen during calibration restarts the collection (sweeps of one
// calibration are consecutive).
//
// Guarded update (settings.update, calibrate.h): once the model is set, while every frame is
// fully seen, nothing is detected or tracked and the alarm is clear, for update.quiet_s
// seconds, the reference moves towards the current smoothed frame by at most update.step per
// pixel, once per update.interval_s, outside the frame's dilated detection mask. Any frame with
// a detection, a track, an alarm or a fault restarts the quiet time, so a stalled car is never
// absorbed: it keeps the alarm up and the update off for as long as it stands there. Updates
// are counted and timed in every FrameReport (background).
//
// Range gate (range_gate.h; learned mode with settings.range_gate.enabled): calibration has two
// phases. The first calibration.frames fully seen sweeps learn the per-ray range gate from their
// CR points; the next calibration.frames sweeps, gated, learn the XZ band model with all its
// self-checks (so its margin is measured on gated sweeps). From then on only the points the gate
// calls foreground are rasterised and measured; FrameReport::gated_points counts the others.
// The gate learns from the returns of the CR grown by kRangeGateGuardMm (the sweep crops to that
// box then, settings.sweep.crop; the Pipeline keeps the CR's own points, settings.cr, for
// everything else and reports only those), so that surfaces on the CR's boundary are static.
// Frames until both phases are done are kCalibrating. A frame not fully seen restarts the phase
// in progress; a refused band calibration restarts both (the scene was not what the gate saw).
// The guarded update works on the gated frames and never touches the gate: a stalled car must
// never become static in range. A calibration file carries the gate with the model; a golden
// background (given, or mode golden) has no gate and is the paper's chain bit for bit.
//
// A frame is "fully seen" when it covers at least calibration.min_coverage_pct of the window, no point was
// dropped for lack of room, and labelling did not overflow; otherwise it is reported in state
// kFault with the reason, its detections still raise the alarm, and it never counts towards
// clearing one (alarm.h).
#pragma once

#include <cstdint>

#include "lxguard/track/alarm.h"
#include "lxguard/site/calib_file.h"
#include "lxguard/site/calibrate.h"
#include "lxguard/site/config.h"
#include "lxguard/image/detect.h"
#include "lxguard/link/message.h"
#include "lxguard/ingest/net.h"
#include "lxguard/scene/objects.h"
#include "lxguard/scene/foreground.h"
#include "lxguard/scene/airborne.h"
#include "lxguard/scene/persistence.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/image/raster.h"
#include "lxguard/image/raster_map.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/ingest/sweep.h"
#include "lxguard/track/tracker.h"

namespace lxg {

struct PipelineSettings {
  NetConfig net;
  SweepConfig sweep;  // its crop: the CR, or the CR grown by kRangeGateGuardMm (range gate on)
  CropBox cr;         // the CR itself: what the Pipeline keeps of the sweep's points
  RasterMap map;
  std::uint8_t point_colour = 34;
  DetectParams detect;
  ObjectParams objects;                 // with the small-object rule's settings
  TrackerParams tracker;
  AlarmParams alarm;
  std::uint32_t background_frame = 5;   // used when no background was given
  CalibrationParams calibration;        // its min_coverage_pct is also the frames' "fully seen"
  UpdateParams update;
  RangeGateParams range_gate;           // learned mode only
  IsolatedParams isolated;              // with the range gate only
  SegmentParams segments;               // with the range gate only: the objects (segments.h)
  PersistenceParams persistence;        // with the range gate only (persistence.h)
  AirborneParams airborne;              // with the range gate only (airborne.h)
  CalibrationGeometry geometry;         // what a calibration file must have been made for
  // The frame buffer's capacity in points, 1..kMaxFramePoints (0: kMaxFramePoints); less only for
  // tests that make frames fill it (the frame area's packing, its overload faults).
  std::uint32_t frame_points = 0;
};

// The front end's settings (foreground.h) from the pipeline's.
inline ForegroundParams foreground_params(const PipelineSettings& s) {
  ForegroundParams p;
  p.isolated = s.isolated;
  p.objects = s.objects;
  p.segments = s.segments;
  return p;
}

// The CR's sides the persistence rule's entering exception measures from.
inline PlanBox persistence_cr(const PipelineSettings& s) {
  return PlanBox{s.cr.x_min_mm, s.cr.x_max_mm, s.cr.y_min_mm, s.cr.y_max_mm};
}

// Where the airborne rule looks (airborne.h): the CR's floor and sides, the entering distance.
inline AirborneScene airborne_scene(const PipelineSettings& s) {
  return AirborneScene{s.cr.z_min_mm, persistence_cr(s), s.persistence.edge_mm};
}

// Maps a validated Config onto the pipeline's settings (pose matrix, FoV window, CR box, ...).
Status pipeline_settings(const Config& config, PipelineSettings* out);

struct FrameReport {
  std::uint32_t frame = 0;  // FoV frames since configure(), from 0 (the labels' numbering)
  std::uint32_t t_us = 0;   // lidar time of the frame's first packet
  NodeState state = NodeState::kCalibrating;
  FaultCode fault = FaultCode::kNone;
  const char* fault_reason = "";  // one line when fault != kNone
  bool alarm = false;
  AlarmStatus alarm_status;
  FrameStats sweep;
  std::uint32_t components = 0;           // external components found (before the area limit)
  std::uint32_t objects_dropped = 0;      // kept components beyond kMaxObjects
  std::uint32_t held_objects = 0;         // weak objects not (yet) persistent: not in objects (persistence.h)
  std::uint32_t airborne_objects = 0;     // small objects floating over free space: not in objects (airborne.h)
  Span<const Object> objects;             // kept objects, in ccl order
  Span<const std::uint32_t> object_ids;   // track id per object (0: untracked)
  Span<const Track> tracks;               // every live track, coasting ones included
  // The background model in use and its guarded updates.
  BackgroundMode background_mode = BackgroundMode::kGolden;
  bool background_learned = false;        // the model has a learned tolerance
  std::uint32_t background_updates = 0;   // guarded updates since the model was set
  std::uint32_t background_last_update_t_us = 0;  // lidar time of the last one (0: none)
  bool background_updated = false;        // this frame updated the reference
  // Set on the frame that completed (issue kNone) or refused a calibration, else null.
  const CalibrationReport* calibration = nullptr;
  // The range gate: whether one filtered this frame, and how many CR points it took out (behind
  // the static surface of their ray); set on the frame that completed learning it, else null.
  bool range_gate = false;
  std::uint32_t gated_points = 0;
  std::uint32_t isolated_points = 0;  // foreground returns no other backed up (isolated.h)
  const RangeGateReport* range_gate_learned = nullptr;
};

class Pipeline {
 public:
  Pipeline() = default;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Validates and applies settings; forgets the stream, the background, tracks and alarm, and
  // track IDs start again from 1 (as a fresh Pipeline's: the firmware's self-test leaves none).
  // start_calibration() keeps the IDs counting.
  Status configure(const PipelineSettings& settings);

  // A golden background given from outside: a raw raster (smoothed here) or an image already
  // smoothed; must be map.width x map.height.
  Status set_background_raw(ConstImageView raw);
  Status set_background_smoothed(ConstImageView smoothed);
  // A calibration file (calib_file.h), refused unless made for settings().geometry.
  Status load_calibration(ByteSpan file, CalibrationFileInfo* info = nullptr);
  bool has_background() const { return background_.valid(); }
  // CALIBRATE: drops the model (and the range gate) and calibrates again from the next frame
  // (settings' mode).
  void start_calibration();
  // A new stream (the node powered the lidar off and on again): forgets the frame being
  // collected, the tracks, the alarm and the guarded update's quiet time; keeps the model and
  // the frame count. Without a model, a calibration in progress starts again, from this frame
  // on at the earliest (never before the configured background_frame).
  void restart_stream();

  // One Ethernet frame from the lidar's port (firmware). Returns a report when the frame
  // completed a FoV frame, else nullptr (also for dropped input: see net_counters()).
  const FrameReport* on_ethernet_frame(ByteSpan frame);
  // One UDP payload already received by the OS (host live input, pcap replay).
  const FrameReport* on_datagram(PayloadKind kind, ByteSpan payload);
  // One UDP payload received by the OS, filtered here by source address and destination port
  // like a frame from the wire (counted in net_counters()).
  const FrameReport* on_received_datagram(std::uint32_t source_ip, std::uint16_t destination_port,
                                          ByteSpan payload);
  // End of input: the frame being collected, if any (reported as a fault when incomplete).
  const FrameReport* flush();
  // One frame assembled elsewhere (its CR points and stats), processed exactly as the frames
  // the sweep completes: for tools and tests that make their own frames. The points must stay
  // valid until the next call (last_points() refers to them). When the sweep's crop has a guard
  // band (range gate on) the CR's points are copied into the sweep's frame buffer: do not mix
  // on_frame() with packet input in one configuration.
  const FrameReport* on_frame(const Frame& frame);

  const NetCounters& net_counters() const { return net_counters_; }
  const Sweep& sweep() const { return sweep_; }
  const PipelineSettings& settings() const { return settings_; }
  // The last processed frame's images (for render and calibration tools).
  ConstImageView last_raw() const;
  const Background& background() const { return background_; }
  const Calibrator& calibrator() const { return calibrator_; }
  const DetectScratch& detect_scratch() const { return scratch_; }
  // The last frame's points as the frame buffer holds them: every CR point, unless a range gate
  // filtered the frame (FrameReport::range_gate), which it does in place: then the foreground
  // points (== foreground_points(), partly reordered). To see every CR point of a gated frame,
  // set an observer. A frame without a gate that filled the buffer was packed to x, y, z: then
  // last_points() is empty and last_xyz_points() holds every CR point (else it is empty).
  Span<const Point> last_points() const { return last_points_; }
  Span<const XyzPoint> last_xyz_points() const { return last_xyz_; }
  Span<const Point> foreground_points() const { return front_.result().points; }  // rasterised
  const RangeGate& range_gate() const { return gate_; }
  const RangeGateLearner& range_gate_learner() const { return gate_learner_; }
  // Called with every frame's CR points after the crop, before the front end filters them in
  // place (for tools that show or collect them; null: none). Kept across configure(). A frame
  // that filled the frame buffer comes in several calls, its points in order, while it is
  // collected (before each packing) and when it is processed; `frame_start` is true on a
  // frame's first call.
  using PointsObserver = void (*)(void* context, Span<const Point> cr_points, bool frame_start);
  void set_cr_points_observer(PointsObserver observer, void* context) {
    cr_observer_ = observer;
    cr_observer_context_ = context;
  }

 private:
  // Pipeline::process in its steps, in order (each documented where it is defined).
  // from_sweep: the frame is the sweep's (else on_frame's, cropped as the configured sweep would).
  const FrameReport* process(const Frame& frame, bool from_sweep);
  Span<const Point> crop_to_cr(const Frame& frame, bool from_sweep, FrameReport* r);
  void fit_sweep_crop();
  // The frame area's packing (pipeline.cpp): the form a frame is packed to when it fills the
  // buffer, the sweep's room maker, and the packing of one run of points.
  enum class FrameForm : std::uint8_t { kPoints, kForeground, kXyz };
  FrameForm packing_form() const { return gate_.valid() ? FrameForm::kForeground : FrameForm::kXyz; }
  bool feeds_learner(std::uint32_t frame) const;
  static std::size_t make_room(void* pipeline, std::size_t count);
  std::size_t pack(std::size_t count);
  Point* frame_points() { return reinterpret_cast<Point*>(frame_area_); }
  XyzPoint* frame_xyz() { return reinterpret_cast<XyzPoint*>(frame_area_); }
  std::size_t frame_capacity() const { return settings_.frame_points == 0 ? kMaxFramePoints : settings_.frame_points; }
  Span<const Point> finish_packing(const Frame& frame, bool stale, FrameReport* r);
  void run_front_end(Span<const Point> cr_points, FrameReport* r);
  void classify_faults(const FrameStats& stats, FrameReport* r) const;
  template <typename P>
  ImageView rasterise(Span<const P> points);
  Status add_gate_sweep(Span<const Point> with_guard_band, std::uint32_t frame);
  void calibrate_step(Status gate_sweep, ConstImageView raw, FrameReport* r);
  void detect_objects(ConstImageView raw, FrameReport* r);
  void drop_airborne_objects(FrameReport* r);
  void hold_weak_objects(FrameReport* r);
  void split_into_segments(FrameReport* r);
  void track_and_alarm(std::uint32_t t_us, FrameReport* r);
  void guarded_update(ConstImageView raw, std::uint32_t t_us, FrameReport* r);
  void finish_report(bool had_model, FrameReport* r);

  bool gate_wanted() const {
    return settings_.range_gate.enabled && settings_.calibration.mode == BackgroundMode::kLearned;
  }
  bool gate_phase() const { return gate_wanted() && !gate_.valid(); }  // calibration's phase 1
  // Model changes, in one place: forget_model drops the model (and the range gate, tracks and
  // alarm) and calibrates again from frame `calibrate_from`; model_adopted starts the state that
  // belongs to a new model (no calibration in progress, no updates, quiet time from zero).
  void forget_model(std::uint32_t calibrate_from);
  void model_adopted(BackgroundMode mode, bool given);

  PipelineSettings settings_;
  bool configured_ = false;
  NetCounters net_counters_;
  Sweep sweep_;
  // The one frame buffer: the sweep's frame (while calibrating with the range gate: the crop with
  // its guard band, filtered in place to the CR's points by crop_to_cr; with a model the sweep
  // crops to the CR itself: fit_sweep_crop). Its bytes hold kMaxFramePoints Points, or, once a
  // frame without a gate filled them, its first XyzPoints (the packed part) followed by the
  // sweep's Points still to pack (limits.h). One frame's packing state: its form (kPoints:
  // nothing packed), the packed points (Points behind a gate, XyzPoints without), the CR points
  // and gated points counted in packing, whether the observer saw the frame, whether the range
  // gate's learner was given its points as they came (a calibration sweep: open_sweep()) and
  // how opening it went.
  alignas(Point) unsigned char frame_area_[kMaxFramePoints * sizeof(Point)];
  struct Packing {
    FrameForm form = FrameForm::kPoints;
    std::size_t packed = 0;
    std::uint32_t cr_points = 0;
    std::uint32_t gated = 0;
    bool observed = false;
    bool fed_learner = false;
    Status learner{};
  };
  Packing packing_;
  Span<const Point> last_points_;
  Span<const XyzPoint> last_xyz_;
  PointsObserver cr_observer_ = nullptr;
  void* cr_observer_context_ = nullptr;
  // The range gate's learning holds its buffers from the first gate sweep until the band model
  // is learned (range_gate.h: its step 5 counts returns over the band sweeps too, while
  // gate_learner_.started() or counting_band()), the band calibration its own from its first
  // sweep until it ends (calibrator_.started()); the front end's scratch (the clusters', one
  // front-end call, and the segmenter's, from the front end to split_into_segments) and the
  // guarded update's frame (one call, after those) are used in monitoring only, when neither
  // holds anything (a calibrating frame's front end finds no clusters and no segments: nothing
  // detects then). So they
  // share one storage (the largest of them, not their sum); each monitoring use checks that no
  // calibration holds it (phase_buffers_free). The band calibration runs alongside the learner's
  // step 5, which uses only the learner's first kRangeGateBandPhaseBytes: its sweeps lie behind
  // those, over the gate sweeps' own (nearest[1..]), which the learner is done with by then (its
  // envelopes are built in background_'s planes, which hold no model while it calibrates:
  // calibrate.h). At the firmware's capacities the two calibration phases are the same size
  // (224,000 B); the front end's scratch, 244,752 B (clusters 147,456, segmenter 97,296 with its
  // segment lists), sets the storage's size.
  struct CalibrationBuffers {
    std::uint8_t gate_band_phase[kRangeGateBandPhaseBytes];  // the learner's step 5 (gate.table...)
    CalibratorBuffers band;
  };
  union PhaseBuffers {
    RangeGateLearnerBuffers gate;
    CalibrationBuffers calibration;
    ForegroundScratch front;  // the clusters' and the segmenter's
    std::uint8_t update_frame[kMaxImagePixels];  // the smoothed frame an update moves towards
  };
  enum class Phase : std::uint8_t { kGate, kFrontEnd, kUpdate };
  Status phase_buffers_free(Phase phase) const;
  PhaseBuffers phase_{};
  ForegroundStage front_{phase_.front};
  RangeGate gate_;
  RangeGateLearner gate_learner_{phase_.gate};
  std::uint8_t raw_[kMaxImagePixels]{};
  Background background_;
  bool background_given_ = false;
  BackgroundMode background_mode_ = BackgroundMode::kGolden;
  std::uint32_t calibrate_from_ = 0;  // first frame calibration may use
  Calibrator calibrator_{phase_.calibration.band};
  // Guarded update state (lidar-time sums, so hours wrap correctly: lidar_time.h).
  std::uint64_t quiet_us_ = 0;
  std::uint64_t since_update_us_ = 0;
  std::uint32_t prev_t_us_ = 0;
  bool have_prev_t_ = false;
  std::uint32_t updates_ = 0;
  std::uint32_t last_update_t_us_ = 0;
  DetectScratch scratch_;
  ComponentList components_;
  ObjectList objects_;
  ObjectList chain_objects_;  // the XZ chain's, when segments make objects_ (segments.h)
  Persistence persistence_;   // behind a gate: weak objects wait until they persist
  Tracker tracker_;
  Alarm alarm_;
  std::uint32_t frames_ = 0;
  FrameReport report_;
};

// The alert of one frame (message.h): state, alarm, fault, and every live track (coasting
// ones too) followed by detected objects no track took. Node id, sequence and node time are
// the sender's (AlertSender::send).
void fill_alert(const FrameReport& report, Alert* out);

}  // namespace lxg
