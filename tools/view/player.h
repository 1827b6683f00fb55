// The engine behind `lxguard view`: drives the same Pipeline as `lxguard run` over a capture
// (play, pause, step, seek on a timeline) or live UDP, and keeps the last frame as a Snapshot
// for the page: the report line (byte for byte run's), the sweep's points classified (outside
// the CR, static CR return, foreground), and the paper's stage images (tools/lib/stage_images).
//
// One thread (run()) owns the Pipeline; the web server's threads only read snapshots and post
// commands, both under one mutex. Seeking, a new config and a calibration re-run the capture
// from its start (the tracker and the model depend on every earlier sweep), so frame N always
// shows what `lxguard run` reports for frame N under the config in use.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "tools/lib/stage_images.h"

namespace lxg::view {

struct ViewSource {
  std::string pcap;  // a capture, or
  bool raw = false;  // (pcap holds raw 1206-byte records)
  int udp_port = 0;  // live UDP on this port
  std::string bind = "0.0.0.0";
  int silence_ms = 1000;
};

// Point classes in Snapshot::points.
enum class PointClass : std::uint8_t { kOutside = 0, kStatic = 1, kForeground = 2 };

struct Snapshot {
  std::uint64_t seq = 0;             // grows with every published frame (and config change)
  std::int64_t frame = -1;           // -1: none yet
  std::string report_json;           // lxguard run's line for the frame ("" before the first)
  std::vector<float> points;         // x, y, z (metres, sensor frame after the pose), class
  std::uint32_t cr_points = 0;       // points of class static or foreground
  std::shared_ptr<const tools::StageSet> stages;  // null while calibrating
};

class Player {
 public:
  // Fails (with one line naming the file or field) on a capture or config that cannot be used.
  bool open(const ViewSource& source, const Config& config, const std::string& config_name,
            const std::string& background_path, std::string* error);

  // The playing loop; returns when stop() is called.
  void run();
  void stop();

  // Commands from the page. Each returns "" or the reason it was refused.
  std::string play(double speed);
  std::string pause();
  std::string step();
  std::string seek(std::int64_t frame);
  std::string calibrate(std::uint32_t sweeps);
  // Applies a validated config (the pipeline is reconfigured and the capture replayed up to the
  // frame shown, so the next frame is processed with it).
  std::string apply_config(const Config& config);

  // The last snapshot (a copy: the points are ~200 KB).
  Snapshot snapshot();
  // Waits up to timeout_ms for a snapshot newer than `after_seq`; returns the latest seq.
  std::uint64_t wait_newer(std::uint64_t after_seq, int timeout_ms);
  // The state the page shows beside the frame, as one JSON object.
  std::string status_json();
  Config config();

 private:
  bool reopen(std::string* error);
  bool configure_pipeline(std::string* error);
  bool next_report(bool publish_it, bool pace);
  void publish();
  void set_error(const std::string& e);
  void replay_to(std::int64_t frame);

  ViewSource source_;
  std::string config_name_, background_path_;
  // Under mu_:
  std::mutex mu_;
  std::condition_variable cv_;
  Config config_, pending_config_;
  bool config_pending_ = false;
  bool playing_ = false;
  double speed_ = 1.0;
  int steps_ = 0;
  std::int64_t seek_to_ = -1;
  std::uint32_t calibrate_sweeps_ = 0;
  bool stop_ = false;
  bool ended_ = false;
  std::string error_;
  std::string calibration_note_;
  std::int64_t total_frames_ = -1;
  Snapshot snap_;
  // Player thread only:
  struct Impl;
  std::shared_ptr<Impl> impl_;
  std::vector<std::int64_t> calibrations_;  // CALIBRATE after these frames: replayed on a seek
};

}  // namespace lxg::view
