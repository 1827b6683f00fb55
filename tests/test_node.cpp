// The node application (lxguard/app/node.h) on the simulated HAL, scripted over lidar time:
// every transition, a train arriving while the lidar spins up, the lidar unplugged in MONITOR, a
// stalled car when the approach input drops, a reboot in MONITOR (the boot epoch), bad bundles,
// the watchdog, the uplink. The train side verifies every message (tests/support/node_world.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/host/sim_hal.h"
#include "hal/power.h"
#include "hal/watchdog.h"
#include "lxguard/app/node.h"
#include "tests/support/node_world.h"

using lxg::FaultCode;
using lxg::NodeMode;
using lxg::NodeState;
using lxgtest::BundleSpec;
using lxgtest::make_bundle;
using lxgtest::World;

namespace {

lxg::Pipeline& pipeline() {
  static lxg::Pipeline p;  // several MB, like the node's on the board
  return p;
}

// The value of "key":"..." (or a bare number) in one console line, "" when absent.
std::string field(const std::string& line, const std::string& key) {
  const std::string k = "\"" + key + "\":";
  const std::size_t at = line.find(k);
  if (at == std::string::npos) return "";
  std::size_t b = at + k.size();
  if (line[b] == '"') {
    const std::size_t e = line.find('"', b + 1);
    return line.substr(b + 1, e - b - 1);
  }
  std::size_t e = b;
  while (e < line.size() && line[e] != ',' && line[e] != '}') ++e;
  return line.substr(b, e - b);
}

// "from>to" for every mode change on the console, in order.
std::vector<std::string> moves(const World& w) {
  std::vector<std::string> out;
  for (const std::string& l : w.lines("{\"node\":\"mode\""))
    out.push_back(field(l, "from") + ">" + field(l, "to"));
  return out;
}

std::vector<std::uint8_t> with_model() {
  BundleSpec s;
  s.calibration = lxgtest::synthetic_model(s.config, pipeline());
  return make_bundle(s);
}

bool in_mode(World& w, NodeMode m) { return w.node().mode() == m; }

// Every sweep alert in state MONITOR must be a fully seen sweep: its console line has no fault.
void check_no_clear_unseen(World& w) {
  std::vector<std::string> faulty;  // frame numbers of sweeps not fully seen
  for (const std::string& l : w.lines("{\"frame\""))
    if (!field(l, "fault").empty()) faulty.push_back(field(l, "frame"));
  for (const lxgtest::Received& r : w.received()) {
    if (!r.alert.lidar_time_valid) continue;  // a heartbeat, not a sweep
    const std::string frame = std::to_string(r.alert.frame);
    for (const std::string& f : faulty)
      if (f == frame) {
        INFO("sweep " << frame << " was not fully seen");
        CHECK(r.alert.state == NodeState::kFault);
      }
  }
}

}  // namespace

TEST_CASE("node: boot into STANDBY, lidar off, heartbeats at the configured rate with the CPU in standby") {
  World w(pipeline());
  w.power_on(make_bundle({}));
  w.run_for(3000000);
  CHECK(w.node().mode() == NodeMode::kStandby);
  CHECK(w.node().bundle_ok());
  CHECK(!hal::power_lidar_is_on());
  CHECK(hal::sim::lidar_switch_count() == 0);
  CHECK(hal::sim::standby_count() >= 10);
  CHECK(hal::sim::standby_total_us() > 2500000);
  // The boot's first heartbeat says "no session" (the train's challenge has not come yet); the
  // train opened one at once, and every heartbeat after it verified under the session key.
  REQUIRE(!w.refused().empty());
  CHECK(w.refused().front() == lxg::Reject::kNoSession);
  CHECK(w.train().counters().sessions == 1);
  const auto& rx = w.received();
  REQUIRE(rx.size() >= 11);
  CHECK(rx.front().world_us < 300000);
  for (std::size_t i = 0; i < rx.size(); ++i) {
    CHECK(rx[i].session_id == rx[0].session_id);
    CHECK(rx[i].alert.state == NodeState::kStandby);
    CHECK(rx[i].alert.fault == FaultCode::kNone);
    CHECK(!rx[i].alert.alarm);
    CHECK(!rx[i].alert.lidar_time_valid);
    CHECK(lxg::sequence_epoch(rx[i].alert.sequence) == 1);
    if (i > 0) CHECK(rx[i].world_us - rx[i - 1].world_us <= 250000);
  }
  const auto boot = w.lines("{\"node\":\"boot\"");
  REQUIRE(boot.size() == 1);
  CHECK(field(boot[0], "epoch") == "1");
  CHECK(field(boot[0], "bundle") == "ok");
  CHECK(field(boot[0], "watchdog") == "on");
  CHECK(field(boot[0], "sends") == "true");
  CHECK(hal::sim::watchdog_running());
  CHECK(!hal::sim::watchdog_expired());
}

TEST_CASE("node: no model: STANDBY -> WARMUP -> CALIBRATE -> MONITOR -> STANDBY, each with its reason") {
  World w(pipeline());
  w.power_on(make_bundle({}));
  w.run_for(1000000);
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(1000000);
  w.set_approach(false);
  const std::uint64_t dropped = w.now();
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kStandby); }, 4000000));
  CHECK(w.now() - dropped >= 1000000);  // the hold time
  w.run_for(1000000);
  CHECK(moves(w) == std::vector<std::string>{"standby>warmup", "warmup>calibrate", "calibrate>monitor", "monitor>standby"});
  for (const std::string& l : w.lines("{\"node\":\"mode\"")) CHECK(!field(l, "reason").empty());
  CHECK(!hal::power_lidar_is_on());
  CHECK(hal::sim::lidar_switch_count() == 2);

  // The states on the wire follow the modes, and never "monitor" before the model is learned.
  std::vector<NodeState> seen;
  for (const auto& r : w.received())
    if (seen.empty() || seen.back() != r.alert.state) seen.push_back(r.alert.state);
  CHECK(seen == std::vector<NodeState>{NodeState::kStandby, NodeState::kWarmup, NodeState::kCalibrating,
                                       NodeState::kMonitor, NodeState::kStandby});
  // After every MONITOR sweep an alert; the last ones before standby are seen clear.
  std::size_t monitor_sweeps = 0;
  for (const auto& r : w.received()) monitor_sweeps += r.alert.state == NodeState::kMonitor && r.alert.lidar_time_valid;
  CHECK(monitor_sweeps >= 20);
  check_no_clear_unseen(w);
  CHECK(!hal::sim::watchdog_expired());
}

TEST_CASE("node: a stored model is checked against the first sweeps: WARMUP -> CHECK -> MONITOR") {
  World w(pipeline());
  w.power_on(with_model());
  CHECK(field(w.lines("{\"node\":\"boot\"")[0], "model") == "stored");
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  CHECK(moves(w) == std::vector<std::string>{"standby>warmup", "warmup>check", "check>monitor"});
  CHECK(w.node().last_scene_match().pct() >= 90);
  CHECK(w.node().last_scene_match().expected >= lxg::kSceneMinPixels);
  // check_sweeps (3) fully seen sweeps: the first completes warmup and counts.
  CHECK(w.lines("{\"frame\"").size() == 3);
}

TEST_CASE("node: a knocked sensor no longer matches the stored model: FAULT, never a silent clear") {
  World w(pipeline());
  w.power_on(with_model());
  w.aim_cdeg = 700;  // turned 7 degrees on its mount
  w.set_approach(true);
  w.run_for(4000000);
  CHECK(w.node().mode() == NodeMode::kCheck);
  CHECK(w.node().fault() == FaultCode::kSceneMismatch);
  CHECK(w.node().last_scene_match().pct() < 50);
  CHECK(w.console_has("model check: the scene no longer matches the model"));
  std::size_t sweeps = 0;
  for (const auto& r : w.received()) {
    CHECK(r.alert.state != NodeState::kMonitor);
    if (r.alert.lidar_time_valid) {
      ++sweeps;
      CHECK(r.alert.state == NodeState::kFault);
      CHECK(r.alert.fault == FaultCode::kSceneMismatch);
    }
  }
  CHECK(sweeps >= 20);
  // Put back on its mark, the scene matches again and the node monitors by itself.
  w.aim_cdeg = 0;
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 2000000));
  CHECK(w.node().fault() == FaultCode::kNone);
}

TEST_CASE("node: a train arriving while the lidar is still spinning up") {
  World w(pipeline());
  w.power_on(with_model());
  w.spin_up_us = 3000000;
  w.set_approach(true);
  w.run_for(2000000);
  // Spinning up: warmup on the wire, never a clear.
  CHECK(w.node().mode() == NodeMode::kWarmup);
  CHECK(hal::power_lidar_is_on());
  for (const auto& r : w.received())
    CHECK((r.alert.state == NodeState::kStandby || r.alert.state == NodeState::kWarmup));
  CHECK(w.node().fault() == FaultCode::kNone);  // within the warmup timeout: not a fault yet

  SECTION("the train has passed before the lidar streams: the crossing is still watched first") {
    w.set_approach(false);
    REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kStandby); }, 6000000));
    CHECK(moves(w) == std::vector<std::string>{"standby>warmup", "warmup>check", "check>monitor", "monitor>standby"});
  }
  SECTION("something is on the crossing when the lidar comes up: alarm, and the node stays up") {
    w.target = true;
    w.set_approach(false);
    REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 3000000));
    w.run_for(3000000);
    CHECK(w.node().mode() == NodeMode::kMonitor);
    CHECK(hal::power_lidar_is_on());
    const auto& rx = w.received();
    CHECK(rx.back().alert.alarm);
    CHECK(!rx.back().alert.objects.empty());
    w.target = false;
    REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kStandby); }, 4000000));
  }
  check_no_clear_unseen(w);
}

TEST_CASE("node: lidar unplugged in MONITOR: lidar_silent within 500 ms of its last packet, in every heartbeat") {
  World w(pipeline());
  w.power_on(with_model());
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(500000);

  SECTION("the lidar stops streaming (its link stays up)") {
    w.streaming = false;
    w.run_for(5000);  // the last packets are in
    const std::uint64_t last_node_us = w.last_packet_node_us;
    const std::uint64_t last_world_us = w.last_packet_world_us;
    REQUIRE(w.run_until([&] { return w.node().fault() == FaultCode::kLidarSilent; }, 2000000));
    const auto faults = w.lines("{\"node\":\"fault\"");
    REQUIRE(!faults.empty());
    const std::string& raised = faults.back();
    CHECK(field(raised, "fault") == "lidar_silent");
    const std::uint64_t latency_us = std::stoull(field(raised, "t_node_us")) - last_node_us;
    CHECK(latency_us <= 500000);  // the target
    CHECK(latency_us >= 400000);  // lidar_silence_ms: not a packet gap taken for silence
    CHECK(w.node().counters().last_silence_latency_us <= 500000);
    w.run_for(2000000);
    // The sweep being collected is reported, as not fully seen; then FAULT in every message.
    bool first_fault_sent = false;
    std::uint64_t prev = 0;
    for (const auto& r : w.received()) {
      if (r.world_us <= last_world_us + 1000) continue;
      if (!first_fault_sent && r.alert.fault == FaultCode::kLidarSilent) {
        first_fault_sent = true;
        CHECK(r.world_us - last_world_us <= 500000);
      }
      if (!first_fault_sent) continue;
      CHECK(r.alert.state == NodeState::kFault);
      CHECK(r.alert.fault == FaultCode::kLidarSilent);
      if (prev) CHECK(r.world_us - prev <= 250000 + 1400);  // the period, plus one step of this world
      prev = r.world_us;
    }
    CHECK(first_fault_sent);
    CHECK(w.node().mode() == NodeMode::kMonitor);
    CHECK(hal::power_lidar_is_on());
    // Plugged back: by itself out of FAULT (the first sweep is partial, then monitoring).
    w.streaming = true;
    REQUIRE(w.run_until([&] { return w.node().state() == NodeState::kMonitor; }, 2000000));
    CHECK(w.console_has("\"node\":\"fault_cleared\",\"t_node_us\""));
  }
  SECTION("the cable is pulled: lidar_link at once, lidar_silent behind it") {
    w.streaming = false;
    hal::sim::set_eth_link(false);
    w.run_for(2000);
    CHECK(w.node().fault() == FaultCode::kLidarLink);
    w.run_for(1000000);
    CHECK(w.node().fault_active(FaultCode::kLidarSilent));
    CHECK(w.node().fault() == FaultCode::kLidarLink);  // the more important reason on the wire
    CHECK(w.received().back().alert.fault == FaultCode::kLidarLink);
    hal::sim::set_eth_link(true);
    w.streaming = true;
    REQUIRE(w.run_until([&] { return w.node().state() == NodeState::kMonitor; }, 2000000));
  }
  check_no_clear_unseen(w);
}

TEST_CASE("node: a stalled car still on the crossing when the approach input drops stays alarmed, node up") {
  World w(pipeline());
  w.power_on(with_model());
  w.target = true;  // the car
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(1000000);
  w.set_approach(false);  // the train has passed; the car has not
  const std::size_t from = w.received().size();
  w.run_for(20000000);
  CHECK(w.node().mode() == NodeMode::kMonitor);
  CHECK(hal::power_lidar_is_on());
  const auto& rx = w.received();
  REQUIRE(rx.size() > from + 150);
  for (std::size_t i = from; i < rx.size(); ++i) {
    CHECK(rx[i].alert.alarm);
    CHECK(rx[i].alert.state == NodeState::kMonitor);
  }
  // The car drives off: seen clear, held, then standby.
  w.target = false;
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kStandby); }, 4000000));
  CHECK(moves(w).back() == "monitor>standby");
}

TEST_CASE("node: a reboot in MONITOR: the epoch grows, sequence numbers never repeat, back to MONITOR") {
  World w(pipeline());
  w.power_on(with_model());
  w.target = true;
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(500000);
  CHECK(w.node().epoch() == 1);
  const std::uint64_t last_before = w.received().back().alert.sequence;

  w.reboot();  // the approach input is still up, the car still there
  CHECK(w.node().epoch() == 2);
  CHECK(hal::sim::epoch_store() == 2);
  const auto boots = w.lines("{\"node\":\"boot\"");
  REQUIRE(boots.size() == 2);
  CHECK(field(boots[1], "epoch") == "2");
  CHECK(field(boots[1], "epoch_restarted") == "false");
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(500000);

  const auto& rx = w.received();  // every one accepted by the train side
  for (std::size_t i = 1; i < rx.size(); ++i) CHECK(rx[i].alert.sequence > rx[i - 1].alert.sequence);
  CHECK(rx.back().alert.sequence > last_before);
  CHECK(lxg::sequence_epoch(rx.back().alert.sequence) == 2);
  // The reboot ended the node's session; the train opened a new one (its no-session heartbeats
  // asked for it), and the alerts after the reboot verified under it.
  CHECK(w.train().counters().sessions >= 2);
  CHECK(rx.back().session_id != 0);
  CHECK(rx.back().alert.alarm);  // the car is seen again

  // And a third boot: 3.
  w.reboot();
  CHECK(w.node().epoch() == 3);
}

TEST_CASE("node: a lost epoch store restarts at 1 and says so; the train then refuses it (fail-safe)") {
  World w(pipeline());
  w.power_on(make_bundle({}));
  w.run_for(500000);
  hal::sim::set_epoch_store(0, false);  // the backup supply went flat
  hal::sim::reboot();
  lxg::Node node(pipeline());
  node.boot(lxgtest::test_params());
  CHECK(node.epoch() == 1);
  const std::string out = hal::sim::console_output();
  CHECK(out.find("\"epoch_restarted\":true") != std::string::npos);
  for (int i = 0; i < 20; ++i) {
    node.step();
    hal::sim::advance_us(100000);
  }
  // The old receiver saw epoch 1 already: everything of the new boot is an old sequence.
  lxg::Receiver r;
  lxg::ReceiverSettings rs;
  const auto key = lxgtest::node_key();
  REQUIRE(r.init(rs, lxg::ByteSpan(key.data(), key.size()), 0).is_ok());
  const auto& sent = hal::sim::uplink_sent();
  std::size_t refused = 0;
  lxg::Alert a;
  for (const auto& m : sent)
    refused += r.accept(lxg::ByteSpan(m.bytes.data(), m.bytes.size()), m.t_us, &a) != lxg::Reject::kNone;
  CHECK(refused >= 1);
}

TEST_CASE("node: a bad bundle: the node refuses to monitor and says why, in its heartbeat when it can") {
  struct Case {
    const char* name;
    std::vector<std::uint8_t> bundle;
    const char* reason;       // on the console
    bool heartbeats;          // the identity (header, key) is intact
    FaultCode fault;
  };
  BundleSpec good;
  const auto base = make_bundle(good);
  std::vector<Case> cases;
  cases.push_back({"missing", {}, "bundle: missing", false, FaultCode::kBundle});
  cases.push_back({"garbage", std::vector<std::uint8_t>(4096, 0x5A), "bundle: missing", false, FaultCode::kBundle});
  auto header = base;
  header[20] ^= 1;
  cases.push_back({"header corrupted", header, "bundle: bad header CRC", false, FaultCode::kBundle});
  auto key = base;
  key[lxg::kBundleHeaderBytes + 3] ^= 0x80;
  cases.push_back({"key corrupted", key, "bundle: bad key CRC", false, FaultCode::kBundle});
  auto config = base;
  config[lxg::kBundleHeaderBytes + 32 + 50] ^= 1;
  cases.push_back({"config corrupted", config, "bundle: bad config blob CRC", true, FaultCode::kBundle});
  auto truncated = base;
  truncated.resize(base.size() - 10);
  cases.push_back({"truncated", truncated, "bundle: truncated", false, FaultCode::kBundle});
  BundleSpec other_image = good;
  other_image.image = {1, 2, 3};
  cases.push_back({"another image", make_bundle(other_image), "bundle: made for another firmware image", true,
                   FaultCode::kBundle});
  BundleSpec other_board = good;
  other_board.board = "sama5d3";
  cases.push_back({"another board", make_bundle(other_board), "bundle: made for another board", true, FaultCode::kBundle});
  BundleSpec other_node = good;
  other_node.node_id = 2;
  cases.push_back({"node id mismatch", make_bundle(other_node), "the config's node.id is not the bundle's", true,
                   FaultCode::kConfig});
  BundleSpec other_cr = good;
  lxg::Config moved = good.config;
  moved.cr.y.max_mm = 13000;
  other_cr.calibration = lxgtest::synthetic_model(moved, pipeline());
  cases.push_back({"model for another CR", make_bundle(other_cr), "calibration file: made for another cr_mm", true,
                   FaultCode::kBackground});

  for (const Case& c : cases) {
    INFO("bundle: " << c.name);
    World w(pipeline());
    w.power_on(c.bundle);
    w.set_approach(true);  // a train: still no monitoring
    w.run_for(2000000);
    CHECK(!w.node().bundle_ok());
    CHECK(w.node().mode() == NodeMode::kStandby);
    CHECK(hal::sim::lidar_switch_count() == 0);
    CHECK(w.node().fault() == c.fault);
    CHECK(w.console_has(c.reason));
    const auto& rx = w.received();
    if (c.heartbeats) {
      REQUIRE(rx.size() >= 7);
      for (const auto& r : rx) {
        CHECK(r.alert.state == NodeState::kFault);
        CHECK(r.alert.fault == c.fault);
      }
    } else {
      CHECK(rx.empty());
      CHECK(field(w.lines("{\"node\":\"boot\"")[0], "sends") == "false");
    }
    CHECK(!hal::sim::watchdog_expired());  // it keeps its loop going without messages, too
  }
}

TEST_CASE("node: the watchdog is fed only while the loop makes progress; a board without one says so") {
  SECTION("a hung loop resets the node") {
    World w(pipeline());
    w.power_on(with_model());
    w.set_approach(true);
    REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
    w.run_for(3000000);
    CHECK(!hal::sim::watchdog_expired());
    CHECK(w.node().counters().watchdog_feeds > 100);
    hal::sim::advance_us(2100000);  // the loop stops (a hang): nobody feeds it
    CHECK(hal::sim::watchdog_expired());
  }
  SECTION("the watchdog could not be started: every message and the boot line say so") {
    World w(pipeline());
    w.power_on(make_bundle({}), lxgtest::test_params(), [] { hal::watchdog_start(100).ignore(); });
    w.run_for(1000000);
    CHECK(!w.node().watchdog_running());
    CHECK(field(w.lines("{\"node\":\"boot\"")[0], "watchdog").find("already started") != std::string::npos);
    REQUIRE(!w.received().empty());
    for (const auto& r : w.received()) CHECK(r.alert.watchdog_off);
  }
}

TEST_CASE("node: the uplink down is a FAULT, said in the first message once it is back") {
  World w(pipeline());
  w.power_on(make_bundle({}));
  w.run_for(1000000);
  const std::size_t before = w.received().size();
  hal::sim::set_uplink_up(false);
  w.run_for(1000000);
  CHECK(w.received().size() == before);
  CHECK(w.node().fault() == FaultCode::kUplinkDown);
  hal::sim::set_uplink_up(true);
  w.run_for(1000000);
  const auto& rx = w.received();
  REQUIRE(rx.size() > before + 2);
  CHECK(rx[before].alert.fault == FaultCode::kUplinkDown);
  CHECK(rx.back().alert.fault == FaultCode::kNone);
  CHECK(rx.back().alert.state == NodeState::kStandby);
}

TEST_CASE("node: a lidar that never streams is a FAULT after the warmup timeout; idle, it is powered off") {
  World w(pipeline());
  w.power_on(make_bundle({}));
  w.spin_up_us = UINT64_MAX / 4;  // never
  w.set_approach(true);
  w.run_for(4000000);
  CHECK(w.node().fault() == FaultCode::kNone);  // still within warmup_timeout_ms (5 s)
  w.run_for(1500000);
  CHECK(w.node().fault() == FaultCode::kLidarSilent);
  CHECK(w.console_has("lidar: no data since power-on"));
  CHECK(w.node().mode() == NodeMode::kWarmup);
  w.set_approach(false);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kStandby); }, 3000000));
  CHECK(!hal::power_lidar_is_on());
  CHECK(w.console_has("the lidar is silent, the approach input low for the hold time"));
  w.run_for(500000);
  CHECK(w.received().back().alert.state == NodeState::kStandby);
}

// --- The uplink and the session (hal/uplink.h, link/session.h) ---------------------------------

TEST_CASE("node uplink: started with the bundle's Wi-Fi settings and train address, polled every step") {
  World w(pipeline());
  BundleSpec s;
  s.config.uplink.dest_ip = lxg::ipv4(10, 20, 30, 40);
  s.config.uplink.port = 47999;
  s.ssid = "crossing-9";
  s.passphrase = "a wpa2 passphrase";
  s.local_port = 48001;
  w.power_on(make_bundle(s));
  const hal::UplinkSettings* u = hal::sim::uplink_settings();
  REQUIRE(u != nullptr);
  CHECK(std::string(u->ssid) == "crossing-9");
  CHECK(std::string(u->passphrase) == "a wpa2 passphrase");
  CHECK(u->train_ip == lxg::ipv4(10, 20, 30, 40));
  CHECK(u->train_port == 47999);
  CHECK(u->local_port == 48001);
  CHECK(field(w.lines("{\"node\":\"boot\"")[0], "uplink") == "started");
  CHECK(field(w.lines("{\"node\":\"boot\"")[0], "key_id") == "1");
  w.run_for(1000000);
  // Standby wakes to poll it: at least once per kUplinkPollGapUs of the second.
  CHECK(hal::sim::uplink_poll_count() >= 1000000 / lxg::kUplinkPollGapUs);
  CHECK(w.node().fault() == FaultCode::kNone);
}

TEST_CASE("node uplink: a bundle without Wi-Fi: uplink_down for the whole boot, nothing sent, still watching") {
  World w(pipeline());
  BundleSpec s;
  s.ssid = "";
  w.power_on(make_bundle(s));
  CHECK(hal::sim::uplink_settings() == nullptr);
  CHECK(!w.node().uplink_started());
  CHECK(w.node().fault() == FaultCode::kUplinkDown);
  CHECK(w.console_has("bundle: no Wi-Fi settings (wifi.ssid empty)"));
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kCalibrate); }, 4000000));  // it still watches
  CHECK(hal::sim::uplink_sent().empty());
  CHECK(w.node().fault() == FaultCode::kUplinkDown);
}

TEST_CASE("node session: opens at the train's challenge; every alert under the session key, none under the node key") {
  World w(pipeline());
  w.power_on(with_model());
  w.target = true;
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(1000000);
  CHECK(w.node().session().in_session());
  CHECK(w.node().session().counters().sessions == 1);
  CHECK(w.train().counters().sessions == 1);
  CHECK(w.node().counters().datagrams_in >= 2);  // the challenge and the confirm
  CHECK(w.node().counters().datagrams_refused == 0);
  const auto& rx = w.received();
  std::size_t sweeps = 0, alarms = 0;
  for (const auto& r : rx) {
    CHECK(r.session_id == w.node().session().session_id());
    sweeps += r.alert.lidar_time_valid;
    alarms += r.alert.alarm;
    CHECK(r.alert.link.state == lxg::LinkState::kReady);
  }
  CHECK(sweeps >= 10);
  CHECK(alarms >= 1);
  // The node key alone verifies none of them: the tag is the session key's.
  const auto key = lxgtest::node_key();
  lxg::HmacSha256 long_term(lxg::ByteSpan(key.data(), key.size()));
  std::size_t alert_frames = 0;
  for (const auto& f : w.recording()) {
    if (f.size() < lxg::kSessionHeaderBytes || f[5] != static_cast<std::uint8_t>(lxg::FrameType::kAlert)) continue;
    ++alert_frames;
    lxg::Alert a;
    CHECK(lxg::verify_alert_framed(lxg::ByteSpan(f.data(), f.size()), lxg::kSessionHeaderBytes, long_term, 0, &a) ==
          lxg::Reject::kBadMac);
  }
  CHECK(alert_frames == rx.size());
}

TEST_CASE("node session: a recording of an old session is rejected by a new train, after a node reboot too") {
  World w(pipeline());
  w.power_on(with_model());
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(1000000);
  const auto recording = w.recording();  // handshake answers, heartbeats and alerts
  REQUIRE(recording.size() > 10);
  const std::uint64_t old_session = w.node().session().session_id();

  // A fresh train (restarted, or another one), the recording played to it at its own pace.
  auto replay_to_fresh_train = [&](std::uint64_t start_us) {
    lxg::SessionTrain t;
    lxg::TrainSettings ts;
    ts.node_id = 1;
    const auto key = lxgtest::node_key();
    const std::vector<std::uint8_t> seed(32, 0x33);
    REQUIRE(t.init(ts, 1, lxg::ByteSpan(key.data(), key.size()), lxg::ByteSpan(seed.data(), seed.size()), start_us).is_ok());
    std::uint8_t challenge[lxg::kMaxSessionFrameBytes];
    REQUIRE(t.poll(start_us, lxg::MutableByteSpan(challenge, sizeof challenge)).is_ok());  // its challenge: unanswered
    std::size_t accepted = 0;
    std::uint64_t now = start_us;
    for (const auto& f : recording) {
      now += 10000;
      lxg::Alert a;
      if (t.accept(lxg::ByteSpan(f.data(), f.size()), now, &a).event != lxg::TrainEvent::kRejected) ++accepted;
    }
    CHECK(t.check_silence(std::max(now, start_us + ts.silence_us) + 1));  // the silence alarm meanwhile
    return accepted;
  };
  CHECK(replay_to_fresh_train(w.now()) == 0);

  w.reboot();
  REQUIRE(w.run_until([&] { return w.node().session().in_session(); }, 2000000));
  CHECK(w.node().session().session_id() != old_session);
  CHECK(replay_to_fresh_train(w.now()) == 0);
}

TEST_CASE("node session: a train that never challenges hears only no-session heartbeats; sweeps go on") {
  World w(pipeline());
  w.train_talks = false;
  w.power_on(with_model());
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(2000000);
  CHECK(w.received().empty());
  CHECK(!w.node().session().in_session());
  const auto& refused = w.refused();
  for (lxg::Reject r : refused) CHECK(r == lxg::Reject::kNoSession);
  // Heartbeats at the heartbeat period only, not one per sweep.
  const std::uint64_t awake_us = w.now();
  CHECK(refused.size() <= awake_us / 250000 + 2);
  CHECK(refused.size() >= awake_us / 250000 - 2);
  CHECK(w.node().counters().sweeps >= 20);
  CHECK(w.node().counters().not_sent >= 20);  // the sweeps' alerts wait for a session
  CHECK(w.train().counters().no_session_beats == refused.size());
  // The train comes back into range: a session opens, the sweeps' alerts flow.
  w.train_talks = true;
  w.run_for(1000000);
  CHECK(w.node().session().in_session());
  REQUIRE(w.received().size() >= 8);
  CHECK(w.received().back().alert.state == NodeState::kMonitor);
}

TEST_CASE("node uplink: down: uplink_down raised, nothing sent; back: the first message says so, with the loss") {
  World w(pipeline());
  w.power_on(with_model());
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  w.run_for(500000);
  const std::uint32_t sweeps_before = w.node().counters().sweeps;
  const std::size_t before = w.received().size();
  CHECK(w.received().back().alert.link.lost == 0);
  hal::sim::set_uplink_up(false);
  w.run_for(1000000);
  CHECK(w.node().fault() == FaultCode::kUplinkDown);
  CHECK(w.node().mode() == NodeMode::kMonitor);  // the uplink's fault does not blind the node
  CHECK(w.received().size() == before);
  CHECK(w.node().counters().sweeps >= sweeps_before + 8);  // 10 sweeps a second, link or not
  const std::uint32_t refused = w.node().counters().send_failures;
  CHECK(refused >= 8);
  hal::sim::set_uplink_up(true);
  w.run_for(1000000);
  const auto& rx = w.received();
  REQUIRE(rx.size() > before + 5);
  CHECK(rx[before].alert.fault == FaultCode::kUplinkDown);  // said once
  CHECK(rx[before].alert.link.lost >= refused);              // and how much was lost
  CHECK(rx.back().alert.fault == FaultCode::kNone);
  CHECK(rx.back().alert.state == NodeState::kMonitor);
}

TEST_CASE("node uplink: a full transmit queue loses that message, counted; the sweeps never wait") {
  World w(pipeline());
  w.power_on(with_model());
  w.set_approach(true);
  REQUIRE(w.run_until([&] { return in_mode(w, NodeMode::kMonitor); }, 4000000));
  const std::size_t sent = hal::sim::uplink_sent().size();
  hal::sim::set_uplink_queue_limit(sent + 3);  // three more, then the queue stays full
  const std::uint32_t sweeps_before = w.node().counters().sweeps;
  w.run_for(1000000);
  CHECK(w.node().counters().queue_full >= 5);
  CHECK(w.node().counters().sweeps >= sweeps_before + 8);
  CHECK(hal::sim::uplink_sent().size() == sent + 3);
  CHECK(w.node().mode() == NodeMode::kMonitor);
}

TEST_CASE("node session: key rotation: with a next key the node answers trains holding either key") {
  std::vector<std::uint8_t> next(32);
  for (std::size_t i = 0; i < next.size(); ++i) next[i] = static_cast<std::uint8_t>(0xC0 ^ i);
  BundleSpec s;
  s.next_key = next;
  s.next_key_id = 2;
  SECTION("a train already on the next key") {
    World w(pipeline());
    w.train_key_id = 2;
    w.train_key = next;
    w.expected_refusal = lxg::Reject::kUnknownKey;  // the node's no-session beats are under key 1
    w.power_on(make_bundle(s));
    w.run_for(1000000);
    CHECK(w.node().session().in_session());
    CHECK(w.received().size() >= 3);
    CHECK(field(w.lines("{\"node\":\"boot\"")[0], "next_key_id") == "2");
  }
  SECTION("a train still on the current key") {
    World w(pipeline());
    w.power_on(make_bundle(s));
    w.run_for(1000000);
    CHECK(w.node().session().in_session());
    CHECK(w.received().size() >= 3);
  }
  SECTION("a train holding both: its sessions alternate between them on retries; all verify") {
    World w(pipeline());
    w.power_on(make_bundle(s));
    w.train_install(2, next);
    w.run_for(1000000);
    CHECK(w.node().session().in_session());
    CHECK(w.received().size() >= 3);
  }
  SECTION("a train on a key the node does not hold: no session, refused challenges counted") {
    World w(pipeline());
    w.train_key_id = 3;
    w.train_key = next;
    w.expected_refusal = lxg::Reject::kUnknownKey;
    w.power_on(make_bundle({}));
    w.run_for(1000000);
    CHECK(!w.node().session().in_session());
    CHECK(w.received().empty());
    CHECK(w.node().counters().datagrams_refused >= 3);
  }
}
