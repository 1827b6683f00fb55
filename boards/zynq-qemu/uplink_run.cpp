#include "boards/zynq-qemu/uplink_run.h"

#include <cstring>

#include "boards/common/board.h"
#include "boards/common/print.h"
#include "hal/clock.h"
#include "hal/uplink.h"
#include "lxguard/app/node.h"

namespace lxg::fw {
namespace {

struct Run {
  bool started = false;
  std::uint64_t t0_us = 0, last_us = 0, next_report_us = 0;
  std::uint32_t sweeps_at_second = 0;
  std::uint64_t down_us = 0;       // this second
  std::uint64_t max_step_us = 0;   // the longest main-loop iteration of the run
  std::uint32_t seconds_down = 0;  // seconds with the link down for half of it or more
  std::uint32_t seconds_up = 0;
  std::uint32_t sweeps_down = 0, sweeps_up = 0;
  std::uint32_t empty_seconds = 0;  // seconds without a sweep (the node would have stopped)
  bool saw_monitor = false;
};
Run g_run;

void print_link(const LinkStatus& s) {
  print(" state=");
  print(link_state_name(s.state));
  print(" reason=");
  print(link_reason_name(s.reason));
}

}  // namespace

std::uint32_t uplink_run_seconds() {
  static std::uint32_t seconds = 0;
  static bool parsed = false;
  if (parsed) return seconds;
  parsed = true;
  const char* at = std::strstr(board_command_line(), "uplink-run=");
  if (at == nullptr) return 0;
  for (const char* p = at + 11; *p >= '0' && *p <= '9' && seconds < 100000u; ++p)
    seconds = seconds * 10u + static_cast<std::uint32_t>(*p - '0');
  return seconds;
}

bool uplink_run_over(const Node& node) {
  Run& r = g_run;
  const std::uint64_t now = hal::clock_now_us();
  if (!r.started) {
    r.started = true;
    r.t0_us = r.last_us = now;
    r.next_report_us = now + 1000000u;
  }
  const std::uint64_t step = now - r.last_us;
  r.last_us = now;
  if (step > r.max_step_us) r.max_step_us = step;
  if (!hal::uplink_ready()) r.down_us += step;
  if (node.mode() == NodeMode::kMonitor) r.saw_monitor = true;
  if (now >= r.next_report_us) {
    r.next_report_us += 1000000u;
    const std::uint32_t sweeps = node.counters().sweeps - r.sweeps_at_second;
    r.sweeps_at_second = node.counters().sweeps;
    const bool down = r.down_us >= 500000u;
    if (r.saw_monitor) {  // the rate while monitoring (warmup and calibration aside)
      (down ? r.seconds_down : r.seconds_up) += 1;
      (down ? r.sweeps_down : r.sweeps_up) += sweeps;
      if (sweeps == 0) ++r.empty_seconds;
    }
    const LinkStatus s = hal::uplink_status();
    print("uplink-run: t_s=");
    print_u32(static_cast<std::uint32_t>((now - r.t0_us) / 1000000u));
    print(" mode=");
    print(node_mode_name(node.mode()));
    print(" sweeps=");
    print_u32(sweeps);
    print(" down_ms=");
    print_u32(static_cast<std::uint32_t>(r.down_us / 1000u));
    print(" ready=");
    print(s.ready ? "1" : "0");
    print_link(s);
    print(" session=");
    print(node.session().in_session() ? "1" : "0");
    print(" sent=");
    print_u32(s.counters.tx_sent);
    print("\n");
    r.down_us = 0;
  }
  return now - r.t0_us >= std::uint64_t{uplink_run_seconds()} * 1000000u;
}

void uplink_run_report(const Node& node, SelfCheck& checks) {
  const Run& r = g_run;
  const NodeCounters& c = node.counters();
  const SessionNodeCounters& sc = node.session().counters();
  const LinkStatus s = hal::uplink_status();
  print("uplink-run: summary sweeps=");
  print_u32(c.sweeps);
  print(" messages=");
  print_u32(c.messages);
  print(" heartbeats=");
  print_u32(c.heartbeats);
  print(" send_failures=");
  print_u32(c.send_failures);
  print(" queue_full=");
  print_u32(c.queue_full);
  print(" not_sent=");
  print_u32(c.not_sent);
  print(" datagrams_in=");
  print_u32(c.datagrams_in);
  print(" datagrams_refused=");
  print_u32(c.datagrams_refused);
  print(" challenges=");
  print_u32(sc.challenges);
  print(" sessions=");
  print_u32(sc.sessions);
  print(" max_step_us=");
  print_u32(static_cast<std::uint32_t>(r.max_step_us));
  print("\nuplink-run: rate up_s=");
  print_u32(r.seconds_up);
  print(" up_sweeps=");
  print_u32(r.sweeps_up);
  print(" down_s=");
  print_u32(r.seconds_down);
  print(" down_sweeps=");
  print_u32(r.sweeps_down);
  print(" empty_s=");
  print_u32(r.empty_seconds);
  print("\nuplink-run: link");
  print_link(s);
  const LinkCounters& k = s.counters;
  const struct {
    const char* name;
    std::uint32_t v;
  } counters[] = {{"tx_sent", k.tx_sent},         {"tx_failed", k.tx_failed},   {"tx_flushed", k.tx_flushed},
                  {"tx_expired", k.tx_expired},   {"tx_queue_full", k.tx_queue_full},
                  {"tx_refused_down", k.tx_refused_down}, {"rx_datagrams", k.rx_datagrams},
                  {"link_ups", k.link_ups},       {"link_downs", k.link_downs}, {"timeouts", k.timeouts},
                  {"errors", k.errors},           {"busy", k.busy},             {"reboots", k.reboots},
                  {"disconnects", k.disconnects}, {"join_failures", k.join_failures},
                  {"prompts_lost", k.prompts_lost}, {"resets", k.resets},     {"garbled_lines", k.garbled_lines}};
  for (const auto& x : counters) {
    print(" ");
    print(x.name);
    print("=");
    print_u32(x.v);
  }
  print("\n");
  // Behaviour, not timing: QEMU's clock follows the host's scheduling, so the rates above are
  // measurements. That the run reached its planned end, monitoring, with sweeps in every second
  // and the session opened through the uplink's receive path, is what is checked.
  checks.expect(node.uplink_started(), "uplink-run: the uplink started with the bundle's Wi-Fi settings");
  checks.expect(r.saw_monitor && node.mode() == NodeMode::kMonitor, "uplink-run: the node monitored to the end");
  checks.expect(c.alarm_sweeps > 0, "uplink-run: the target raised the alarm");
  checks.expect(r.empty_seconds == 0, "uplink-run: sweeps in every second, link up or down");
  checks.expect(sc.challenges > 0 && sc.sessions > 0, "uplink-run: sessions opened through the uplink's receive path");
}

}  // namespace lxg::fw
