#include "lxguard/app/node.h"

#include <cstring>

#include "hal/clock.h"
#include "hal/console.h"
#include "hal/epoch.h"
#include "hal/image.h"
#include "hal/power.h"
#include "hal/uplink.h"
#include "hal/watchdog.h"
#include "lxguard/base/fixed.h"
#include "lxguard/base/version.h"

namespace lxg {

// Every way the node changes mode, one reason each (node.h). The switch in transitions() and
// handle_report() decides when; go() looks the move up here, so the table is the whole story.
enum class Node::Why : std::uint8_t {
  kApproach,
  kFirstSweepNoModel,
  kFirstSweepModel,
  kModelLearned,
  kModelMatches,
  kCrossingClear,
  kLidarSilentIdle,
};

namespace {

// The head every console event line shares: {"node":"<kind>","t_node_us":T
void event_head(JsonWriter& w, const char* kind, std::uint64_t t_node_us) {
  w.raw("{");
  w.key("node", true);
  w.string(kind);
  w.key("t_node_us");
  w.u64(t_node_us);
}

struct Transition {
  NodeMode from;  // kBoot here: from any awake mode (WARMUP .. MONITOR)
  NodeMode to;
  const char* reason;
};

constexpr Transition kTransitions[] = {
    {NodeMode::kStandby, NodeMode::kWarmup, "the train-approach input is asserted"},
    {NodeMode::kWarmup, NodeMode::kCalibrate, "first fully seen sweep; the bundle holds no model: learning it"},
    {NodeMode::kWarmup, NodeMode::kCheck, "first fully seen sweep; checking the model against the scene"},
    {NodeMode::kCalibrate, NodeMode::kMonitor, "the model is learned and passed its self-checks"},
    {NodeMode::kCheck, NodeMode::kMonitor, "the scene matches the model"},
    {NodeMode::kMonitor, NodeMode::kStandby,
     "the approach input is low and every sweep was clear for the hold time"},
    {NodeMode::kBoot, NodeMode::kStandby,
     "the lidar is silent, the approach input low for the hold time, no alarm raised: lidar off"},
};

// The fault the node reports when several hold: what makes everything else moot comes first.
constexpr FaultCode kFaultPriority[] = {
    FaultCode::kBundle,       FaultCode::kConfig,         FaultCode::kBackground,
    FaultCode::kLidarLink,    FaultCode::kLidarSilent,    FaultCode::kLidarMalformed,
    FaultCode::kOverload,     FaultCode::kFovCoverage,    FaultCode::kSceneMismatch,
    FaultCode::kInternal,     FaultCode::kUplinkDown,
};
static_assert(sizeof kFaultPriority / sizeof kFaultPriority[0] == kFaultCodeCount - 1,
              "every fault code has a priority");

// Faults that mean the node is not seeing the crossing (all but the uplink's).
bool blinds(FaultCode f) { return f != FaultCode::kNone && f != FaultCode::kUplinkDown; }

bool awake(NodeMode m) { return m != NodeMode::kBoot && m != NodeMode::kStandby; }

std::size_t index(FaultCode f) { return static_cast<std::size_t>(f); }

}  // namespace

const char* node_mode_name(NodeMode m) {
  switch (m) {
    case NodeMode::kBoot: return "boot";
    case NodeMode::kStandby: return "standby";
    case NodeMode::kWarmup: return "warmup";
    case NodeMode::kCalibrate: return "calibrate";
    case NodeMode::kCheck: return "check";
    case NodeMode::kMonitor: return "monitor";
  }
  return "unknown";
}

// --- Reported state ---------------------------------------------------------------------------

FaultCode Node::fault() const {
  for (FaultCode f : kFaultPriority)
    if (faults_[index(f)].on) return f;
  return FaultCode::kNone;
}

const char* Node::fault_reason() const {
  const FaultCode f = fault();
  return f == FaultCode::kNone ? "" : faults_[index(f)].reason;
}

NodeState Node::state() const {
  if (fault() != FaultCode::kNone) return NodeState::kFault;
  switch (mode_) {
    case NodeMode::kWarmup: return NodeState::kWarmup;
    case NodeMode::kCalibrate:
    case NodeMode::kCheck: return NodeState::kCalibrating;
    case NodeMode::kMonitor: return NodeState::kMonitor;
    case NodeMode::kBoot:
    case NodeMode::kStandby: break;
  }
  return NodeState::kStandby;
}

// --- Console ----------------------------------------------------------------------------------

void Node::print_line(const JsonWriter& w) {
  hal::console_write(w.c_str(), w.size());
  hal::console_write("\n", 1);
}

// --- Faults -----------------------------------------------------------------------------------

void Node::raise(FaultCode f, const char* reason, std::uint64_t after_us) {
  FaultSlot& slot = faults_[index(f)];
  slot.clear_after_send = false;
  if (slot.on && slot.reason == reason) return;
  if (!slot.on) ++counters_.faults_raised;
  slot.on = true;
  slot.reason = reason;
  if (blinds(f)) have_clear_since_ = false;
  const std::uint64_t now = hal::clock_now_us();
  JsonWriter w(event_, sizeof event_);
  event_head(w, "fault", now);
  w.key("fault");
  w.string(fault_code_name(f));
  w.key("reason");
  w.string(reason);
  if (after_us != 0) {
    w.key("after_us");
    w.u64(after_us);
  }
  w.key("mode");
  w.string(node_mode_name(mode_));
  w.key("state");
  w.string(node_state_name(state()));
  w.raw("}");
  print_line(w);
}

void Node::clear(FaultCode f) {
  FaultSlot& slot = faults_[index(f)];
  if (!slot.on) return;
  slot = FaultSlot{};
  JsonWriter w(event_, sizeof event_);
  event_head(w, "fault_cleared", hal::clock_now_us());
  w.key("fault");
  w.string(fault_code_name(f));
  w.key("mode");
  w.string(node_mode_name(mode_));
  w.key("state");
  w.string(node_state_name(state()));
  w.raw("}");
  print_line(w);
}

// The Pipeline's verdict on the last sweep replaces the one before.
void Node::set_sweep_fault(FaultCode f, const char* reason) {
  if (sweep_fault_ != FaultCode::kNone && sweep_fault_ != f) clear(sweep_fault_);
  sweep_fault_ = f;
  if (f != FaultCode::kNone) raise(f, reason);
}

// --- Boot -------------------------------------------------------------------------------------

void Node::boot(const NodeParams& params) {
  params_ = params;
  mode_ = NodeMode::kBoot;
  hal::power_lidar(false).ignore();  // (off after reset anyway)

  // The bundle: who the node is (key, node id), its config and its model.
  BundleParts parts;
  const BundleCheck bundle = check_bundle(hal::bundle_slot(), hal::image_bound_part(), hal::image_board(), &parts);
  Status site = bundle.status;
  FaultCode site_fault = FaultCode::kBundle;
  if (site.is_ok()) {
    site_fault = FaultCode::kConfig;
    Config cfg;
    site = decode_config_blob(parts.config_blob, &cfg);
    if (site.is_ok() && cfg.node.id != parts.node_id)
      site = Status(StatusCode::kInvalidArgument, "bundle: the config's node.id is not the bundle's node id");
    if (site.is_ok() && parts.wifi.ssid[0] != '\0' &&
        (cfg.uplink.dest_ip != parts.wifi.train_ip || cfg.uplink.port != parts.wifi.train_port))
      site = Status(StatusCode::kInvalidArgument, "bundle: the config's uplink.dest_ip/port are not the bundle's train address");
    PipelineSettings settings;
    if (site.is_ok()) site = pipeline_settings(cfg, &settings);
    if (site.is_ok()) site = pipeline_.configure(settings);
    // The range-gate scene measure needs every CR point of a sweep, which the Pipeline's front
    // end filters in place: measured as they pass (scene_check.h).
    pipeline_.set_cr_points_observer(&Node::on_cr_points, this);
    if (site.is_ok()) {
      config_ = cfg;
      heartbeat_us_ = std::uint64_t{cfg.uplink.heartbeat_ms} * 1000u;
      if (!parts.calibration.empty()) {
        site_fault = FaultCode::kBackground;
        site = pipeline_.load_calibration(parts.calibration);
        has_stored_model_ = site.is_ok();
      }
    }
  }
  bundle_ok_ = site.is_ok();

  // The epoch, before anything is sent under it.
  hal::BootEpoch be;
  const Status epoch = hal::boot_epoch_advance(&be);
  epoch_ = epoch.is_ok() ? be.value : 0;
  if (bundle.identity.is_ok() && epoch_ != 0) {
    const std::uint32_t hb_ms = static_cast<std::uint32_t>(heartbeat_us_ / 1000u);
    // The next key goes in first, so that the current one is the newest: no-session heartbeats
    // go out under it (session.h), and every train holds the current key.
    std::uint8_t jitter[4];
    store_le32(jitter, static_cast<std::uint32_t>(hal::clock_now_us()));
    const bool two = !parts.next_key.empty();
    can_send_ = session_
                    .init(parts.node_id, epoch_, two ? parts.next_key_id : parts.key_id,
                          two ? parts.next_key : parts.key, ByteSpan(jitter, sizeof jitter), hb_ms)
                    .is_ok() &&
                (!two || session_.install_key(parts.key_id, parts.key).is_ok());
  }
  if (can_send_) start_uplink(parts.wifi);
  else uplink_why_ = "uplink: not started (no key, or no boot epoch)";

  const Status watchdog = hal::watchdog_start(params_.watchdog_timeout_ms);
  watchdog_on_ = watchdog.is_ok();
  const Status eth = hal::eth_init(params_.eth);
  eth_started_ = eth.is_ok();

  const std::uint64_t now = hal::clock_now_us();
  JsonWriter w(event_, sizeof event_);
  event_head(w, "boot", now);
  w.key("version");
  w.string(kVersion);
  w.key("board");
  w.string(hal::image_board());
  w.key("node_id");
  w.u64(bundle.identity.is_ok() ? parts.node_id : 0);
  w.key("epoch");
  w.u64(epoch_);
  w.key("epoch_restarted");
  w.boolean(be.restarted);
  w.key("epoch_store");
  w.string(epoch.is_ok() ? be.store : epoch.reason());
  w.key("watchdog");
  w.string(watchdog_on_ ? "on" : watchdog.reason());
  w.key("bundle");
  w.string(bundle_ok_ ? "ok" : site.reason());
  w.key("model");
  w.string(!bundle_ok_ ? "none" : has_stored_model_ ? "stored" : "none: calibrates on site");
  w.key("sends");
  w.boolean(can_send_);
  w.key("key_id");
  w.u64(bundle.identity.is_ok() ? parts.key_id : 0);
  w.key("next_key_id");
  w.u64(bundle.identity.is_ok() && !parts.next_key.empty() ? parts.next_key_id : 0);
  w.key("uplink");
  w.string(uplink_started_ ? "started" : uplink_why_);
  w.raw("}");
  print_line(w);

  mode_ = NodeMode::kStandby;
  mode_since_us_ = now;
  if (!bundle_ok_) raise(site_fault, site.reason());
  if (!epoch.is_ok()) raise(FaultCode::kInternal, epoch.reason());
  if (!eth_started_) raise(FaultCode::kLidarLink, eth.reason());
  if (!uplink_started_) raise(FaultCode::kUplinkDown, uplink_why_);
  // The heartbeat is due at once (none went out in this boot).
  last_message_us_ = now;
}

// --- The main loop ----------------------------------------------------------------------------

void Node::step() {
  if (mode_ == NodeMode::kBoot) return;  // boot() first
  poll_uplink();
  if (awake(mode_)) {
    poll_eth(hal::clock_now_us());
    check_lidar(hal::clock_now_us());
  }
  if (!uplink_started_) {
    // (raised at boot, for the whole boot: nothing will bring this uplink up)
  } else if (!hal::uplink_ready()) {
    raise(FaultCode::kUplinkDown, "uplink: down (not associated): messages are not delivered");
  } else if (faults_[index(FaultCode::kUplinkDown)].on) {
    faults_[index(FaultCode::kUplinkDown)].clear_after_send = true;  // said once it is back
  }
  transitions(hal::clock_now_us());
  heartbeat(hal::clock_now_us());
  feed_watchdog(hal::clock_now_us());
  if (mode_ == NodeMode::kStandby) standby(hal::clock_now_us());
}

// --- The uplink -------------------------------------------------------------------------------

// The uplink from the bundle's header alone (its identity part): a node whose config blob is
// bad still reaches the train and says so.
void Node::start_uplink(const BundleWifi& wifi) {
  if (wifi.ssid[0] == '\0') {
    uplink_why_ = "bundle: no Wi-Fi settings (wifi.ssid empty): the node cannot reach a train";
    return;
  }
  hal::UplinkSettings u;
  static_assert(sizeof u.ssid == sizeof wifi.ssid && sizeof u.passphrase == sizeof wifi.passphrase);
  std::memcpy(u.ssid, wifi.ssid, sizeof u.ssid);
  std::memcpy(u.passphrase, wifi.passphrase, sizeof u.passphrase);
  u.train_ip = wifi.train_ip;
  u.train_port = wifi.train_port;
  u.local_port = wifi.local_port;
  const Status st = hal::uplink_init(u);
  uplink_started_ = st.is_ok();
  uplink_why_ = st.is_ok() ? "" : st.reason();
}

// The link's work for this step, then the train's datagrams: challenges answered, confirms
// taken. Bounded: uplink_rx_per_step datagrams, each a few hundred thousand instructions at most
// (an answer's HKDF; the session rate-limits them).
void Node::poll_uplink() {
  if (!uplink_started_) return;
  hal::uplink_poll();
  for (std::uint32_t i = 0; i < params_.uplink_rx_per_step; ++i) {
    std::size_t len = 0;
    const Status s = hal::uplink_receive(MutableByteSpan(rx_, sizeof rx_), &len);
    if (s.code() == StatusCode::kUnavailable) return;  // nothing waiting
    ++counters_.datagrams_in;
    if (!s.is_ok()) {  // longer than any session frame: not the train's
      ++counters_.datagrams_refused;
      continue;
    }
    const auto reply = session_.on_datagram(ByteSpan(rx_, len), hal::clock_now_us(), MutableByteSpan(reply_, sizeof reply_));
    if (!reply.is_ok()) {
      ++counters_.datagrams_refused;
      continue;
    }
    if (*reply > 0) queue(ByteSpan(reply_, *reply));  // the answer to a challenge
  }
}

void Node::poll_eth(std::uint64_t) {
  if (!eth_started_) return;
  for (std::uint32_t i = 0; i < params_.frames_per_step; ++i) {
    std::size_t len = 0;
    const Status s = hal::eth_receive(MutableByteSpan(frame_, sizeof frame_), &len);
    if (s.code() == StatusCode::kUnavailable) return;  // nothing waiting
    if (!s.is_ok()) {
      ++counters_.eth_errors;
      if (s.code() == StatusCode::kFailedPrecondition) return;
      continue;
    }
    const NetCounters& net = pipeline_.net_counters();
    const std::uint32_t datagrams = net.data_datagrams + net.position_datagrams;
    const FrameReport* r = pipeline_.on_ethernet_frame(ByteSpan(frame_, len));
    const std::uint64_t now = hal::clock_now_us();
    if (net.data_datagrams + net.position_datagrams != datagrams) {
      last_datagram_us_ = now;
      lidar_spoke_ = true;
    }
    const std::uint32_t decoded = pipeline_.sweep().counters().data_packets;
    if (decoded != packets_decoded_) {
      packets_decoded_ = decoded;
      last_decoded_us_ = now;
      lidar_decoded_ = true;
      flushed_ = false;
      clear(FaultCode::kLidarSilent);
      clear(FaultCode::kLidarMalformed);
    }
    if (r != nullptr) handle_report(*r, now);
  }
}

void Node::check_lidar(std::uint64_t now) {
  if (!hal::power_lidar_is_on()) return;
  const std::uint64_t on_for = now - lidar_on_us_;
  const bool grace = mode_ == NodeMode::kWarmup && on_for < std::uint64_t{params_.warmup_timeout_ms} * 1000u;
  if (eth_started_) {
    if (hal::eth_link_up()) {
      clear(FaultCode::kLidarLink);
    } else if (!grace) {
      raise(FaultCode::kLidarLink, "eth: no link to the lidar (cable, or the lidar's power)");
    }
  }
  if (lidar_spoke_ && !pipeline_.sweep().model_status().is_ok()) {
    raise(FaultCode::kLidarMalformed, pipeline_.sweep().model_status().reason());
    return;
  }
  if (!lidar_decoded_ && grace) return;  // spinning up
  const std::uint64_t silence = std::uint64_t{params_.lidar_silence_ms} * 1000u;
  const std::uint64_t quiet = lidar_decoded_ ? now - last_decoded_us_ : on_for;
  if (quiet < silence) return;
  if (lidar_spoke_ && now - last_datagram_us_ < silence) {
    raise(FaultCode::kLidarMalformed, "lidar: datagrams arrive but none decodes as VLP-16 data");
  } else {
    const bool first = !faults_[index(FaultCode::kLidarSilent)].on;
    raise(FaultCode::kLidarSilent,
          lidar_decoded_ ? "lidar: no packet within lidar_silence_ms" : "lidar: no data since power-on (warmup timeout)",
          quiet);
    if (first) counters_.last_silence_latency_us = quiet;
  }
  if (!flushed_) {  // the sweep being collected will not complete: report it as not fully seen
    flushed_ = true;
    if (const FrameReport* r = pipeline_.flush()) handle_report(*r, now);
  }
}

void Node::handle_report(const FrameReport& r, std::uint64_t now) {
  ++counters_.sweeps;
  last_frame_ = r.frame;
  JsonWriter w(line_, sizeof line_);
  write_frame_report_json(r, &w);
  print_line(w);

  alarm_ = r.alarm;
  if (r.alarm) ++counters_.alarm_sweeps;
  const bool seen = r.fault == FaultCode::kNone;
  const bool spinning_up = mode_ == NodeMode::kWarmup && !warmed_up_ &&
                           now - lidar_on_us_ < std::uint64_t{params_.warmup_timeout_ms} * 1000u;
  if (!spinning_up) set_sweep_fault(r.fault, r.fault_reason);
  if (seen) warmed_up_ = true;

  switch (mode_) {
    case NodeMode::kWarmup:
      if (!seen) break;
      go(pipeline_.has_background() ? Why::kFirstSweepModel : Why::kFirstSweepNoModel);
      if (mode_ == NodeMode::kCheck) check_model(r);
      break;
    case NodeMode::kCalibrate:
      if (pipeline_.has_background()) go(Why::kModelLearned);
      break;
    case NodeMode::kCheck: check_model(r); break;
    case NodeMode::kBoot:
    case NodeMode::kStandby:
    case NodeMode::kMonitor: break;
  }

  // The hold time to standby runs while the input is low and every sweep is seen clear.
  const bool clear_sweep = seen && r.alarm_status.state == AlarmState::kClear;
  if (clear_sweep && !hal::power_train_approach()) {
    if (!have_clear_since_) clear_since_us_ = now;
    have_clear_since_ = true;
  } else {
    have_clear_since_ = false;
  }

  if (!can_send_) return;
  if (!session_.in_session() || !uplink_started_) {
    ++counters_.not_sent;  // only the no-session heartbeats go out (heartbeat())
    return;
  }
  fill_alert(r, &alert_);
  alert_.state = state();
  alert_.fault = fault();
  send(alert_, now, false);
}

// While the stored model is checked: the range-gate measure of the frame's CR points, before the
// Pipeline's front end filters them (check_model uses it when the model has a gate). In WARMUP
// too: the first fully seen sweep is checked as it moves the node to CHECK, after its points
// went by (without it, that check read the measure of no sweep and failed a matching scene).
// A frame that filled the frame buffer comes in parts (pipeline.h): their measures add up.
void Node::on_cr_points(void* node, Span<const Point> cr_points, bool frame_start) {
  Node& n = *static_cast<Node*>(node);
  if (n.mode_ != NodeMode::kCheck && n.mode_ != NodeMode::kWarmup) return;
  const SceneMatch part = n.pipeline_.has_background() ? scene_match_range(n.pipeline_.range_gate(), cr_points) : SceneMatch{};
  if (frame_start) n.range_scene_ = part;
  else n.range_scene_ += part;
}

void Node::check_model(const FrameReport& r) {
  if (r.fault != FaultCode::kNone) {  // a sweep not fully seen proves nothing either way
    check_passed_ = 0;
    return;
  }
  scene_ = scene_match(pipeline_, range_scene_);
  if (scene_.matches(params_.check_min_pct)) {
    clear(FaultCode::kSceneMismatch);
    if (++check_passed_ >= params_.check_sweeps) go(Why::kModelMatches);
    return;
  }
  check_passed_ = 0;
  const bool little = scene_.expected < (scene_.by_range ? kSceneMinPoints : kSceneMinPixels);
  raise(FaultCode::kSceneMismatch,
        little ? "model check: the sweep shows too little of the model's scene (sensor moved?)"
               : "model check: the scene no longer matches the model (sensor moved, or another site's model)",
        scene_.pct());
}

void Node::transitions(std::uint64_t now) {
  const bool approach = hal::power_train_approach();
  if (approach) {
    have_idle_since_ = false;
    have_clear_since_ = false;
  } else if (!have_idle_since_) {
    have_idle_since_ = true;
    idle_since_us_ = now;
  }
  const std::uint64_t hold = std::uint64_t{params_.standby_hold_ms} * 1000u;
  switch (mode_) {
    case NodeMode::kStandby:
      if (approach && bundle_ok_) go(Why::kApproach);
      return;
    case NodeMode::kMonitor: {
      bool blind = false;
      for (FaultCode f : kFaultPriority) blind = blind || (blinds(f) && faults_[index(f)].on);
      if (!blind && have_clear_since_ && now - clear_since_us_ >= hold) {
        go(Why::kCrossingClear);
        return;
      }
      break;
    }
    case NodeMode::kBoot:
    case NodeMode::kWarmup:
    case NodeMode::kCalibrate:
    case NodeMode::kCheck: break;
  }
  if (awake(mode_) && faults_[index(FaultCode::kLidarSilent)].on && have_idle_since_ &&
      now - idle_since_us_ >= hold && !alarm_)
    go(Why::kLidarSilentIdle);
}

void Node::go(Why why) {
  const Transition& t = kTransitions[static_cast<std::size_t>(why)];
  const bool allowed = t.from == NodeMode::kBoot ? awake(mode_) : t.from == mode_;
  if (!allowed) return;  // (the callers' guards make this unreachable)
  const NodeMode from = mode_;
  mode_ = t.to;
  mode_since_us_ = hal::clock_now_us();
  ++counters_.mode_changes;
  enter(t.to);
  JsonWriter w(event_, sizeof event_);
  event_head(w, "mode", mode_since_us_);
  w.key("from");
  w.string(node_mode_name(from));
  w.key("to");
  w.string(node_mode_name(t.to));
  w.key("reason");
  w.string(t.reason);
  w.key("state");
  w.string(node_state_name(state()));
  w.raw("}");
  print_line(w);
}

void Node::enter(NodeMode m) {
  switch (m) {
    case NodeMode::kStandby:
      hal::power_lidar(false).ignore();
      // What the lidar's faults said is moot with it off; the next warmup finds out again.
      for (FaultCode f : {FaultCode::kLidarLink, FaultCode::kLidarSilent, FaultCode::kLidarMalformed})
        if (eth_started_ || f != FaultCode::kLidarLink) clear(f);
      set_sweep_fault(FaultCode::kNone, "");
      clear(FaultCode::kSceneMismatch);
      have_clear_since_ = false;
      return;
    case NodeMode::kWarmup:
      if (!eth_started_) {  // the driver may come up now (a PHY that was not ready at boot)
        const Status eth = hal::eth_init(params_.eth);
        eth_started_ = eth.is_ok();
        if (eth_started_) clear(FaultCode::kLidarLink);
      }
      if (!first_session_) pipeline_.restart_stream();
      first_session_ = false;
      hal::power_lidar(true).ignore();
      lidar_on_us_ = hal::clock_now_us();
      lidar_spoke_ = lidar_decoded_ = flushed_ = warmed_up_ = false;
      return;
    case NodeMode::kCheck: check_passed_ = 0; return;
    case NodeMode::kMonitor: have_clear_since_ = false; return;
    case NodeMode::kBoot:
    case NodeMode::kCalibrate: return;
  }
}

// --- Messages and the watchdog ----------------------------------------------------------------

void Node::send(Alert& a, std::uint64_t now, bool is_heartbeat) {
  a.watchdog_off = !watchdog_on_;
  a.link = link_report();
  const auto n = session_.send(a, now, MutableByteSpan(message_, sizeof message_));
  if (!n.is_ok()) {
    raise(FaultCode::kInternal, n.status().reason());
    return;
  }
  ++counters_.messages;
  if (is_heartbeat) ++counters_.heartbeats;
  last_message_us_ = now;
  if (!uplink_started_) return;  // nowhere to send it: uplink_down says so (since boot)
  if (queue(ByteSpan(message_, *n)) && faults_[index(FaultCode::kUplinkDown)].clear_after_send)
    clear(FaultCode::kUplinkDown);
}

// The uplink's state for the message (message.h bytes 40..47): what the train learns of an
// outage once it hears the node again. Lost: refused here (down, queue full), plus what the
// driver lost after taking it.
AlertLink Node::link_report() const {
  AlertLink l;
  if (!uplink_started_) return l;  // kOff
  const LinkStatus st = hal::uplink_status();
  l.state = st.state;
  l.reason = st.reason;
  l.drops = st.counters.link_downs > 0xFFFFu ? std::uint16_t{0xFFFFu} : static_cast<std::uint16_t>(st.counters.link_downs);
  std::uint64_t lost = std::uint64_t{counters_.send_failures} + st.counters.tx_failed + st.counters.tx_flushed +
                       st.counters.tx_expired;
  l.lost = lost > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(lost);
  return l;
}

// Hands one frame to the uplink; false when it was refused (counted; a lost frame is a gap the
// train sees in the sequence, or a challenge it retries).
bool Node::queue(ByteSpan frame) {
  const Status s = hal::uplink_send(frame);
  if (s.is_ok()) return true;
  ++counters_.send_failures;
  if (s.code() == StatusCode::kUnavailable) {
    raise(FaultCode::kUplinkDown, "uplink: down (not associated): messages are not delivered");
  } else if (s.code() == StatusCode::kResourceExhausted) {
    ++counters_.queue_full;
  }
  return false;
}

void Node::heartbeat(std::uint64_t now) {
  if (!can_send_) {
    // Nothing can go out (no key, or no epoch): the loop coming round is the duty done.
    if (now - last_message_us_ >= heartbeat_us_) last_message_us_ = now;
    return;
  }
  if (!session_.heartbeat_due(now)) return;
  alert_ = Alert{};
  alert_.state = state();
  alert_.fault = fault();
  alert_.alarm = awake(mode_) && alarm_;
  alert_.frame = last_frame_;
  send(alert_, now, true);
}

void Node::feed_watchdog(std::uint64_t now) {
  if (now - last_message_us_ > heartbeat_us_ + kWatchdogSlackUs) return;  // reporting fell behind
  hal::watchdog_feed();
  ++counters_.watchdog_feeds;
}

void Node::standby(std::uint64_t now) {
  const std::uint64_t due = last_message_us_ + heartbeat_us_;
  if (due <= now) return;  // the next step sends it
  if (hal::power_train_approach() && !bundle_ok_) {
    // Standby would return at once (the input is up), and the node refuses to monitor: wait.
    const std::uint64_t wait = due - now, most = uplink_started_ ? kUplinkPollGapUs : 10000u;
    hal::clock_delay_us(static_cast<std::uint32_t>(wait < most ? wait : most));
    return;
  }
  // A running uplink is polled at least every kUplinkPollGapUs, standby or not.
  const std::uint64_t wake = uplink_started_ && due - now > kUplinkPollGapUs ? now + kUplinkPollGapUs : due;
  const std::uint64_t late = hal::power_standby_late_us();
  if (wake <= now + late) {  // the board could wake too late for the heartbeat: wait awake
    const std::uint64_t wait = wake - now;
    hal::clock_delay_us(static_cast<std::uint32_t>(wait < 1000u ? wait : 1000u));
    return;
  }
  hal::WakeReason why{};
  hal::power_standby_until_wake(wake - late, &why).ignore();  // (refused only with the lidar on)
}

}  // namespace lxg
