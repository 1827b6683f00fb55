// Simulated HAL for the host build: see hal/host/sim_hal.h for the model.
#include "hal/host/sim_hal.h"

#include <algorithm>
#include <cstring>
#include <deque>

#include "hal/clock.h"
#include "hal/console.h"
#include "hal/epoch.h"
#include "hal/eth.h"
#include "hal/image.h"
#include "hal/power.h"
#include "hal/uplink.h"
#include "hal/watchdog.h"
#include "lxguard/base/limits.h"

namespace hal {
namespace {

struct InputEvent {
  std::uint64_t t_us;
  bool asserted;
};

// The whole simulated node. One instance: the HAL is a set of free functions, like the
// hardware it stands for.
struct SimState {
  std::uint64_t now_us = 0;      // world time
  std::uint64_t boot_at_us = 0;  // world time of the last boot: the node's clock counts from it
  std::uint64_t awake_us = 0;  // time not spent in standby: what the watchdog counts
  std::uint32_t reboots = 0;

  bool eth_started = false;
  EthConfig eth_config{};
  EthStats eth_stats{};
  bool eth_link = true;
  std::deque<std::vector<std::uint8_t>> rx_ring;

  bool lidar_on = false;
  std::uint64_t lidar_on_at_us = 0;
  std::uint32_t lidar_switches = 0;
  bool train = false;
  std::vector<InputEvent> events;  // sorted by time, insertion order kept for equal times
  std::uint32_t standbys = 0;
  std::uint64_t standby_us = 0;

  bool uplink_up = true;
  std::size_t uplink_limit = SIZE_MAX;
  std::vector<sim::SentMessage> sent;
  bool uplink_started = false;
  UplinkSettings uplink_settings{};
  std::uint32_t uplink_polls = 0;
  std::deque<std::vector<std::uint8_t>> uplink_rx;
  lxg::LinkCounters uplink_counters{};

  std::string console;

  bool wdt_running = false;
  bool wdt_expired = false;
  std::uint64_t wdt_timeout_us = 0;
  std::uint64_t wdt_last_feed_awake_us = 0;
  std::uint32_t wdt_feeds = 0;

  // Survive reboot():
  std::uint32_t nv_epoch = 0;
  bool nv_epoch_valid = false;
  bool nv_epoch_fails = false;
  std::vector<std::uint8_t> image;
  std::vector<std::uint8_t> bundle;

  std::uint32_t epoch = 0;  // this boot's, once advanced
};

SimState& sim_state() {
  static SimState state;
  return state;
}

void check_watchdog(SimState& s) {
  if (s.wdt_running && s.awake_us - s.wdt_last_feed_awake_us > s.wdt_timeout_us) s.wdt_expired = true;
}

// Moves time to `target_us`, applying due input events. In standby the watchdog is paused.
void run_until(SimState& s, std::uint64_t target_us, bool asleep) {
  const std::uint64_t step = target_us - s.now_us;
  s.now_us = target_us;
  if (!asleep) s.awake_us += step;
  std::size_t due = 0;
  while (due < s.events.size() && s.events[due].t_us <= s.now_us) s.train = s.events[due++].asserted;
  s.events.erase(s.events.begin(), s.events.begin() + static_cast<std::ptrdiff_t>(due));
  check_watchdog(s);
}

bool is_broadcast(const std::uint8_t* mac) {
  for (int i = 0; i < 6; ++i)
    if (mac[i] != 0xFF) return false;
  return true;
}

}  // namespace

// --- eth.h ----------------------------------------------------------------------------------
Status eth_init(const EthConfig& config) {
  SimState& s = sim_state();
  if (s.eth_started) return Status(StatusCode::kFailedPrecondition, "eth: already initialised");
  const bool all_zero = std::all_of(config.mac, config.mac + 6, [](std::uint8_t b) { return b == 0; });
  if ((config.mac[0] & 1u) != 0 || all_zero)
    return Status(StatusCode::kInvalidArgument, "eth: node MAC must be a non-zero unicast address");
  s.eth_config = config;
  s.eth_stats = EthStats{};
  s.eth_started = true;
  return Status::ok();
}

Status eth_receive(MutableByteSpan buf, std::size_t* len) {
  SimState& s = sim_state();
  if (len == nullptr) return Status(StatusCode::kInvalidArgument, "eth: len is null");
  *len = 0;
  if (!s.eth_started) return Status(StatusCode::kFailedPrecondition, "eth: not initialised");
  if (s.rx_ring.empty()) return Status(StatusCode::kUnavailable, "eth: no frame waiting");
  std::vector<std::uint8_t> frame = std::move(s.rx_ring.front());
  s.rx_ring.pop_front();
  *len = frame.size();
  if (frame.size() > buf.size()) {
    ++s.eth_stats.rx_truncated;
    return Status(StatusCode::kResourceExhausted, "eth: frame longer than the receive buffer, dropped");
  }
  std::memcpy(buf.data(), frame.data(), frame.size());
  ++s.eth_stats.rx_frames;
  return Status::ok();
}

bool eth_link_up() { return sim_state().eth_link; }

EthStats eth_stats() { return sim_state().eth_stats; }

// --- uplink.h -------------------------------------------------------------------------------
Status uplink_send(ByteSpan message) {
  SimState& s = sim_state();
  if (message.empty() || message.size() > kMaxUplinkBytes)
    return Status(StatusCode::kInvalidArgument, "uplink: message empty or longer than kMaxUplinkBytes");
  if (!s.uplink_up) {
    ++s.uplink_counters.tx_refused_down;
    return Status(StatusCode::kUnavailable, "uplink: link down");
  }
  if (s.sent.size() >= s.uplink_limit) {
    ++s.uplink_counters.tx_queue_full;
    return Status(StatusCode::kResourceExhausted, "uplink: transmit queue full");
  }
  s.sent.push_back(sim::SentMessage{s.now_us, std::vector<std::uint8_t>(message.begin(), message.end())});
  ++s.uplink_counters.tx_sent;
  return Status::ok();
}

bool uplink_ready() { return sim_state().uplink_up; }

// The simulated link needs no bring-up: uplink_init checks and records the settings, and the
// link's state is whatever the test set with set_uplink_up.
Status uplink_init(const UplinkSettings& settings) {
  SimState& s = sim_state();
  if (std::memchr(settings.ssid, '\0', sizeof settings.ssid) == nullptr || settings.ssid[0] == '\0')
    return Status(StatusCode::kInvalidArgument, "uplink: ssid empty or longer than 32 bytes");
  if (std::memchr(settings.passphrase, '\0', sizeof settings.passphrase) == nullptr)
    return Status(StatusCode::kInvalidArgument, "uplink: passphrase longer than 64 bytes");
  if (settings.train_ip == 0 || settings.train_port == 0 || settings.local_port == 0)
    return Status(StatusCode::kInvalidArgument, "uplink: train_ip or a port is 0");
  s.uplink_settings = settings;
  s.uplink_started = true;
  return Status::ok();
}

void uplink_poll() { ++sim_state().uplink_polls; }

Status uplink_receive(MutableByteSpan buf, std::size_t* len) {
  SimState& s = sim_state();
  if (len == nullptr) return Status(StatusCode::kInvalidArgument, "uplink: len is null");
  *len = 0;
  if (s.uplink_rx.empty()) return Status(StatusCode::kUnavailable, "uplink: no datagram waiting");
  std::vector<std::uint8_t> d = std::move(s.uplink_rx.front());
  s.uplink_rx.pop_front();
  *len = d.size();
  if (d.size() > buf.size()) return Status(StatusCode::kResourceExhausted, "uplink: datagram longer than the buffer, dropped");
  std::memcpy(buf.data(), d.data(), d.size());
  return Status::ok();
}

lxg::LinkStatus uplink_status() {
  const SimState& s = sim_state();
  lxg::LinkStatus st;
  st.state = !s.uplink_started ? lxg::LinkState::kOff : s.uplink_up ? lxg::LinkState::kReady : lxg::LinkState::kJoining;
  st.ready = s.uplink_up;
  st.counters = s.uplink_counters;
  return st;
}

// --- power.h --------------------------------------------------------------------------------
Status power_lidar(bool on) {
  SimState& s = sim_state();
  if (s.lidar_on != on) {
    ++s.lidar_switches;
    if (on) s.lidar_on_at_us = s.now_us;
  }
  s.lidar_on = on;
  return Status::ok();
}

bool power_lidar_is_on() { return sim_state().lidar_on; }

bool power_train_approach() { return sim_state().train; }

Status power_standby_until_wake(std::uint64_t wake_at_us, WakeReason* reason) {
  SimState& s = sim_state();
  if (reason == nullptr) return Status(StatusCode::kInvalidArgument, "power: reason is null");
  if (s.lidar_on) return Status(StatusCode::kFailedPrecondition, "power: lidar still powered, not entering standby");
  if (s.train) {
    *reason = WakeReason::kTrainApproach;
    return Status::ok();
  }
  if (s.now_us - s.boot_at_us >= wake_at_us) {
    *reason = WakeReason::kDeadline;
    return Status::ok();
  }
  // The input is low now (due events are applied), so the first event that asserts it is the
  // rising edge that wakes the node. (Events are in world time, the deadline in node time.)
  wake_at_us += s.boot_at_us;
  std::uint64_t target = wake_at_us;
  bool edge = false;
  for (const InputEvent& e : s.events) {
    if (e.t_us > wake_at_us) break;
    if (e.asserted) {
      target = e.t_us;
      edge = true;
      break;
    }
  }
  ++s.standbys;
  s.standby_us += target - s.now_us;
  run_until(s, target, /*asleep=*/true);
  // The edge wakes the node even if the input dropped again at the same instant: the PIO
  // latches edges, so a pulse is never lost.
  *reason = edge ? WakeReason::kTrainApproach : WakeReason::kDeadline;
  return Status::ok();
}

std::uint32_t power_standby_late_us() { return 0; }

// --- clock.h --------------------------------------------------------------------------------
std::uint64_t clock_now_us() { return sim_state().now_us - sim_state().boot_at_us; }

void clock_delay_us(std::uint32_t us) { sim::advance_us(us); }

// --- console.h ------------------------------------------------------------------------------
void console_write(const char* text, std::size_t len) { sim_state().console.append(text, len); }

// --- watchdog.h -----------------------------------------------------------------------------
Status watchdog_start(std::uint32_t timeout_ms) {
  SimState& s = sim_state();
  if (timeout_ms == 0 || timeout_ms > kWatchdogMaxTimeoutMs)
    return Status(StatusCode::kInvalidArgument, "watchdog: timeout outside 1..kWatchdogMaxTimeoutMs");
  if (s.wdt_running) return Status(StatusCode::kFailedPrecondition, "watchdog: already started (mode is write-once)");
  s.wdt_running = true;
  s.wdt_timeout_us = std::uint64_t{timeout_ms} * 1000u;
  s.wdt_last_feed_awake_us = s.awake_us;
  return Status::ok();
}

void watchdog_feed() {
  SimState& s = sim_state();
  ++s.wdt_feeds;
  s.wdt_last_feed_awake_us = s.awake_us;
}

// --- epoch.h --------------------------------------------------------------------------------
Status boot_epoch_advance(BootEpoch* out) {
  SimState& s = sim_state();
  if (out == nullptr) return Status(StatusCode::kInvalidArgument, "epoch: out is null");
  *out = BootEpoch{};
  out->store = "simulated backup store (hal/host/sim_hal.h)";
  if (s.epoch != 0) {
    out->value = s.epoch;
    return Status(StatusCode::kFailedPrecondition, "epoch: already advanced in this boot");
  }
  const bool restarted = !s.nv_epoch_valid;
  const std::uint32_t last = restarted ? 0 : s.nv_epoch;
  if (last == UINT32_MAX) return Status(StatusCode::kResourceExhausted, "epoch: exhausted (2^32 - 1 boots)");
  if (s.nv_epoch_fails) return Status(StatusCode::kDataLoss, "epoch: the store did not read back");
  s.nv_epoch = last + 1;
  s.nv_epoch_valid = true;
  s.epoch = s.nv_epoch;
  out->value = s.epoch;
  out->restarted = restarted;
  return Status::ok();
}

std::uint32_t boot_epoch() { return sim_state().epoch; }

// --- image.h --------------------------------------------------------------------------------
ByteSpan image_bound_part() {
  const SimState& s = sim_state();
  return ByteSpan(s.image.data(), s.image.size());
}

const char* image_board() { return "host"; }

ByteSpan bundle_slot() {
  const SimState& s = sim_state();
  return ByteSpan(s.bundle.data(), s.bundle.size());
}

// --- sim_hal.h ------------------------------------------------------------------------------
namespace sim {

void reset() { sim_state() = SimState{}; }

void reboot() {
  SimState& s = sim_state();
  SimState next;
  next.now_us = s.now_us;
  next.boot_at_us = s.now_us;
  next.reboots = s.reboots + 1;
  next.train = s.train;
  next.events = std::move(s.events);
  next.uplink_up = s.uplink_up;
  next.uplink_limit = s.uplink_limit;
  next.sent = std::move(s.sent);
  next.console = std::move(s.console);
  next.eth_link = s.eth_link;
  next.nv_epoch = s.nv_epoch;
  next.nv_epoch_valid = s.nv_epoch_valid;
  next.nv_epoch_fails = s.nv_epoch_fails;
  next.image = std::move(s.image);
  next.bundle = std::move(s.bundle);
  s = std::move(next);
}

std::uint32_t reboot_count() { return sim_state().reboots; }
std::uint64_t world_us() { return sim_state().now_us; }
std::uint64_t lidar_on_since_us() { return sim_state().lidar_on_at_us; }

void set_epoch_store(std::uint32_t epoch, bool valid) {
  sim_state().nv_epoch = epoch;
  sim_state().nv_epoch_valid = valid;
}
std::uint32_t epoch_store() { return sim_state().nv_epoch; }
bool epoch_store_valid() { return sim_state().nv_epoch_valid; }
void set_epoch_store_fails(bool fails) { sim_state().nv_epoch_fails = fails; }

void set_image(ByteSpan image) { sim_state().image.assign(image.begin(), image.end()); }
void set_bundle(ByteSpan slot) { sim_state().bundle.assign(slot.begin(), slot.end()); }

InjectResult inject_frame(ByteSpan frame) {
  SimState& s = sim_state();
  if (!s.eth_started) return InjectResult::kNotStarted;
  if (frame.size() < kEthHeaderBytes) {
    ++s.eth_stats.rx_runt;
    return InjectResult::kRunt;
  }
  if (frame.size() > lxg::kMaxFrameBytes) {
    ++s.eth_stats.rx_oversize;
    return InjectResult::kOversize;
  }
  const std::uint8_t* dst = frame.data();
  const bool for_us = std::equal(dst, dst + 6, s.eth_config.mac) || is_broadcast(dst);
  if (!for_us && !s.eth_config.promiscuous) return InjectResult::kFiltered;
  if (s.rx_ring.size() >= kRxRingFrames) {
    ++s.eth_stats.rx_overrun;
    return InjectResult::kRingFull;
  }
  std::vector<std::uint8_t> bytes(frame.begin(), frame.end());
  if (bytes.size() < kMinFrameBytes) bytes.resize(kMinFrameBytes, 0);
  s.rx_ring.push_back(std::move(bytes));
  return InjectResult::kQueued;
}

std::size_t eth_pending() { return sim_state().rx_ring.size(); }

void set_eth_link(bool up) { sim_state().eth_link = up; }

void advance_us(std::uint64_t us) {
  SimState& s = sim_state();
  run_until(s, s.now_us + us, /*asleep=*/false);
}

void set_train_approach(bool asserted) { sim_state().train = asserted; }

void schedule_train_approach(std::uint64_t at_us, bool asserted) {
  SimState& s = sim_state();
  if (at_us <= s.now_us) {
    s.train = asserted;
    return;
  }
  const auto later = std::upper_bound(s.events.begin(), s.events.end(), at_us,
                                      [](std::uint64_t t, const InputEvent& e) { return t < e.t_us; });
  s.events.insert(later, InputEvent{at_us, asserted});
}

std::uint32_t lidar_switch_count() { return sim_state().lidar_switches; }
std::uint32_t standby_count() { return sim_state().standbys; }
std::uint64_t standby_total_us() { return sim_state().standby_us; }

const std::vector<SentMessage>& uplink_sent() { return sim_state().sent; }
void clear_uplink_sent() { sim_state().sent.clear(); }
void set_uplink_up(bool up) { sim_state().uplink_up = up; }
void set_uplink_queue_limit(std::size_t messages) { sim_state().uplink_limit = messages; }
bool inject_uplink_datagram(ByteSpan datagram) {
  SimState& s = sim_state();
  if (datagram.empty() || datagram.size() > kMaxUplinkBytes || s.uplink_rx.size() >= kUplinkRxQueue) {
    ++s.uplink_counters.rx_dropped;
    return false;
  }
  s.uplink_rx.emplace_back(datagram.begin(), datagram.end());
  ++s.uplink_counters.rx_datagrams;
  return true;
}
const UplinkSettings* uplink_settings() { return sim_state().uplink_started ? &sim_state().uplink_settings : nullptr; }
std::uint32_t uplink_poll_count() { return sim_state().uplink_polls; }

const std::string& console_output() { return sim_state().console; }
void clear_console() { sim_state().console.clear(); }

bool watchdog_running() { return sim_state().wdt_running; }
bool watchdog_expired() { return sim_state().wdt_expired; }
std::uint32_t watchdog_feed_count() { return sim_state().wdt_feeds; }

}  // namespace sim
}  // namespace hal
