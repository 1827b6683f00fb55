// The emulated crossing of the zynq-qemu board: the world around the node where QEMU offers no
// input a test could drive (and, unless the command line picks the GEM, the lidar too: eth.cpp).
//
//   train-approach input  asserted from boot until kApproachDropUs after the lidar was first
//                         powered; low afterwards
//   lidar                 behind hal/eth.h: a synthetic VLP-16 (lxguard/ingest/synthetic.h)
//                         that streams kSpinUpUs after power-on, one packet per 1327.104 us of the
//                         node's clock, the person-sized target in rotations kTargetFrom..To of
//                         its first session, and stops streaming (link up: a hung lidar, or a
//                         switch in between) from kStopUs to kResumeUs after first power-on. When
//                         the node falls behind by more than a receive ring (64 frames), the
//                         oldest are lost and counted as overruns, as a MAC's ring would.
//   the run               over once the node is back in STANDBY after the train passed (plus
//                         kStandbyShownUs of standby heartbeats), or after kRunLimitUs; without a
//                         valid bundle (the plain boot test loads none) after kNoBundleRunUs.
//   "uplink-run=SECONDS"  on the command line: a train near for SECONDS instead (the input up,
//                         the lidar streaming throughout, the run over then: uplink_run.h).
// board_node_run_report then checks what the node did (lines "app-check NAME: ok|FAIL").
//
// The synthetic lidar is what the boot test and the qemu-node suite run on; a capture replayed
// into GEM0 (tests/e2e/, -append lidar=gem) is the real receive path, and then the input and
// the run are replayed.h's.
#include <cstdint>

#include "boards/common/board.h"
#include "boards/zynq-qemu/crossing.h"
#include "boards/zynq-qemu/replayed.h"
#include "boards/zynq-qemu/uplink_run.h"
#include "boards/common/print.h"
#include "hal/clock.h"
#include "hal/eth.h"
#include "hal/power.h"
#include "lxguard/app/node.h"
#include "lxguard/ingest/synthetic.h"

namespace {

constexpr std::uint64_t kSpinUpUs = 300000;
// Rotations of the first session: after the default (learned) calibration, which takes sweeps
// 5..14 of the stream (background.frame 5, 2 x 5 sweeps), and before the lidar stops.
constexpr std::uint32_t kTargetFrom = 16, kTargetTo = 20;
constexpr std::uint64_t kStopUs = 2500000;
constexpr std::uint64_t kResumeUs = 3500000;
constexpr std::uint64_t kApproachDropUs = 4000000;
constexpr std::uint64_t kStandbyShownUs = 600000;
constexpr std::uint64_t kRunLimitUs = 10000000;
constexpr std::uint64_t kNoBundleRunUs = 1500000;
constexpr std::uint32_t kRingFrames = 64;

struct Crossing {
  bool lidar_on = false;
  bool ever_on = false;
  std::uint64_t first_on_us = 0;  // the script's time origin
  std::uint64_t session_on_us = 0;
  std::uint32_t sessions = 0;
  std::uint64_t next_packet = 0;  // of this session's stream
  bool eth_started = false;
  hal::EthStats stats{};
  std::uint64_t last_packet_us = 0;  // node time of the last packet handed out
  // What the node did, for the report.
  bool saw_warmup = false, saw_calibrate = false, saw_monitor = false;
  bool lidar_on_in_standby = false;
  bool standby_after_drop = false;
  std::uint64_t standby_after_drop_us = 0;
};
Crossing g;

std::uint64_t since_first_on(std::uint64_t now) { return g.ever_on ? now - g.first_on_us : 0; }
bool streaming_stopped(std::uint64_t now) {
  if (lxg::fw::uplink_run_seconds() != 0) return false;
  const std::uint64_t t = since_first_on(now);
  return t >= kStopUs && t < kResumeUs;
}

}  // namespace

namespace hal {

// --- power.h: no supply switch on the emulated board, the state is recorded -------------------
Status power_lidar(bool on) {
  const std::uint64_t now = clock_now_us();
  if (on && !g.lidar_on) {
    if (!g.ever_on) g.first_on_us = now;
    g.ever_on = true;
    g.session_on_us = now;
    g.next_packet = 0;
    ++g.sessions;
  }
  g.lidar_on = on;
  return Status::ok();
}

bool power_lidar_is_on() { return g.lidar_on; }

bool power_train_approach() {
  if (lxg::fw::uplink_run_seconds() != 0) return true;
  return lxg::fw::lidar_is_gem() || !g.ever_on || since_first_on(clock_now_us()) < kApproachDropUs;
}

// No low-power state worth emulating: waits (awake) for the input or the deadline.
Status power_standby_until_wake(std::uint64_t wake_at_us, WakeReason* reason) {
  if (reason == nullptr) return Status(StatusCode::kInvalidArgument, "power: reason is null");
  if (g.lidar_on) return Status(StatusCode::kFailedPrecondition, "power: lidar still powered, not entering standby");
  while (!power_train_approach() && clock_now_us() < wake_at_us) {
  }
  *reason = power_train_approach() ? WakeReason::kTrainApproach : WakeReason::kDeadline;
  return Status::ok();
}

std::uint32_t power_standby_late_us() { return 0; }

// --- eth.h: the synthetic lidar (eth.cpp picks it, or the GEM, by the command line) ---------
Status synthetic_eth_init(const EthConfig& config) {
  if (g.eth_started) return Status(StatusCode::kFailedPrecondition, "eth: already initialised");
  if ((config.mac[0] & 1u) != 0) return Status(StatusCode::kInvalidArgument, "eth: node MAC must be unicast");
  g.eth_started = true;
  return Status::ok();
}

Status synthetic_eth_receive(MutableByteSpan buf, std::size_t* len) {
  if (len == nullptr) return Status(StatusCode::kInvalidArgument, "eth: len is null");
  *len = 0;
  if (!g.eth_started) return Status(StatusCode::kFailedPrecondition, "eth: not initialised");
  const std::uint64_t now = clock_now_us();
  if (!g.lidar_on || now < g.session_on_us + kSpinUpUs) return Status(StatusCode::kUnavailable, "eth: no frame waiting");
  // Packets due by now in this session (the lidar does not wait for anyone).
  const std::uint64_t due = (now - g.session_on_us - kSpinUpUs) * 1000u / lxg::kSyntheticPacketNs + 1u;
  if (streaming_stopped(now)) {
    g.next_packet = due;  // the rotation goes on; nothing is sent
    return Status(StatusCode::kUnavailable, "eth: no frame waiting");
  }
  if (g.next_packet >= due) return Status(StatusCode::kUnavailable, "eth: no frame waiting");
  if (due - g.next_packet > kRingFrames) {  // the ring overran while the node was busy
    g.stats.rx_overrun += static_cast<std::uint32_t>(due - g.next_packet - kRingFrames);
    g.next_packet = due - kRingFrames;
  }
  if (buf.size() < lxg::kSyntheticFrameBytes) {
    ++g.stats.rx_truncated;
    ++g.next_packet;
    *len = lxg::kSyntheticFrameBytes;
    return Status(StatusCode::kResourceExhausted, "eth: frame longer than the receive buffer, dropped");
  }
  static const lxg::SyntheticLidar lidar;
  const auto p = static_cast<std::uint32_t>(g.next_packet++);
  const std::uint32_t rotation = p / lxg::kSyntheticPacketsPerTurn;
  const bool target = g.sessions == 1 && rotation >= kTargetFrom && rotation < kTargetTo;
  lidar.write_frame(p, target, buf);
  *len = lxg::kSyntheticFrameBytes;
  ++g.stats.rx_frames;
  g.last_packet_us = now;
  return Status::ok();
}

bool synthetic_eth_link_up() { return g.eth_started; }

EthStats synthetic_eth_stats() { return g.stats; }

}  // namespace hal

namespace lxg::fw {

NodeParams board_node_params() {
  NodeParams p;
  if (lidar_is_gem()) return p;  // a real stream: the node's own defaults
  p.standby_hold_ms = 1000;  // the script's crossing is short
  return p;
}

bool board_node_run_over(const Node& node) {
  if (lidar_is_gem()) return replay_run_over(node);
  if (uplink_run_seconds() != 0) return uplink_run_over(node);
  const std::uint64_t now = hal::clock_now_us();
  switch (node.mode()) {
    case NodeMode::kWarmup: g.saw_warmup = true; break;
    case NodeMode::kCalibrate: g.saw_calibrate = true; break;
    case NodeMode::kMonitor: g.saw_monitor = true; break;
    case NodeMode::kStandby:
      if (g.lidar_on) g.lidar_on_in_standby = true;
      if (g.ever_on && since_first_on(now) >= kApproachDropUs && !g.standby_after_drop) {
        g.standby_after_drop = true;
        g.standby_after_drop_us = now;
      }
      break;
    case NodeMode::kBoot:
    case NodeMode::kCheck: break;
  }
  if (!node.bundle_ok()) return now >= kNoBundleRunUs;
  if (g.standby_after_drop && now - g.standby_after_drop_us >= kStandbyShownUs) return true;
  return g.ever_on ? since_first_on(now) >= kRunLimitUs : now >= kRunLimitUs;
}

namespace {
std::uint32_t summary(const SelfCheck& checks) {
  print("app-check: ");
  print_u32(checks.passed());
  print(" passed, ");
  print_u32(checks.failed());
  print(" failed\n");
  return checks.failed();
}
}  // namespace

std::uint32_t board_node_run_report(const Node& node) {
  if (lidar_is_gem()) return replay_run_report(node);
  SelfCheck checks;
  const NodeCounters& c = node.counters();
  print("app: ");
  print_u32(c.sweeps);
  print(" sweeps (");
  print_u32(c.alarm_sweeps);
  print(" with the alarm up), ");
  print_u32(c.messages);
  print(" messages produced (");
  print_u32(c.send_failures);
  print(" refused by the uplink), epoch ");
  print_u32(node.epoch());
  print(", ");
  print_u32(c.mode_changes);
  print(" mode changes, lidar silence reported ");
  print_u32(static_cast<std::uint32_t>(c.last_silence_latency_us));
  print(" us after the last packet, ");
  print_u32(g.stats.rx_overrun);
  print(" frames lost to ring overruns (the emulator fell behind the lidar)\n");
  checks.expect(node.epoch() >= 1, "app: a boot epoch from the NOR store");
  checks.expect(!node.watchdog_running(), "app: the watchdog is reported off (QEMU models none)");
  if (!node.bundle_ok()) {
    checks.expect(node.fault() == FaultCode::kBundle || node.fault() == FaultCode::kConfig ||
                      node.fault() == FaultCode::kBackground,
                  "app: without a valid bundle the node reports the bundle fault");
    checks.expect(node.mode() == NodeMode::kStandby && !g.ever_on,
                  "app: without a valid bundle it never powers the lidar (refuses to monitor)");
    return summary(checks);
  }
  if (uplink_run_seconds() != 0) {
    uplink_run_report(node, checks);
    return summary(checks);
  }
  checks.expect(g.saw_warmup && g.saw_calibrate && g.saw_monitor, "app: STANDBY -> WARMUP -> CALIBRATE -> MONITOR");
  checks.expect(c.alarm_sweeps > 0, "app: the target raised the alarm");
  checks.expect(c.last_silence_latency_us > 0 && c.last_silence_latency_us <= 500000,
                "app: the lidar's silence was a fault within 500 ms of its last packet");
  checks.expect(g.standby_after_drop, "app: back to STANDBY once the train passed and the crossing was clear");
  checks.expect(!g.lidar_on_in_standby && !hal::power_lidar_is_on(), "app: the lidar is off in STANDBY");
  return summary(checks);
}

}  // namespace lxg::fw
