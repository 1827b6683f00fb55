#include "tools/view/player.h"

#include <chrono>
#include <cstdio>
#include <thread>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "lxguard/ingest/sweep.h"
#include "lxguard/link/message.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/report_json.h"
#include "tools/lib/run_setup.h"
#include "tools/lib/udp_source.h"

namespace lxg::view {
namespace {

using Clock = std::chrono::steady_clock;

// Stage images at the image's own size (PNG encoding is most of their cost, once per frame and
// image): the page scales them up without smoothing.
constexpr int kStageScale = 1;

std::string quote(const std::string& text) { return nlohmann::json(text).dump(); }

// A point's identity within one sweep (the gate reorders the frame buffer in place): its firing
// (azimuth and laser), which return, and its range; points carry no time of their own.
std::uint64_t point_key(const Point& p) {
  return (std::uint64_t{p.distance_mm} << 32) | (std::uint64_t{p.azimuth_cdeg} << 16) | (std::uint64_t{p.laser} << 8) |
         static_cast<std::uint64_t>(p.return_kind);
}

void add_point(std::vector<float>* out, const Point& p, PointClass c) {
  out->push_back(static_cast<float>(p.x_mm) * 1e-3f);
  out->push_back(static_cast<float>(p.y_mm) * 1e-3f);
  out->push_back(static_cast<float>(p.z_mm) * 1e-3f);
  out->push_back(static_cast<float>(c));
}

}  // namespace

// What only the player thread touches.
struct Player::Impl {
  std::unique_ptr<tools::CaptureFile> file;
  std::unique_ptr<tools::UdpSource> udp;
  std::optional<tools::RunSetup> setup;
  // A second sweep over the same packets, cropped to nothing, for the scene around the CR (the
  // Pipeline keeps only the CR's points).
  Sweep context;
  std::vector<Point> context_buffer = std::vector<Point>(kMaxFramePoints);
  std::vector<Point> context_points;  // the last completed context frame
  std::vector<Point> cr_now;          // the last frame's CR points (the Pipeline's observer)
  std::int64_t last_frame = -1;
  bool flushed = false;
  // Pacing of a capture: wall time of anchor_ns in capture time.
  bool reanchor = true;
  Clock::time_point anchor_wall;
  std::uint64_t anchor_ns = 0, ts_ns = 0;
  std::uint64_t last_data = 0;  // live: steady ns of the last lidar datagram
  bool silent = false;
};

bool Player::open(const ViewSource& source, const Config& config, const std::string& config_name,
                  const std::string& background_path, std::string* error) {
  source_ = source;
  config_ = config;
  config_name_ = config_name;
  background_path_ = background_path;
  impl_ = std::make_shared<Impl>();
  if (!configure_pipeline(error) || !reopen(error)) return false;
  if (!source_.pcap.empty()) {
    // The timeline's length: the capture's frames, counted by a sweep alone (fast).
    tools::CaptureFile scan;
    if (!scan.open(source_.pcap, error, source_.raw ? kVlp16PacketBytes : 0)) return false;
    const PipelineSettings& s = impl_->setup->pipeline().settings();
    Sweep& sw = impl_->context;
    std::int64_t frames = 0;
    UdpDatagram d;
    while (scan.next_datagram(s.net, &d))
      if (d.kind == PayloadKind::kData && sw.feed(d.payload).frame) ++frames;
    if (sw.flush()) ++frames;
    total_frames_ = frames;
    if (!sw.model_status().is_ok()) set_error(source_.pcap + ": " + sw.model_status().reason());
    else if (!scan.end_error().empty()) set_error(scan.end_error());
    else if (!scan.wrong_source_error().empty()) set_error(scan.wrong_source_error());
    else if (frames == 0) set_error(source_.pcap + ": no lidar frame in the capture (lidar.source_ip, lidar.data_port?)");
    sw.reset();
  }
  return true;
}

bool Player::configure_pipeline(std::string* error) {
  Impl& m = *impl_;
  m.setup.reset();
  auto setup = tools::RunSetup::create_from(config_, config_name_, background_path_, error);
  if (!setup && !background_path_.empty()) {
    // A background made for another CR or pose no longer fits an edited config: say so and
    // calibrate from the input instead, as run does without --background.
    const std::string why = *error;
    setup = tools::RunSetup::create_from(config_, config_name_, "", error);
    if (setup) calibration_note_ = why + ": calibrating from the input instead";
  }
  if (!setup) return false;
  m.setup = std::move(setup);
  Pipeline& p = m.setup->pipeline();
  p.set_cr_points_observer([](void* c, Span<const Point> pts, bool frame_start) {
    auto& v = *static_cast<std::vector<Point>*>(c);
    if (frame_start) v.clear();
    v.insert(v.end(), pts.begin(), pts.end());
  }, &m.cr_now);
  SweepConfig sc = p.settings().sweep;
  sc.crop = CropBox::everything();
  const Status st = m.context.configure(sc, Span<Point>(m.context_buffer.data(), m.context_buffer.size()));
  if (!st.is_ok()) {
    *error = config_name_ + ": " + st.reason();
    return false;
  }
  m.last_frame = -1;
  m.flushed = false;
  m.reanchor = true;
  return true;
}

bool Player::reopen(std::string* error) {
  Impl& m = *impl_;
  if (!source_.pcap.empty()) {
    m.file = std::make_unique<tools::CaptureFile>();
    return m.file->open(source_.pcap, error, source_.raw ? kVlp16PacketBytes : 0);
  }
  if (!m.udp) {
    m.udp = std::make_unique<tools::UdpSource>();
    if (!m.udp->open(static_cast<std::uint16_t>(source_.udp_port), error, source_.bind)) return false;
    m.last_data = static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
  }
  return true;
}

void Player::set_error(const std::string& e) {
  if (e == error_) return;
  error_ = e;
  if (!e.empty()) std::fprintf(stderr, "lxguard view: %s\n", e.c_str());
  ++snap_.seq;  // the page hears of it at once, also when no frame comes (a silent lidar)
  cv_.notify_all();
}

// Reads input until the Pipeline reports a frame; publishes it when asked. False at the end of
// a capture (or, live, when nothing came within the wait).
bool Player::next_report(bool publish_it, bool pace) {
  Impl& m = *impl_;
  Pipeline& p = m.setup->pipeline();
  const FrameReport* r = nullptr;
  if (m.file) {
    UdpDatagram d;
    while (!r && !m.flushed) {
      if (!m.file->next_datagram(p.settings().net, &d, &m.ts_ns)) {
        m.flushed = true;
        r = p.flush();
        if (const Frame* f = m.context.flush()) m.context_points.assign(f->points.begin(), f->points.end());
        std::lock_guard<std::mutex> lock(mu_);
        if (!m.file->end_error().empty()) set_error(m.file->end_error());
        break;
      }
      r = p.on_datagram(d.kind, d.payload);
      if (d.kind == PayloadKind::kData)
        if (const Frame* f = m.context.feed(d.payload).frame) m.context_points.assign(f->points.begin(), f->points.end());
    }
    if (pace && r) {
      double speed;
      {
        std::lock_guard<std::mutex> lock(mu_);
        speed = speed_;
      }
      if (m.reanchor) {
        m.anchor_wall = Clock::now();
        m.anchor_ns = m.ts_ns;
        m.reanchor = false;
      }
      const auto due = m.anchor_wall + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                           static_cast<double>(m.ts_ns - m.anchor_ns) / speed));
      if (due > Clock::now()) std::this_thread::sleep_until(due);
    }
  } else {
    tools::ReceivedDatagram d;
    std::string error;
    const int got = m.udp->receive(&d, 100, &error);
    const auto now_ns = static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
    if (got < 0) {
      std::lock_guard<std::mutex> lock(mu_);
      set_error(error);
      return false;
    }
    if (got == 1 && !d.oversized) {
      const std::size_t before = p.net_counters().dropped.total();
      r = p.on_received_datagram(d.source_ip, static_cast<std::uint16_t>(source_.udp_port), d.payload);
      if (p.net_counters().dropped.total() == before) {
        m.last_data = now_ns;
        if (m.silent) {
          std::lock_guard<std::mutex> lock(mu_);
          set_error("");
        }
        m.silent = false;
        if (const Frame* f = m.context.feed(d.payload).frame) m.context_points.assign(f->points.begin(), f->points.end());
      }
    }
    if (!m.silent && now_ns - m.last_data > static_cast<std::uint64_t>(source_.silence_ms) * 1000000u) {
      m.silent = true;  // a silent lidar is a fault, never "clear"
      std::lock_guard<std::mutex> lock(mu_);
      set_error("lidar_silent: no lidar data on UDP port " + std::to_string(source_.udp_port) + " for " +
                std::to_string(source_.silence_ms) + " ms");
    }
  }
  if (!p.sweep().model_status().is_ok()) {
    std::lock_guard<std::mutex> lock(mu_);
    set_error((source_.pcap.empty() ? std::string("udp") : source_.pcap) + ": " + p.sweep().model_status().reason());
  }
  if (!r) return false;
  m.last_frame = r->frame;
  for (const std::int64_t after : calibrations_)
    if (after == r->frame) p.start_calibration();
  if (publish_it) {
    Snapshot s;
    s.frame = r->frame;
    s.report_json = tools::frame_report_json(*r);
    const CropBox& cr = p.settings().cr;
    for (const Point& q : m.context_points)
      if (!cr.contains(q.x_mm, q.y_mm, q.z_mm)) add_point(&s.points, q, PointClass::kOutside);
    std::unordered_set<std::uint64_t> foreground;
    if (r->range_gate)
      for (const Point& q : p.foreground_points()) foreground.insert(point_key(q));
    const bool model = p.has_background();
    for (const Point& q : m.cr_now) {
      bool fg = false;
      if (model && r->range_gate) {
        fg = foreground.count(point_key(q)) != 0;
      } else if (model) {
        Pixel px{};
        fg = map_point(p.settings().map, q.x_mm, q.z_mm, &px) && p.detect_scratch().dilated.get(px.col, px.row);
      }
      add_point(&s.points, q, fg ? PointClass::kForeground : PointClass::kStatic);
    }
    s.cr_points = static_cast<std::uint32_t>(m.cr_now.size());
    if (model && r->state != NodeState::kCalibrating) {
      auto stages = std::make_shared<tools::StageSet>();
      tools::StageOptions o;
      o.scale = kStageScale;
      std::string error;
      if (tools::compute_stage_images(p, *r, Span<const Point>(m.cr_now.data(), m.cr_now.size()), o, stages.get(),
                                      &error))
        s.stages = std::move(stages);
    }
    std::lock_guard<std::mutex> lock(mu_);
    s.seq = snap_.seq + 1;
    snap_ = std::move(s);
    cv_.notify_all();
  }
  return true;
}

void Player::publish() {
  std::lock_guard<std::mutex> lock(mu_);
  ++snap_.seq;
  cv_.notify_all();
}

// Frame `frame` of the capture under the config in use, processed from the start (-1: before
// the first frame).
void Player::replay_to(std::int64_t frame) {
  Impl& m = *impl_;
  std::string error;
  if (!configure_pipeline(&error) || !reopen(&error)) {
    std::lock_guard<std::mutex> lock(mu_);
    set_error(error);
    return;
  }
  // A calibration asked for after the frame shown stays: the next frame calibrates, as before.
  std::erase_if(calibrations_, [&](std::int64_t after) { return after > frame; });
  {
    std::lock_guard<std::mutex> lock(mu_);
    ended_ = false;
    if (frame < 0) {
      Snapshot empty;
      empty.seq = snap_.seq + 1;
      snap_ = std::move(empty);
      cv_.notify_all();
      return;
    }
  }
  while (m.last_frame + 1 < frame && next_report(false, false)) {
  }
  if (!next_report(true, false)) {
    std::lock_guard<std::mutex> lock(mu_);
    ended_ = true;
    playing_ = false;
  }
}

void Player::run() {
  Impl& m = *impl_;
  const bool live = source_.pcap.empty();
  for (;;) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, std::chrono::milliseconds(live ? 0 : 200), [&] {
      return stop_ || config_pending_ || calibrate_sweeps_ || seek_to_ >= 0 || steps_ > 0 || (playing_ && !ended_);
    });
    if (stop_) return;
    if (config_pending_) {
      config_ = pending_config_;
      config_pending_ = false;
      calibration_note_.clear();
      const std::int64_t at = live ? -1 : snap_.frame;
      lock.unlock();
      if (live) {
        std::string error;
        const bool ok = configure_pipeline(&error);
        std::lock_guard<std::mutex> relock(mu_);
        set_error(ok ? "" : error);
      } else {
        replay_to(at);
      }
      publish();
      continue;
    }
    if (calibrate_sweeps_) {
      calibrate_sweeps_ = 0;
      calibrations_.push_back(m.last_frame);
      lock.unlock();
      m.setup->pipeline().start_calibration();
      publish();
      continue;
    }
    if (seek_to_ >= 0 && !live) {
      const std::int64_t to = seek_to_;
      seek_to_ = -1;
      lock.unlock();
      replay_to(to);
      m.reanchor = true;
      continue;
    }
    const bool stepping = steps_ > 0;
    if (stepping) --steps_;
    const bool show = stepping || playing_;
    const bool pace = playing_ && !stepping;
    if (!live && !show) continue;
    lock.unlock();
    if (!next_report(show, pace) && !live) {
      std::lock_guard<std::mutex> relock(mu_);
      ended_ = true;
      playing_ = false;
      ++snap_.seq;
      cv_.notify_all();
    }
  }
}

void Player::stop() {
  std::lock_guard<std::mutex> lock(mu_);
  stop_ = true;
  cv_.notify_all();
}

std::string Player::play(double speed) {
  if (!(speed > 0.0 && speed <= 100.0)) return "speed: expected 0 < speed <= 100";
  std::lock_guard<std::mutex> lock(mu_);
  if (source_.pcap.empty()) {
    playing_ = true;
  } else {
    if (ended_) return "the capture has ended: seek back to play it again";
    playing_ = true;
    speed_ = speed;
    impl_->reanchor = true;  // read by the player thread only after it wakes on the flag
  }
  ++snap_.seq;
  cv_.notify_all();
  return "";
}

std::string Player::pause() {
  std::lock_guard<std::mutex> lock(mu_);
  playing_ = false;
  ++snap_.seq;
  cv_.notify_all();
  return "";
}

std::string Player::step() {
  std::lock_guard<std::mutex> lock(mu_);
  if (ended_) return "the capture has ended";
  playing_ = false;
  ++steps_;
  cv_.notify_all();
  return "";
}

std::string Player::seek(std::int64_t frame) {
  if (source_.pcap.empty()) return "live input: there is no timeline to seek on";
  std::lock_guard<std::mutex> lock(mu_);
  if (frame < -1 || (total_frames_ >= 0 && frame >= total_frames_))
    return "frame: expected -1.." + std::to_string(total_frames_ - 1);
  seek_to_ = frame;
  cv_.notify_all();
  return "";
}

std::string Player::calibrate(std::uint32_t sweeps) {
  std::lock_guard<std::mutex> lock(mu_);
  if (config_.background.mode == BackgroundMode::kGolden) {
    if (sweeps != 1) return "background.mode golden learns from one sweep: give 1, or set mode learned";
  } else if (sweeps != config_.background.calibration_frames) {
    return "background.calibration_frames is " + std::to_string(config_.background.calibration_frames) +
           ": set it to " + std::to_string(sweeps) + " in the config (apply) first";
  }
  calibrate_sweeps_ = sweeps;
  cv_.notify_all();
  return "";
}

std::string Player::apply_config(const Config& config) {
  std::lock_guard<std::mutex> lock(mu_);
  pending_config_ = config;
  config_pending_ = true;
  cv_.notify_all();
  return "";
}

Snapshot Player::snapshot() {
  std::lock_guard<std::mutex> lock(mu_);
  return snap_;
}

std::uint64_t Player::wait_newer(std::uint64_t after_seq, int timeout_ms) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return stop_ || snap_.seq > after_seq; });
  return snap_.seq;
}

Config Player::config() {
  std::lock_guard<std::mutex> lock(mu_);
  return config_;
}

std::string Player::status_json() {
  std::lock_guard<std::mutex> lock(mu_);
  std::string s = "{\"seq\":" + std::to_string(snap_.seq) + ",\"frame\":" + std::to_string(snap_.frame);
  s += ",\"source\":" + quote(source_.pcap.empty() ? "udp:" + std::to_string(source_.udp_port) : source_.pcap);
  s += std::string(",\"live\":") + (source_.pcap.empty() ? "true" : "false");
  s += std::string(",\"playing\":") + (playing_ ? "true" : "false");
  s += std::string(",\"ended\":") + (ended_ ? "true" : "false");
  s += ",\"busy\":" + std::string(config_pending_ || seek_to_ >= 0 || calibrate_sweeps_ ? "true" : "false");
  s += ",\"total_frames\":" + std::to_string(total_frames_);
  s += ",\"cr_points\":" + std::to_string(snap_.cr_points);
  s += ",\"error\":" + quote(error_);
  s += ",\"note\":" + quote(calibration_note_);
  s += ",\"stages\":[";
  if (snap_.stages)
    for (std::size_t i = 0; i < snap_.stages->images.size(); ++i) {
      const auto& img = snap_.stages->images[i];
      s += (i ? "," : "") + std::string("{\"name\":") + quote(img.name) + ",\"what\":" + quote(img.what) + "}";
    }
  s += "],\"report\":" + (snap_.report_json.empty() ? std::string("null") : snap_.report_json) + "}";
  return s;
}

}  // namespace lxg::view
