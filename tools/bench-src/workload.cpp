#include "tools/bench-src/workload.h"

#include <algorithm>
#include <cstring>

#include "lxguard/ingest/capture.h"
#include "lxguard/site/calib_file.h"
#include "lxguard/image/gaussian.h"
#include "lxguard/image/imageops.h"
#include "lxguard/scene/foreground.h"
#include "lxguard/ingest/net.h"
#include "lxguard/scene/range_gate.h"
#include "lxguard/image/raster.h"
#include "lxguard/ingest/sweep.h"

namespace lxg::bench {
namespace {

constexpr StageInfo kStages[kStageCount] = {
    {Stage::kNet, "net", "net: Ethernet/IPv4/UDP", Per::kPacket},
    {Stage::kDecode, "decode", "decode: vlp16+geom+crop+sweep", Per::kPacket},
    {Stage::kIngest, "ingest", "ingest: net+decode", Per::kPacket},
    {Stage::kIngestFull, "ingest_full", "ingest, full circle: net+decode", Per::kPacket},
    {Stage::kRaster, "raster", "raster", Per::kFrame},
    {Stage::kGaussian, "gaussian", "gaussian 11x11 (unfused)", Per::kFrame},
    {Stage::kDiffThreshold, "diff_threshold", "absdiff+threshold (unfused)", Per::kFrame},
    {Stage::kSmoothDiffThreshold, "smooth_diff_threshold", "gaussian+absdiff+threshold (fused)", Per::kFrame},
    {Stage::kDilate, "dilate", "dilate 13", Per::kFrame},
    {Stage::kLabel, "label", "labelling (contours, areas, boxes)", Per::kFrame},
    {Stage::kDetect, "detect", "detect chain (fused, as run)", Per::kFrame},
    {Stage::kObjects, "objects", "objects", Per::kFrame},
    {Stage::kTracker, "tracker", "tracker", Per::kFrame},
    {Stage::kAlarm, "alarm", "alarm", Per::kFrame},
    {Stage::kMessage, "message", "message: encode+HMAC", Per::kFrame},
    {Stage::kPipeline, "pipeline", "pipeline (net..alarm)", Per::kFrame},
    {Stage::kGate, "gate", "learned mode: gate+isolated+clusters", Per::kFrame},
    {Stage::kDefault, "default", "DEFAULT mode: pipeline + message", Per::kFrame},
};

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

bool same_components(const ComponentList& a, const ComponentList& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(Component)) != 0) return false;
  return true;
}

// The config at the default background settings (learned, range gate, filters), with its own
// background.frame: what kDefault runs.
Config default_mode(const Config& c) {
  Config d = c;
  d.background = BackgroundConfig{};
  d.background.frame = c.background.frame;
  return d;
}

}  // namespace

const StageInfo& stage_info(Stage s) { return kStages[static_cast<std::size_t>(s)]; }

bool find_stage(const std::string& key, Stage* out) {
  for (const StageInfo& s : kStages)
    if (key == s.key) {
      *out = s.stage;
      return true;
    }
  return false;
}

// Everything big a stage works in: several MB, so on the heap of the bench process (the device
// keeps the same objects in static storage).
struct Workload::Impl {
  Pipeline pipeline;
  Sweep sweep;
  Point points[kMaxFramePoints];
  Background background;
  std::uint8_t image[kMaxImagePixels];
  GaussianScratch gaussian;
  BitImage bits;
  BitDilateScratch dilate;
  CclScratch ccl;
  DetectScratch detect;
  ComponentList components;
  ObjectList objects;
  Tracker tracker;
  Alarm alarm;
  AlertSender sender;
  Alert alert;
  std::uint8_t message[kMaxMessageBytes];
  std::uint64_t node_time_us = 0;
  // Learned mode's front (kGate): a gate learned from the first monitor frames' CR points.
  OwnedRangeGateLearner learner;
  RangeGate gate;
  OwnedForegroundStage front;
  std::vector<Point> front_work = std::vector<Point>(kMaxFramePoints);  // its foreground points
  // kDefault: the node as it runs at the defaults, after its calibration.
  Pipeline default_pipeline;
  Alert default_alert;
};

Workload::Workload() : impl_(std::make_unique<Impl>()) {}
Workload::~Workload() = default;

const Background& Workload::background() const { return impl_->background; }

bool Workload::load(const std::vector<std::uint8_t>& capture, const Config& config, std::string* error) {
  config_ = config;
  const Status st = pipeline_settings(config, &settings_);
  if (!st) return fail(error, std::string("config: ") + st.reason());
  const Status ds = pipeline_settings(default_mode(config), &default_settings_);
  if (!ds) return fail(error, std::string("config, default mode: ") + ds.reason());
  CaptureReader reader;
  const Status opened = reader.open(ByteSpan(capture.data(), capture.size()));
  if (!opened) return fail(error, std::string("capture: ") + opened.reason());
  ethernet_.clear();
  data_index_.clear();
  payload_offset_.clear();
  payload_size_.clear();
  NetCounters counters;
  CaptureRecord rec;
  while (reader.next(&rec)) {
    UdpDatagram d;
    if (!parse_frame(rec.data, settings_.net, &counters, &d)) continue;
    if (d.kind == PayloadKind::kData) {
      data_index_.push_back(ethernet_.size());
      payload_offset_.push_back(static_cast<std::size_t>(d.payload.data() - rec.data.data()));
      payload_size_.push_back(d.payload.size());
    }
    ethernet_.emplace_back(rec.data.begin(), rec.data.end());
  }
  if (data_index_.empty()) return fail(error, "capture: no lidar data packets from the configured source");
  return true;
}

bool Workload::prepare(std::size_t max_frames, std::string* error) {
  Impl& m = *impl_;
  frames_.clear();
  stats_ = CaptureStats{};
  // Before any cut: the default mode calibrates over more sweeps than the golden frame needs.
  if (!calibrate_default(error)) return false;
  if (!m.pipeline.configure(settings_)) return fail(error, "pipeline: configure failed");
  // Every CR point of each frame (the Pipeline filters a gated frame's in place).
  std::vector<Point> cr_now;
  m.pipeline.set_cr_points_observer([](void* c, Span<const Point> pts, bool frame_start) {
    auto& v = *static_cast<std::vector<Point>*>(c);
    if (frame_start) v.clear();
    v.insert(v.end(), pts.begin(), pts.end());
  }, &cr_now);
  struct Unobserve {  // (the stages time the Pipeline without it)
    Pipeline& p;
    ~Unobserve() { p.set_cr_points_observer(nullptr, nullptr); }
  } unobserve{m.pipeline};
  const std::uint16_t w = settings_.map.width, h = settings_.map.height;
  std::size_t cut = ethernet_.size();
  bool have_background = false;
  for (std::size_t i = 0; i < ethernet_.size(); ++i) {
    const auto& e = ethernet_[i];
    const FrameReport* r = m.pipeline.on_ethernet_frame(ByteSpan(e.data(), e.size()));
    if (!r) continue;
    ++stats_.reports;
    if (!have_background && m.pipeline.has_background()) {
      m.background = m.pipeline.background();
      have_background = true;
    }
    if (r->state != NodeState::kMonitor) continue;
    FrameData f;
    f.t_us = r->t_us;
    f.points = cr_now;
    const ConstImageView raw = m.pipeline.last_raw();
    f.raw.assign(raw.data, raw.data + static_cast<std::size_t>(w) * h);
    for (const Object& o : r->objects) f.objects.push_back(o).ignore();
    f.object_ids.assign(r->object_ids.begin(), r->object_ids.end());
    f.tracks.assign(r->tracks.begin(), r->tracks.end());
    f.detections = static_cast<std::uint32_t>(r->objects.size()) + r->objects_dropped;
    f.report = *r;
    frames_.push_back(std::move(f));
    if (max_frames > 0 && frames_.size() == max_frames) {
      cut = i + 1;
      break;
    }
  }
  if (frames_.empty()) return fail(error, "capture: the pipeline reported no frame in state monitor");
  ethernet_.resize(cut);
  while (!data_index_.empty() && data_index_.back() >= cut) {
    data_index_.pop_back();
    payload_offset_.pop_back();
    payload_size_.pop_back();
  }
  stats_.ethernet_frames = ethernet_.size();
  stats_.data_packets = data_index_.size();
  stats_.monitor_frames = frames_.size();

  // The kernels' intermediates, each checked against the fused chain the pipeline ran.
  background_prepare(&m.background, settings_.detect.threshold).ignore();
  for (FrameData& f : frames_) {
    const ConstImageView raw(f.raw.data(), w, h, w);
    f.smoothed.resize(f.raw.size());
    if (!gaussian11(raw, ImageView{f.smoothed.data(), w, h, w}, &m.gaussian))
      return fail(error, "gaussian11 failed");
    if (!gaussian_absdiff_threshold_bits(raw, m.background.view(), m.background.above,
                                         settings_.detect.threshold, &f.binary, &m.gaussian))
      return fail(error, "gaussian_absdiff_threshold_bits failed");
    if (!dilate_bits(f.binary, &f.dilated, settings_.detect.dilate_iterations, &m.dilate))
      return fail(error, "dilate_bits failed");
    find_external_components(f.dilated, &m.ccl, &f.components).ignore();  // overflow: as the pipeline
    ComponentList fused;
    detect_components(raw, &m.background, settings_.detect, &m.detect, &fused).ignore();
    if (!same_components(fused, f.components))
      return fail(error, "the kernels one by one and detect_components disagree");
    measure_objects(f.components.span(), Span<const Point>(f.points.data(), f.points.size()), settings_.map,
                    settings_.objects, &m.objects)
        .ignore();
    if (m.objects.size() != f.objects.size() ||
        (m.objects.size() > 0 && std::memcmp(m.objects.data(), f.objects.data(), m.objects.size() * sizeof(Object)) != 0))
      return fail(error, "measure_objects disagrees with the pipeline's objects");
    stats_.cr_points += static_cast<double>(f.points.size());
    stats_.components += static_cast<double>(f.components.size());
    stats_.objects += static_cast<double>(f.objects.size());
    for (std::size_t y = 0; y < h; ++y)
      for (std::size_t x = 0; x < bit_words_per_row(w); ++x)
        stats_.binary_pixels += __builtin_popcount(f.binary.words[y][x]);
  }
  const double n = static_cast<double>(frames_.size());
  stats_.cr_points /= n;
  stats_.components /= n;
  stats_.objects /= n;
  stats_.binary_pixels /= n;
  // Reports point into each frame's own copies (frames_ does not move any more).
  for (FrameData& f : frames_) {
    f.report.objects = f.objects.span();
    f.report.object_ids = Span<const std::uint32_t>(f.object_ids.data(), f.object_ids.size());
    f.report.tracks = Span<const Track>(f.tracks.data(), f.tracks.size());
  }
  if (!m.sender.init(ByteSpan(kBenchKey, sizeof kBenchKey), config_.node.id, 1))
    return fail(error, "message: sender init failed");

  // kGate's range gate: learned from the first (up to 5) monitor frames' CR points, as a
  // calibration would from sweeps of the empty scene (the node also learns from a 0.5 m guard
  // band around the CR, which the frames here do not hold: the cost per point is the same).
  {
    const std::size_t k = std::min<std::size_t>(5, frames_.size());
    RangeGateParams gp = settings_.range_gate;
    if (gp.min_sweeps > k) gp.min_sweeps = static_cast<std::uint8_t>(k);
    if (!m.learner.begin(gp, static_cast<std::uint16_t>(k)))
      return fail(error, "range gate: learning refused");
    for (std::size_t i = 0; i < k; ++i)
      m.learner.add_sweep(Span<const Point>(frames_[i].points.data(), frames_[i].points.size()),
                          static_cast<std::uint32_t>(i))
          .ignore();
    if (!m.learner.finish(&m.gate)) return fail(error, "range gate: learning failed");
  }

  // Frame counts of the stages whose figure is also quoted per frame.
  run(Stage::kDecode);
  stats_.decode_frames = m.sweep.events()[SweepEvent::kFrames];
  stats_.pipeline_frames = static_cast<std::size_t>(run(Stage::kPipeline) >> 32);
  stats_.default_frames = static_cast<std::size_t>(run(Stage::kDefault) >> 32);
  return true;
}

// The default-mode Pipeline over the capture until its calibration completes (range gate, then
// the band model), kept as a calibration file so that every kDefault pass starts calibrated, as
// a commissioned node does. Fails, saying why, when the capture never completes one.
bool Workload::calibrate_default(std::string* error) {
  Pipeline& p = impl_->default_pipeline;
  // A capture too short for the default calibration (nebula: 5 rotations) calibrates over the
  // sweeps it has, half for the gate and half for the band model: a model's size, and so the
  // cost of a monitored sweep, does not depend on how many sweeps learned it.
  std::uint32_t sweeps = 0;
  const FrameReport* done = nullptr;
  for (int attempt = 0; attempt < 2 && !done; ++attempt) {
    if (attempt == 1) {
      const std::uint32_t after = sweeps > default_settings_.background_frame ? sweeps - default_settings_.background_frame : 0;
      const std::uint16_t n = static_cast<std::uint16_t>(after / 2);
      if (n < 1 || n >= default_settings_.calibration.frames) break;
      default_settings_.calibration.frames = n;
      if (default_settings_.range_gate.min_sweeps > n) default_settings_.range_gate.min_sweeps = static_cast<std::uint8_t>(n);
      stats_.default_calibration_note = "calibrated over " + std::to_string(2 * n) + " sweeps (the capture's)";
    }
    if (!p.configure(default_settings_)) return fail(error, "default mode: configure failed");
    sweeps = 0;
    for (const auto& e : ethernet_) {
      const FrameReport* r = p.on_ethernet_frame(ByteSpan(e.data(), e.size()));
      if (!r) continue;
      ++sweeps;
      if (r->calibration) {
        done = r;
        break;
      }
    }
  }
  if (!done) return fail(error, "default mode: the capture ends before its calibration completes");
  if (done->calibration->issue != CalibrationIssue::kNone || !p.has_background())
    return fail(error, std::string("default mode: calibration refused: ") + done->fault_reason);
  CalibrationFileInfo info;
  info.geometry = calibration_geometry(default_mode(config_));
  info.mode = BackgroundMode::kLearned;
  info.sweeps = default_settings_.calibration.frames;
  info.tolerance_x_px = default_settings_.calibration.tolerance_x_px;
  info.tolerance_z_px = default_settings_.calibration.tolerance_z_px;
  info.spread_gain_pct = default_settings_.calibration.spread_gain_pct;
  info.threshold = default_settings_.detect.threshold;
  const RangeGate& rg = p.range_gate();
  if (rg.valid()) {
    info.range_min_sweeps = default_settings_.range_gate.min_sweeps;
    info.range_gate_sweeps = default_settings_.calibration.frames;  // (the band model's as many)
  }
  const Background& bg = p.background();
  default_calibration_.assign(calibration_file_bytes(bg.width, bg.height, rg.valid()), 0);
  const auto n = encode_calibration_file(bg, info, MutableByteSpan(default_calibration_.data(), default_calibration_.size()), &rg);
  if (!n.is_ok()) return fail(error, std::string("default mode: calibration file: ") + n.status().reason());
  default_calibration_.resize(*n);
  if (!p.configure(default_settings_) || !p.load_calibration(ByteSpan(default_calibration_.data(), default_calibration_.size())))
    return fail(error, "default mode: the Pipeline refused its own calibration file");
  return true;
}

std::size_t Workload::items(Stage s) const {
  if (stage_info(s).per == Per::kFrame) return frames(s);
  return s == Stage::kNet ? stats_.ethernet_frames : stats_.data_packets;
}

std::size_t Workload::frames(Stage s) const {
  switch (s) {
    case Stage::kNet:
    case Stage::kDecode:
    case Stage::kIngest:
    case Stage::kIngestFull:
      return stats_.decode_frames;
    case Stage::kPipeline:
      return stats_.pipeline_frames;
    case Stage::kDefault:
      return stats_.default_frames;
    default:
      return stats_.monitor_frames;
  }
}

std::uint64_t Workload::run(Stage s) {
  Impl& m = *impl_;
  const PipelineSettings& ps = settings_;
  const std::uint16_t w = ps.map.width, h = ps.map.height;
  const ImageView out{m.image, w, h, w};
  std::uint64_t acc = 0;
  switch (s) {
    case Stage::kNet: {
      NetCounters c;
      for (const auto& e : ethernet_) {
        UdpDatagram d;
        if (parse_frame(ByteSpan(e.data(), e.size()), ps.net, &c, &d)) acc += d.payload.size();
      }
      break;
    }
    case Stage::kDecode:
    case Stage::kIngest:
    case Stage::kIngestFull: {
      const bool with_net = s != Stage::kDecode;
      SweepConfig sc = ps.sweep;
      if (s == Stage::kIngestFull) sc.fov = FovWindow::full();
      m.sweep.configure(sc, Span<Point>(m.points, kMaxFramePoints)).ignore();
      NetCounters c;
      for (std::size_t k = 0; k < data_index_.size(); ++k) {
        const std::size_t i = data_index_[k];
        ByteSpan payload;
        if (with_net) {
          UdpDatagram d;
          if (!parse_frame(ByteSpan(ethernet_[i].data(), ethernet_[i].size()), ps.net, &c, &d)) continue;
          payload = d.payload;
        } else {
          payload = ByteSpan(ethernet_[i].data() + payload_offset_[k], payload_size_[k]);
        }
        const FeedResult r = m.sweep.feed(payload);
        if (r.frame) acc += r.frame->points.size();
      }
      break;
    }
    case Stage::kRaster:
      for (const FrameData& f : frames_) {
        raster_points(Span<const Point>(f.points.data(), f.points.size()), ps.map, ps.point_colour, out).ignore();
        acc += m.image[(h / 2) * w + w / 2];
      }
      break;
    case Stage::kGaussian:
      for (const FrameData& f : frames_) {
        gaussian11(ConstImageView(f.raw.data(), w, h, w), out, &m.gaussian).ignore();
        acc += m.image[(h / 2) * w + w / 2];
      }
      break;
    case Stage::kDiffThreshold:
      for (const FrameData& f : frames_) {
        absdiff_threshold(ConstImageView(f.smoothed.data(), w, h, w), m.background.view(), ps.detect.threshold, out)
            .ignore();
        acc += m.image[(h / 2) * w + w / 2];
      }
      break;
    case Stage::kSmoothDiffThreshold:
      for (const FrameData& f : frames_) {
        gaussian_absdiff_threshold_bits(ConstImageView(f.raw.data(), w, h, w), m.background.view(),
                                        m.background.above, ps.detect.threshold, &m.bits, &m.gaussian)
            .ignore();
        acc += m.bits.words[h / 2][0];
      }
      break;
    case Stage::kDilate:
      for (const FrameData& f : frames_) {
        dilate_bits(f.binary, &m.bits, ps.detect.dilate_iterations, &m.dilate).ignore();
        acc += m.bits.words[h / 2][0];
      }
      break;
    case Stage::kLabel:
      for (const FrameData& f : frames_) {
        find_external_components(f.dilated, &m.ccl, &m.components).ignore();
        acc += m.components.size();
      }
      break;
    case Stage::kDetect:
      for (const FrameData& f : frames_) {
        detect_components(ConstImageView(f.raw.data(), w, h, w), &m.background, ps.detect, &m.detect, &m.components)
            .ignore();
        acc += m.components.size();
      }
      break;
    case Stage::kObjects:
      for (const FrameData& f : frames_) {
        measure_objects(f.components.span(), Span<const Point>(f.points.data(), f.points.size()), ps.map, ps.objects,
                        &m.objects)
            .ignore();
        acc += m.objects.size();
      }
      break;
    case Stage::kGate: {
      // The Pipeline's front end behind the gate (foreground.h): the filter, the isolated
      // filter, the clusters and the evidence partition.
      const ForegroundParams fp = foreground_params(ps);
      for (const FrameData& f : frames_) {
        const Foreground& fg = m.front.run(Span<const Point>(f.points.data(), f.points.size()),
                                           Span<Point>(m.front_work.data(), m.front_work.size()), &m.gate, fp, ps.map);
        acc += fg.points.size() + (fg.clusters ? fg.clusters->size() : 0) + fg.evidence.size();
      }
      break;
    }
    case Stage::kTracker:
      m.tracker.configure(ps.tracker).ignore();
      m.tracker.reset();
      for (const FrameData& f : frames_) {
        m.tracker.update(f.objects.span(), f.t_us, true).ignore();
        acc += m.tracker.tracks().size();
      }
      break;
    case Stage::kAlarm:
      m.alarm.configure(ps.alarm).ignore();
      m.alarm.reset();
      for (const FrameData& f : frames_) {
        const AlarmStatus& a = m.alarm.update(true, f.t_us, f.detections,
                                              Span<const Track>(f.tracks.data(), f.tracks.size()));
        acc += a.alarm;
      }
      break;
    case Stage::kMessage:
      for (const FrameData& f : frames_) {
        fill_alert(f.report, &m.alert);
        m.node_time_us += 100000;
        const auto n = m.sender.send(m.alert, m.node_time_us, MutableByteSpan(m.message, sizeof m.message));
        if (n.is_ok()) acc += *n + m.message[*n - 1];
      }
      break;
    case Stage::kPipeline: {
      // Background given, as a calibrated node runs: every frame goes through the whole chain.
      m.pipeline.configure(ps).ignore();
      m.pipeline.set_background_smoothed(m.background.view()).ignore();
      std::uint64_t reports = 0;
      for (const auto& e : ethernet_) {
        const FrameReport* r = m.pipeline.on_ethernet_frame(ByteSpan(e.data(), e.size()));
        if (r) {
          ++reports;
          acc += r->objects.size();
        }
      }
      acc = (reports << 32) | (acc & 0xFFFFFFFFu);
      break;
    }
    case Stage::kDefault: {
      // Calibration given: every monitored sweep goes through ingest, the range gate, the
      // isolated filter, the image chain, objects, tracker, alarm, and its alert is sent.
      // restart_stream(): a new stream on the calibrated node (model kept, tracks and alarm
      // forgotten), so that loading the model (its CRC, the gate's tables) is setup, not sweep.
      Pipeline& p = m.default_pipeline;
      p.restart_stream();
      std::uint64_t reports = 0;
      for (const auto& e : ethernet_) {
        const FrameReport* r = p.on_ethernet_frame(ByteSpan(e.data(), e.size()));
        if (!r || r->state != NodeState::kMonitor) continue;
        ++reports;
        fill_alert(*r, &m.default_alert);
        m.node_time_us += 100000;
        const auto n = m.sender.send(m.default_alert, m.node_time_us, MutableByteSpan(m.message, sizeof m.message));
        if (n.is_ok()) acc += *n + m.message[*n - 1];
      }
      acc = (reports << 32) | (acc & 0xFFFFFFFFu);
      break;
    }
    case Stage::kCount:
      break;
  }
  return acc;
}

}  // namespace lxg::bench
