// Test firmware only (FW_EXTRA_DEFS=-DLXG_FW_UPLINK_DEMO=SECONDS, tests/firmware/test-uplink-e2e):
// after the self-checks, a main loop of the shape the node application will have, run for
// SECONDS of board time: a 20 Hz "sweep" (a monitor alert, sent under the session the train side
// opens through the uplink's receive path, or a no-session heartbeat before it, queued on the
// uplink as the node does after every sweep) and uplink_poll on every iteration. Until the
// node application lands (issue 13) this is what drives the ESP-AT driver end to end.
//
// It prints one line per second on the console ("uplink-demo: t_s=..") with the sweeps done,
// the longest main-loop iteration, the longest uplink_poll, the time the link was down and its
// state, and a summary. Reaching the summary, at the planned end, whatever the link did, is the
// point: the link never stops the node.
#include "boards/common/uplink_demo.h"

#if defined(LXG_FW_UPLINK_DEMO)
#include <cstdint>

#include "boards/common/print.h"
#include "hal/clock.h"
#include "hal/uplink.h"
#include "lxguard/link/message.h"
#include "lxguard/link/session.h"

namespace lxg::fw {
namespace {

// The key of tests/firmware/test-uplink-e2e (a test key, printed there in hex): ASCII
// "uplink end-to-end test key only" plus 0x01.
constexpr std::uint8_t kDemoKey[kMinKeyBytes] = {'u', 'p', 'l', 'i', 'n', 'k', ' ', 'e', 'n', 'd', '-',
                                                 't', 'o', '-', 'e', 'n', 'd', ' ', 't', 'e', 's', 't',
                                                 ' ', 'k', 'e', 'y', ' ', 'o', 'n', 'l', 'y', 0x01};
constexpr std::uint64_t kSweepUs = 50000;  // 20 sweeps per second, the VLP-16 at 1200 rpm
constexpr std::uint32_t kNodeId = 1;

SessionNode g_session;  // the train side opens sessions through the uplink's receive path
Alert g_alert;
std::uint8_t g_message[kMaxSessionFrameBytes];
std::uint8_t g_reply[kMaxSessionFrameBytes];
std::uint8_t g_rx[hal::kMaxUplinkBytes];

void print_link(const LinkStatus& s) {
  print(" state=");
  print(link_state_name(s.state));
  print(" reason=");
  print(link_reason_name(s.reason));
}

}  // namespace

void uplink_demo(SelfCheck& checks) {
  const std::uint32_t seconds = LXG_FW_UPLINK_DEMO;
  hal::UplinkSettings u;
  const char ssid[] = "lxguard-test", pass[] = "level-crossing";
  for (std::size_t i = 0; i < sizeof ssid; ++i) u.ssid[i] = ssid[i];
  for (std::size_t i = 0; i < sizeof pass; ++i) u.passphrase[i] = pass[i];
  u.train_ip = 0x7F000001u;  // the simulator forwards to its --train address
  u.train_port = 47800;
  u.local_port = 47801;
  checks.expect(hal::uplink_init(u).is_ok(), "uplink-demo: uplink_init");
  checks.expect(g_session.init(kNodeId, 1, 1, ByteSpan(kDemoKey, sizeof kDemoKey)).is_ok(), "uplink-demo: session node");

  const std::uint64_t t0 = hal::clock_now_us();
  const std::uint64_t end = t0 + static_cast<std::uint64_t>(seconds) * 1000000u;
  std::uint64_t next_sweep = t0, next_report = t0 + 1000000u, last = t0;
  std::uint32_t sweeps = 0, late = 0, queued = 0, refused = 0, rx = 0, sweeps_this_s = 0;
  std::uint64_t max_loop_us = 0, max_loop_this_s = 0, max_poll_us = 0, max_poll_this_s = 0;
  std::uint64_t down_us_this_s = 0;  // time the link was not ready during this second
  for (;;) {
    const std::uint64_t now = hal::clock_now_us();
    const std::uint64_t loop_us = now - last;
    last = now;
    if (loop_us > max_loop_us) max_loop_us = loop_us;
    if (loop_us > max_loop_this_s) max_loop_this_s = loop_us;
    if (now >= end) break;
    if (!hal::uplink_ready()) down_us_this_s += loop_us;
    hal::uplink_poll();
    const std::uint64_t poll_us = hal::clock_now_us() - now;  // the driver's share of the loop
    if (poll_us > max_poll_us) max_poll_us = poll_us;
    if (poll_us > max_poll_this_s) max_poll_this_s = poll_us;
    std::size_t len = 0;
    if (hal::uplink_receive(MutableByteSpan(g_rx, sizeof g_rx), &len).is_ok()) {
      ++rx;
      // A challenge (or a confirm) from the train: answer it through the uplink.
      const auto reply = g_session.on_datagram(ByteSpan(g_rx, len), hal::clock_now_us() - t0 + 1,
                                               MutableByteSpan(g_reply, sizeof g_reply));
      if (reply && *reply > 0 && !hal::uplink_send(ByteSpan(g_reply, *reply)).is_ok()) ++refused;
      print("uplink-demo: received ");
      print_u32(static_cast<std::uint32_t>(len));
      print(" bytes from the train side\n");
    }
    if (now >= next_sweep) {
      if (now - next_sweep >= kSweepUs) ++late;  // a whole period behind: the loop was held up
      next_sweep += kSweepUs;
      ++sweeps;
      ++sweeps_this_s;
      g_alert = Alert{};
      g_alert.state = NodeState::kMonitor;
      g_alert.frame = sweeps;
      const auto n = g_session.send(g_alert, now - t0 + 1, MutableByteSpan(g_message, sizeof g_message));
      if (n && hal::uplink_send(ByteSpan(g_message, *n)).is_ok()) {
        ++queued;
      } else {
        ++refused;  // link down or queue full: counted, the sweep goes on
      }
    }
    if (now >= next_report) {
      next_report += 1000000u;
      const LinkStatus s = hal::uplink_status();
      print("uplink-demo: t_s=");
      print_u32(static_cast<std::uint32_t>((now - t0) / 1000000u));
      print(" sweeps=");
      print_u32(sweeps_this_s);
      print(" max_loop_us=");
      print_u32(static_cast<std::uint32_t>(max_loop_this_s));
      print(" max_poll_us=");
      print_u32(static_cast<std::uint32_t>(max_poll_this_s));
      print(" down_ms=");
      print_u32(static_cast<std::uint32_t>(down_us_this_s / 1000));
      print(" ready=");
      print(s.ready ? "1" : "0");
      print_link(s);
      print(" sent=");
      print_u32(s.counters.tx_sent);
      print("\n");
      sweeps_this_s = 0;
      max_loop_this_s = 0;
      max_poll_this_s = 0;
      down_us_this_s = 0;
    }
  }
  const LinkStatus s = hal::uplink_status();
  const LinkCounters& c = s.counters;
  const std::uint32_t expected = seconds * static_cast<std::uint32_t>(1000000u / kSweepUs);
  print("uplink-demo: summary sweeps=");
  print_u32(sweeps);
  print(" expected=");
  print_u32(expected);
  print(" late=");
  print_u32(late);
  print(" max_loop_us=");
  print_u32(static_cast<std::uint32_t>(max_loop_us));
  print(" max_poll_us=");
  print_u32(static_cast<std::uint32_t>(max_poll_us));
  print(" queued=");
  print_u32(queued);
  print(" refused=");
  print_u32(refused);
  print(" rx=");
  print_u32(rx);
  print("\nuplink-demo: link");
  print_link(s);
  const struct {
    const char* name;
    std::uint32_t v;
  } counters[] = {{"tx_sent", c.tx_sent},         {"tx_failed", c.tx_failed},   {"tx_flushed", c.tx_flushed},
                  {"tx_expired", c.tx_expired},   {"tx_queue_full", c.tx_queue_full},
                  {"tx_refused_down", c.tx_refused_down}, {"rx_datagrams", c.rx_datagrams},
                  {"link_ups", c.link_ups},       {"link_downs", c.link_downs}, {"timeouts", c.timeouts},
                  {"errors", c.errors},           {"busy", c.busy},             {"reboots", c.reboots},
                  {"disconnects", c.disconnects}, {"join_failures", c.join_failures},
                  {"prompts_lost", c.prompts_lost}, {"resets", c.resets},     {"garbled_lines", c.garbled_lines}};
  for (const auto& k : counters) {
    print(" ");
    print(k.name);
    print("=");
    print_u32(k.v);
  }
  print("\n");
  // No timing check here: under QEMU the host's scheduling shows in the emulated clock, so how
  // late sweeps ran (`late`, `max_loop_us`, `max_poll_us`) is printed as a measurement. That the
  // loop got here at all, at its planned end, is the check (a driver that hung it would not).
  checks.expect(sweeps > 0, "uplink-demo: the loop ran to its end");
}

}  // namespace lxg::fw
#endif
