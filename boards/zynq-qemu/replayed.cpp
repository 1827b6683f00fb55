// The zynq-qemu node fed a replayed capture through GEM0: the run around the node application
// (replayed.h).
#include "boards/zynq-qemu/replayed.h"

#include <cstring>

#include "boards/common/board.h"
#include "boards/common/eth_gem.h"
#include "boards/common/gem.h"
#include "boards/common/print.h"
#include "hal/clock.h"
#include "hal/eth.h"
#include "lxguard/app/node.h"

namespace lxg::fw {
namespace {

// 3 s without a frame: the replay is over (its gaps, which the node reports and recovers from,
// are shorter; the VLP-16 sends every 1.33 ms). "replay-stop-ms=N" on the command line sets it
// (the counting runs under -icount, where node time at an idle loop costs QEMU ~25x wall time).
constexpr std::uint64_t kIdleStopUs = 3000000;
constexpr std::uint64_t kFirstFrameTimeoutUs = 120000000;
constexpr std::uint64_t kNoBundleRunUs = 1500000;

struct Replay {
  const Node* node = nullptr;  // the node the run is over (for its sweep counter)
  bool any_frame = false;
  std::uint64_t last_frame_us = 0;  // node time a frame was last handed out
  // Busy time per sweep (replayed.h).
  bool frame_pending = false;
  std::uint64_t frame_us = 0;
  std::uint64_t sweep_busy_us = 0;
  std::uint32_t sweeps_seen = 0;
  std::uint32_t busy_sweeps = 0;
  std::uint64_t busy_total_us = 0, busy_max_us = 0;
  // What the node did.
  bool saw_warmup = false;
};
Replay g;

std::uint64_t idle_stop_us() {
  static const std::uint64_t us = [] {
    const char* at = std::strstr(board_command_line(), "replay-stop-ms=");
    if (at == nullptr) return kIdleStopUs;
    std::uint64_t ms = 0;
    for (const char* p = at + 15; *p >= '0' && *p <= '9' && ms < 600000; ++p) ms = ms * 10 + static_cast<std::uint64_t>(*p - '0');
    return ms > 0 ? ms * 1000 : kIdleStopUs;
  }();
  return us;
}

}  // namespace

bool lidar_is_gem() {
  static const bool gem = std::strstr(board_command_line(), "lidar=gem") != nullptr;
  return gem;
}

void replay_receive_call() {
  const std::uint64_t now = hal::clock_now_us();
  if (!g.frame_pending || g.node == nullptr) return;
  g.frame_pending = false;
  g.sweep_busy_us += now - g.frame_us;
  const std::uint32_t sweeps = g.node->counters().sweeps;
  if (sweeps == g.sweeps_seen) return;
  // The frame just handled completed a sweep (its report, alert and console line included).
  g.sweeps_seen = sweeps;
  ++g.busy_sweeps;
  g.busy_total_us += g.sweep_busy_us;
  if (g.sweep_busy_us > g.busy_max_us) g.busy_max_us = g.sweep_busy_us;
  g.sweep_busy_us = 0;
}

void replay_frame_received() {
  g.frame_us = hal::clock_now_us();
  g.frame_pending = true;
  g.any_frame = true;
  g.last_frame_us = g.frame_us;
}

bool replay_run_over(const Node& node) {
  if (g.node == nullptr) {
    g.node = &node;
    g.sweeps_seen = node.counters().sweeps;
  }
  // A sweep flushed at a silence was completed by no frame: not counted as busy time.
  if (!g.frame_pending) g.sweeps_seen = node.counters().sweeps;
  if (node.mode() == NodeMode::kWarmup) g.saw_warmup = true;
  const std::uint64_t now = hal::clock_now_us();
  if (!node.bundle_ok()) return now >= kNoBundleRunUs;
  if (!g.any_frame) return now >= kFirstFrameTimeoutUs;
  return now - g.last_frame_us >= idle_stop_us();
}

std::uint32_t replay_run_report(const Node& node) {
  const hal::EthStats s = hal::eth_stats();
  print("eth: rx_frames ");
  print_u32(s.rx_frames);
  print(", rx_overrun ");
  print_u32(s.rx_overrun);
  print(", rx_oversize ");
  print_u32(s.rx_oversize);
  print(", rx_runt ");
  print_u32(s.rx_runt);
  print(", rx_truncated ");
  print_u32(s.rx_truncated);
  print(", link ");
  print(hal::eth_link_up() ? "up" : "down");
  print(", ring full ");
  print_u32(eth_ring_full_events());
  print(" times\n");
  const NodeCounters& c = node.counters();
  print("app: ");
  print_u32(c.sweeps);
  print(" sweeps (");
  print_u32(c.alarm_sweeps);
  print(" with the alarm up), ");
  print_u32(c.mode_changes);
  print(" mode changes, ");
  print_u32(c.faults_raised);
  print(" faults raised, ");
  print_u32(c.eth_errors);
  print(" eth errors, lidar silence reported ");
  print_u32(static_cast<std::uint32_t>(c.last_silence_latency_us));
  print(" us after the last packet\n");
  print("node busy per sweep: mean ");
  print_u64(g.busy_sweeps ? g.busy_total_us / g.busy_sweeps : 0);
  print(" us, max ");
  print_u64(g.busy_max_us);
  print(" us of node time, over ");
  print_u32(g.busy_sweeps);
  print(" sweeps completed by a frame\n");

  SelfCheck checks;
  checks.expect(node.epoch() >= 1, "app: a boot epoch from the NOR store");
  if (node.bundle_ok()) {
    checks.expect(g.any_frame, "app: frames came through GEM0");
    checks.expect(g.saw_warmup, "app: the approach input took the node out of STANDBY (lidar on)");
    checks.expect(node.fault_active(FaultCode::kLidarSilent) && c.last_silence_latency_us > 0 &&
                      c.last_silence_latency_us <= 500000,
                  "app: the end of the replay was a lidar_silent fault within 500 ms of the last packet");
  } else {
    checks.expect(node.mode() == NodeMode::kStandby, "app: without a valid bundle the node stays in STANDBY");
  }
  print("app-check: ");
  print_u32(checks.passed());
  print(" passed, ");
  print_u32(checks.failed());
  print(" failed\n");
  return checks.failed();
}

}  // namespace lxg::fw
