// The detection pipeline of one node: UDP payloads in, one report per field-of-view frame out.
//
//   net -> sweep (vlp16 decode, geom pose + CR crop, FoV frames) -> raster -> detect (gaussian,
//   absdiff vs the smoothed background, threshold, dilate, ccl) -> objects -> tracker -> alarm
//
// The Pipeline owns every buffer it needs (several MB, mostly the frame's points and the
// labelling scratch): make it a static object. Nothing allocates, nothing throws, nothing
// touches hardware; the node's state machine (app) and the host tools drive it.
//
// Background: either given (set_background_*: from a calibration file) or, as the paper does,
// taken from frame `background_frame` of the input itself; frames before it are reported in
// state kCalibrating and never as clear.
//
// A frame is "fully seen" when it covers at least min_coverage_pct of the window, no point was
// dropped for lack of room, and labelling did not overflow; otherwise it is reported in state
// kFault with the reason, its detections still raise the alarm, and it never counts towards
// clearing one (alarm.h).
#pragma once

#include <cstdint>

#include "lxguard/alarm.h"
#include "lxguard/config.h"
#include "lxguard/detect.h"
#include "lxguard/message.h"
#include "lxguard/net.h"
#include "lxguard/objects.h"
#include "lxguard/raster.h"
#include "lxguard/raster_map.h"
#include "lxguard/span.h"
#include "lxguard/status.h"
#include "lxguard/sweep.h"
#include "lxguard/tracker.h"

namespace lxg {

struct PipelineSettings {
  NetConfig net;
  SweepConfig sweep;
  RasterMap map;
  std::uint8_t point_colour = 34;
  DetectParams detect;
  ObjectParams objects;
  TrackerParams tracker;
  AlarmParams alarm;
  std::uint32_t background_frame = 5;  // used when no background was given
  std::uint16_t min_coverage_pct = 90;
};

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
  Span<const Object> objects;             // kept objects, in ccl order
  Span<const std::uint32_t> object_ids;   // track id per object (0: untracked)
  Span<const Track> tracks;               // every live track, coasting ones included
};

class Pipeline {
 public:
  Pipeline() = default;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Validates and applies settings; forgets the stream, the background, tracks and alarm.
  Status configure(const PipelineSettings& settings);

  // A golden background given from outside: a raw raster (smoothed here) or an image already
  // smoothed; must be map.width x map.height.
  Status set_background_raw(ConstImageView raw);
  Status set_background_smoothed(ConstImageView smoothed);
  bool has_background() const { return background_.valid(); }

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

  const NetCounters& net_counters() const { return net_counters_; }
  const Sweep& sweep() const { return sweep_; }
  const PipelineSettings& settings() const { return settings_; }
  // The last processed frame's images (for render and calibration tools).
  ConstImageView last_raw() const;
  const Background& background() const { return background_; }
  const DetectScratch& detect_scratch() const { return scratch_; }
  Span<const Point> last_points() const { return last_points_; }

 private:
  const FrameReport* process(const Frame& frame);

  PipelineSettings settings_;
  bool configured_ = false;
  NetCounters net_counters_;
  Sweep sweep_;
  Point points_[kMaxFramePoints];
  Span<const Point> last_points_;
  std::uint8_t raw_[kMaxImagePixels]{};
  Background background_;
  bool background_given_ = false;
  DetectScratch scratch_;
  ComponentList components_;
  ObjectList objects_;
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
