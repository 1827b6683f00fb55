// The work `make bench` measures, shared by the host bench (timing) and the static ARM bench
// (instruction counts under qemu-arm): one capture, one config, every stage of the pipeline as
// a function that runs over the whole capture once.
//
// Inputs of each stage are the outputs the real pipeline produced on the same capture: prepare()
// runs a Pipeline over it once (background from frame background.frame, as `lxguard run` does)
// and keeps, for every frame it reported in state monitor, the frame's points, raw raster,
// objects, track ids and tracks; the kernel stages' intermediates (smoothed, thresholded,
// dilated, components) are then computed from those rasters by the kernels themselves and
// checked against what the pipeline's fused chain found. So a stage always sees realistic
// input and the figures add up to the pipeline's.
//
// Standard library code (host and arm-linux user mode), not device code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lxguard/image/bitimage.h"
#include "lxguard/image/ccl.h"
#include "lxguard/site/config.h"
#include "lxguard/image/detect.h"
#include "lxguard/link/message.h"
#include "lxguard/scene/objects.h"
#include "lxguard/app/pipeline.h"
#include "lxguard/base/point.h"
#include "lxguard/track/tracker.h"

namespace lxg::bench {

// What a stage's figure is divided by.
enum class Per : std::uint8_t { kFrame, kPacket };

enum class Stage : std::uint8_t {
  kNet,                  // parse_frame over every Ethernet frame of the capture
  kDecode,               // Sweep::feed over every data payload: vlp16 + geom + crop + FoV frames
  kIngest,               // parse_frame + Sweep::feed: the node's whole ingest path per packet
  kIngestFull,           // the same with the full-circle FoV: every return of every packet decoded
  kRaster,               // raster_points
  kGaussian,             // gaussian11 (unfused, 8-bit)
  kDiffThreshold,        // absdiff_threshold of the smoothed frame (unfused, 8-bit)
  kSmoothDiffThreshold,  // gaussian_absdiff_threshold_bits: the three fused, as detect runs them
  kDilate,               // dilate_bits
  kLabel,                // find_external_components on the dilated bits
  kDetect,               // detect_components: the fused chain as the pipeline runs it
  kObjects,              // measure_objects
  kTracker,              // Tracker::update over the frame sequence
  kAlarm,                // Alarm::update over the frame sequence
  kMessage,              // fill_alert + AlertSender::send (encode + HMAC-SHA256)
  kPipeline,             // Pipeline::on_ethernet_frame over the capture, background given
  kGate,                 // learned mode's front: RangeGate::filter, drop_isolated, clusters, evidence
  kDefault,              // the DEFAULT mode end to end: Pipeline (learned, range gate, filters) + message
  kCount
};
inline constexpr std::size_t kStageCount = static_cast<std::size_t>(Stage::kCount);

struct StageInfo {
  Stage stage;
  const char* key;    // bench.json key and the ARM bench's --stage argument
  const char* label;  // table row
  Per per;
};
const StageInfo& stage_info(Stage s);
// By key; false when there is no such stage.
bool find_stage(const std::string& key, Stage* out);

// One frame the pipeline reported in state monitor, and every stage's input for it.
struct FrameData {
  std::uint32_t t_us = 0;
  std::vector<Point> points;
  std::vector<std::uint8_t> raw;       // width x height, stride = width
  std::vector<std::uint8_t> smoothed;  // gaussian11(raw)
  BitImage binary;                     // threshold(absdiff(smoothed, background))
  BitImage dilated;
  ComponentList components;
  ObjectList objects;
  std::vector<std::uint32_t> object_ids;
  std::vector<Track> tracks;
  std::uint32_t detections = 0;  // what the pipeline gave the alarm
  FrameReport report;            // spans into the vectors above (for fill_alert)
};

struct CaptureStats {
  std::size_t ethernet_frames = 0;  // accepted by net (data and position)
  std::size_t data_packets = 0;
  std::size_t reports = 0;          // frames the pipeline reported
  std::size_t monitor_frames = 0;   // of which in state monitor (the per-frame stages' frames)
  std::size_t decode_frames = 0;    // frames completed by one Sweep pass (kDecode's divisor)
  std::size_t pipeline_frames = 0;  // reports of one kPipeline pass (background given)
  std::size_t default_frames = 0;   // monitor reports of one kDefault pass (calibration given)
  std::string default_calibration_note;  // set when the capture was too short for the default's
  double cr_points = 0;             // per monitor frame, mean
  double components = 0;            // per monitor frame, mean
  double objects = 0;               // per monitor frame, mean
  double binary_pixels = 0;         // per monitor frame, mean
};

class Workload {
 public:
  Workload();
  ~Workload();
  Workload(const Workload&) = delete;
  Workload& operator=(const Workload&) = delete;

  // Keeps a copy of every Ethernet frame of `capture` (pcap/pcapng bytes) that net accepts under
  // `config.lidar` (0.0.0.0 = any source).
  bool load(const std::vector<std::uint8_t>& capture, const Config& config, std::string* error);
  // Runs the pipeline once and derives every stage's inputs (above). max_frames > 0 keeps only
  // the first max_frames monitor frames and cuts the capture after the last of them. Fails when
  // the capture gives no monitor frame or the kernels disagree with the pipeline.
  bool prepare(std::size_t max_frames, std::string* error);

  // One pass of a stage over the whole capture; the result depends on the work done (keep it
  // alive with harness.h's keep(), or print it) so the compiler cannot drop any of it.
  std::uint64_t run(Stage s);
  // Items one pass covers: frames or packets (Per).
  std::size_t items(Stage s) const;
  // Frames one pass covers, for the per-frame figure of the per-packet stages.
  std::size_t frames(Stage s) const;

  const CaptureStats& stats() const { return stats_; }
  const Config& config() const { return config_; }
  const PipelineSettings& settings() const { return settings_; }
  // The default mode's settings (kDefault): the config with its background settings at the
  // defaults (learned, range gate, isolated filter), background.frame kept.
  const PipelineSettings& default_settings() const { return default_settings_; }
  const std::vector<FrameData>& frame_data() const { return frames_; }
  const Background& background() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Config config_;
  PipelineSettings settings_;
  PipelineSettings default_settings_;
  // kDefault's model: the default-mode Pipeline's own calibration on this capture, as a file.
  std::vector<std::uint8_t> default_calibration_;
  bool calibrate_default(std::string* error);
  std::vector<std::vector<std::uint8_t>> ethernet_;  // accepted frames, capture order
  std::vector<std::size_t> data_index_;               // which of them carry data payloads
  std::vector<std::size_t> payload_offset_;           // and where their payloads are
  std::vector<std::size_t> payload_size_;
  std::vector<FrameData> frames_;
  CaptureStats stats_;
};

// The fixed key of the message stage (a bench key, never a node's).
inline constexpr std::uint8_t kBenchKey[32] = {
    0x6c, 0x78, 0x67, 0x75, 0x61, 0x72, 0x64, 0x2d, 0x62, 0x65, 0x6e, 0x63, 0x68, 0x2d, 0x6b, 0x65,
    0x79, 0x2d, 0x30, 0x31, 0x9a, 0x1f, 0x44, 0x2b, 0xe0, 0x73, 0x5c, 0x11, 0x86, 0xd2, 0x3e, 0x07};

}  // namespace lxg::bench
