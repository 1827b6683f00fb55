// The node application: the state machine of a node at a crossing, written once over the HAL
// (hal/*.h) and run the same on the host (simulated HAL), the SAMA5D3 and the emulated board.
//
// Modes and why the node moves between them (kTransitions in node.cpp, one reason each):
//
//   STANDBY   lidar off, CPU in standby between heartbeats.
//     -> WARMUP     the train-approach input is asserted (never with a bad bundle)
//   WARMUP    lidar on, waiting for the first fully seen sweep.
//     -> CALIBRATE  first fully seen sweep, and the bundle holds no model
//     -> CHECK      first fully seen sweep, and there is a model (the bundle's, or the one
//                   learned earlier in this boot)
//   CALIBRATE the Pipeline learns the model from the next sweeps, with its self-checks.
//     -> MONITOR    the model is learned
//   CHECK     the stored model against the first sweeps (scene_check.h): check_sweeps fully seen
//             sweeps in a row must show at least check_min_pct of its static scene.
//     -> MONITOR    they did
//   MONITOR   every sweep through the Pipeline, an alert after each.
//     -> STANDBY    the approach input is low and every sweep for standby_hold_ms was fully seen
//                   and clear (a stalled car keeps the alarm up, so the node stays up)
//   WARMUP, CALIBRATE, CHECK, MONITOR
//     -> STANDBY    the lidar is silent, the approach input has been low for standby_hold_ms
//                   and no alarm is raised: nothing to watch, so the lidar is powered off (and
//                   cycled on the next approach)
//
// FAULT is not a mode but a state the node reports from any mode while a fault holds, with its
// reason in every message (the most important one on the wire: FaultCode, in the order of
// kFaultPriority) and on the console; each clears by itself when good data return:
//   bundle, config, background  the site bundle (or its config blob or calibration file) is bad:
//                  held for the whole boot, and the node never leaves STANDBY (refuses to
//                  monitor); with the bundle's identity intact it still sends heartbeats
//   lidar_link     eth could not start (no driver: the boards until issue 14), or no link
//   lidar_silent   no lidar packet for lidar_silence_ms (after the first one since power-on;
//                  before that, after warmup_timeout_ms); the sweep being collected is flushed
//                  and reported (as not fully seen)
//   lidar_malformed datagrams arrive from the lidar but none decodes (or it is not a VLP-16)
//   overload, fov_coverage, internal, background   the last sweep was not fully seen or could
//                  not be processed (the Pipeline's reason; in WARMUP only once
//                  warmup_timeout_ms passed without a fully seen sweep)
//   scene_mismatch CHECK: the last fully seen sweep did not match the stored model
//   uplink_down    the uplink is down (not ready, or it refused a message as down), or the bundle
//                  has no Wi-Fi settings (for the whole boot); held until one message went out
//                  with it, so that the train learns there was an outage
// The node never reports "clear" for a sweep it has not fully seen: a sweep with a fault is sent
// in state FAULT, and before MONITOR the state says warmup or calibrating. A silent lidar is a
// FAULT within lidar_silence_ms of node time after its last packet, plus one main-loop step.
//
// Uplink and session (hal/uplink.h, link/session.h): at boot the node starts the uplink with the
// bundle's Wi-Fi settings and train address (the config's uplink.dest_ip and port), and a
// SessionNode under the bundle's key (and next key, for a rotation: both answer challenges).
// Every step polls the uplink (never waits for it) and hands the train's datagrams (at most
// uplink_rx_per_step) to the session, sending its answers back. Messages: in a session, an alert
// after every sweep and a heartbeat whenever none went out for the config's uplink.heartbeat_ms,
// in every mode, standby included, all under the session key; without a session, only the
// no-session heartbeats at the heartbeat period (what a train needs to know the node is there
// and open one: session.h), never a sweep's alert. Every message carries the uplink's state
// (message.h: link state, reason, drops, messages lost). A full transmit queue loses that
// message, counted (queue_full), and the sweep goes on. Sequence numbers are
// (boot epoch << 32) | counter, the epoch from hal/epoch.h. While the uplink runs, standby wakes
// at least every kUplinkPollGapUs to poll it (the module's bytes wait in a small UART FIFO).
// The watchdog is fed at the end of a
// step only while the node keeps its reporting on time (a message produced within one heartbeat
// period plus kWatchdogSlackUs), so a hang anywhere, or a loop that stopped reporting, resets the
// node; where the board has no usable watchdog, every message says so (Alert::watchdog_off).
//
// Console: one JSON line per sweep, byte for byte what `lxguard run` prints for it
// (report_line.h), and one per event, each starting {"node":...: "boot", "mode" (from, to,
// reason), "fault" (raised: code, reason) and "fault_cleared", with the node's clock
// ("t_node_us") and the state it reports from then on.
//
// Memory: the Node holds no Pipeline (the caller's, static: several MB) and about 23 KB itself,
// most of it the console line buffer (kFrameLineMaxBytes), then the uplink's receive buffer and
// the session (its keys and two HMAC states). Threading: main loop only.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/eth.h"
#include "hal/uplink.h"
#include "lxguard/app/pipeline.h"
#include "lxguard/app/report_line.h"
#include "lxguard/app/scene_check.h"
#include "lxguard/link/message.h"
#include "lxguard/link/session.h"
#include "lxguard/site/bundle.h"
#include "lxguard/site/config.h"

namespace lxg {

enum class NodeMode : std::uint8_t { kBoot, kStandby, kWarmup, kCalibrate, kCheck, kMonitor };
const char* node_mode_name(NodeMode m);  // "boot", "standby", "warmup", "calibrate", "check", "monitor"

struct NodeParams {
  std::uint32_t lidar_silence_ms = 400;     // + one step: within the 500 ms target
  std::uint32_t warmup_timeout_ms = 30000;  // a VLP-16 streams within ~10 s of power-on
  std::uint32_t standby_hold_ms = 5000;
  std::uint32_t check_sweeps = 3;
  std::uint32_t check_min_pct = 50;
  std::uint32_t watchdog_timeout_ms = 2000;  // longer than any step (a sweep: < 0.25 s)
  std::uint32_t frames_per_step = 32;        // eth frames handled per step (the ring holds more)
  std::uint32_t uplink_rx_per_step = 4;      // train datagrams handled per step (the driver queues 4)
  hal::EthConfig eth;
};

// Slack on top of the heartbeat period before the node stops feeding the watchdog.
inline constexpr std::uint64_t kWatchdogSlackUs = 500000;
// The longest the node sleeps in standby without polling a running uplink: the ESP-AT module's
// bytes wait in the UART's FIFO (64 bytes: 5.6 ms at 115200 baud).
inline constexpr std::uint64_t kUplinkPollGapUs = 4000;

struct NodeCounters {
  std::uint32_t sweeps = 0;               // frame reports handled
  std::uint32_t alarm_sweeps = 0;         // of which with the alarm raised
  std::uint32_t messages = 0;             // alerts and heartbeats produced (sent or not)
  std::uint32_t heartbeats = 0;           // of which heartbeats
  std::uint32_t send_failures = 0;        // uplink_send refusals (down, queue full), replies included
  std::uint32_t queue_full = 0;           // of which the transmit queue was full: that message lost
  std::uint32_t not_sent = 0;             // sweeps' alerts not sent: no session (or no uplink)
  std::uint32_t datagrams_in = 0;         // datagrams from the train side handed to the session
  std::uint32_t datagrams_refused = 0;    // of which the session refused (see session.h)
  std::uint32_t mode_changes = 0;
  std::uint32_t faults_raised = 0;
  std::uint32_t watchdog_feeds = 0;
  std::uint32_t eth_errors = 0;           // eth_receive failures other than "no frame"
  std::uint64_t last_silence_latency_us = 0;  // node time from the last packet to lidar_silent
};

class Node {
 public:
  explicit Node(Pipeline& pipeline) : pipeline_(pipeline) {}
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Once per boot: the bundle (hal/image.h), config and model into the Pipeline, the epoch,
  // the watchdog and eth; prints the boot line; ends in STANDBY.
  void boot(const NodeParams& params = NodeParams{});
  // One main-loop iteration: at most frames_per_step eth frames, the timeouts, the mode's
  // transitions, a heartbeat when due, then standby (in STANDBY) or return.
  void step();

  NodeMode mode() const { return mode_; }
  NodeState state() const;                 // what the node reports now (FAULT while one holds)
  FaultCode fault() const;                 // the reported fault, kNone when none
  const char* fault_reason() const;        // its reason ("" when none)
  bool fault_active(FaultCode f) const { return faults_[static_cast<std::size_t>(f)].on; }
  bool bundle_ok() const { return bundle_ok_; }
  bool watchdog_running() const { return watchdog_on_; }
  bool uplink_started() const { return uplink_started_; }
  const SessionNode& session() const { return session_; }
  std::uint32_t epoch() const { return epoch_; }
  const Config& config() const { return config_; }
  const NodeCounters& counters() const { return counters_; }
  const NodeParams& params() const { return params_; }
  const SceneMatch& last_scene_match() const { return scene_; }

 private:
  enum class Why : std::uint8_t;
  struct FaultSlot {
    bool on = false;
    const char* reason = "";
    bool clear_after_send = false;  // uplink_down: cleared once a message carried it
  };

  void load_bundle();
  void go(Why why);
  void enter(NodeMode m);
  void raise(FaultCode f, const char* reason, std::uint64_t after_us = 0);
  void clear(FaultCode f);
  void set_sweep_fault(FaultCode f, const char* reason);
  void start_uplink(const BundleWifi& wifi);
  void poll_uplink();
  void poll_eth(std::uint64_t now);
  void check_lidar(std::uint64_t now);
  void handle_report(const FrameReport& r, std::uint64_t now);
  void check_model(const FrameReport& r);
  static void on_cr_points(void* node, Span<const Point> cr_points, bool frame_start);
  void transitions(std::uint64_t now);
  void send(Alert& a, std::uint64_t now, bool heartbeat);
  bool queue(ByteSpan frame);
  AlertLink link_report() const;
  void heartbeat(std::uint64_t now);
  void standby(std::uint64_t now);
  void feed_watchdog(std::uint64_t now);
  void print_line(const JsonWriter& w);

  Pipeline& pipeline_;
  NodeParams params_;
  Config config_;
  SessionNode session_;
  bool can_send_ = false;   // a key, a node id and an epoch
  bool uplink_started_ = false;
  const char* uplink_why_ = "";  // why the uplink is not started
  bool bundle_ok_ = false;  // everything the node needs to monitor
  bool has_stored_model_ = false;
  bool watchdog_on_ = false;
  bool eth_started_ = false;
  std::uint32_t epoch_ = 0;
  std::uint64_t heartbeat_us_ = kDefaultHeartbeatMs * 1000u;

  NodeMode mode_ = NodeMode::kBoot;
  std::uint64_t mode_since_us_ = 0;  // node time of the last mode change
  FaultSlot faults_[kFaultCodeCount];
  FaultCode sweep_fault_ = FaultCode::kNone;  // the last sweep's (Pipeline) fault, if raised

  // Lidar liveness (node clock).
  std::uint64_t lidar_on_us_ = 0;
  std::uint64_t last_datagram_us_ = 0;
  std::uint64_t last_decoded_us_ = 0;
  bool lidar_spoke_ = false;       // a datagram arrived since power-on
  bool lidar_decoded_ = false;     // one decoded since power-on
  bool flushed_ = false;           // the silent spell's frame was flushed
  std::uint32_t packets_decoded_ = 0;  // the sweep's decoded-packet counter, last seen
  bool warmed_up_ = false;         // a fully seen sweep since power-on
  bool first_session_ = true;      // the Pipeline has seen no stream yet

  // Mode bookkeeping.
  std::uint32_t check_passed_ = 0;
  SceneMatch scene_;
  SceneMatch range_scene_;  // of the last frame's CR points while checking (on_cr_points)
  bool have_clear_since_ = false;  // MONITOR: approach low, every sweep since clear
  std::uint64_t clear_since_us_ = 0;
  bool have_idle_since_ = false;   // approach low (for the silent-lidar standby)
  std::uint64_t idle_since_us_ = 0;
  bool alarm_ = false;             // the last sweep's alarm flag
  std::uint32_t last_frame_ = 0;
  std::uint64_t last_message_us_ = 0;  // the last message produced (or, unable to send, due)

  NodeCounters counters_;
  Alert alert_;
  std::uint8_t message_[kMaxSessionFrameBytes] = {};
  std::uint8_t rx_[hal::kMaxUplinkBytes] = {};
  std::uint8_t reply_[kAnswerBytes] = {};
  std::uint8_t frame_[kMaxFrameBytes] = {};
  char line_[kFrameLineMaxBytes] = {};
  char event_[768] = {};
};

}  // namespace lxg
