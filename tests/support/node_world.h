// Test support (not a test file): a node at a crossing, scripted over lidar time on the
// simulated HAL (hal/host/sim_hal.h). The World owns the node and plays the crossing around it:
// a synthetic VLP-16 (lxguard/ingest/synthetic.h) that streams once it has been powered for
// spin_up_us, one Ethernet frame per packet period of world time, with or without the
// person-sized target, turned on its mount by aim_cdeg, and that can stop streaming (link up) or
// lose its link; the train-approach input; and the train side, a SessionTrain (session.h) that
// opens a session with the node through the simulated uplink (its challenges are injected as
// the train's datagrams) and must accept every alert the node sends; the node's only other
// frames are its answers and, before a session, its no-session heartbeats. Header-only.
#pragma once

#include <catch2/catch.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hal/clock.h"
#include "hal/host/sim_hal.h"
#include "hal/power.h"
#include "lxguard/app/node.h"
#include "lxguard/ingest/synthetic.h"
#include "lxguard/base/byte_io.h"
#include "lxguard/link/message.h"
#include "lxguard/link/session.h"
#include "lxguard/site/bundle.h"
#include "lxguard/site/calib_file.h"
#include "lxguard/site/config.h"

namespace lxgtest {

inline std::vector<std::uint8_t> node_image() {
  const std::string s = "lxguard host build: the image a test's bundle is bound to";
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

inline std::vector<std::uint8_t> node_key() {
  std::vector<std::uint8_t> k(32);
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0x41 + 7 * i);
  return k;
}

// The node's state machine over the synthetic stream: the paper's chain (golden mode), which one
// rotation calibrates; the learned default needs 2N sweeps (test_node_capture runs it).
inline lxg::Config golden_config() {
  lxg::Config c;
  c.background.mode = lxg::BackgroundMode::kGolden;
  return c;
}

struct BundleSpec {
  lxg::Config config = golden_config();   // the paper's chain, frame 5
  std::vector<std::uint8_t> calibration;  // empty: no model, the node calibrates on site
  std::vector<std::uint8_t> key = node_key();
  std::string board = "host";
  std::vector<std::uint8_t> image = node_image();  // what the bundle is bound to
  std::uint32_t node_id = 0;                       // 0: the config's node.id
  std::uint16_t key_id = 1;
  std::vector<std::uint8_t> next_key;              // empty: none
  std::uint16_t next_key_id = 2;
  std::string ssid = "crossing-7";                 // empty: no Wi-Fi uplink
  std::string passphrase = "level-crossing";
  std::uint16_t local_port = 47801;
};

inline std::vector<std::uint8_t> make_bundle(const BundleSpec& s) {
  std::vector<std::uint8_t> blob(lxg::kConfigBlobBytes);
  REQUIRE(lxg::encode_config_blob(s.config, lxg::MutableByteSpan(blob.data(), blob.size())).is_ok());
  lxg::BundleParts p;
  p.node_id = s.node_id ? s.node_id : s.config.node.id;
  std::snprintf(p.board, sizeof p.board, "%s", s.board.c_str());
  p.image_sha256 = lxg::sha256(lxg::ByteSpan(s.image.data(), s.image.size()));
  p.key = lxg::ByteSpan(s.key.data(), s.key.size());
  p.key_id = s.key_id;
  p.next_key = lxg::ByteSpan(s.next_key.data(), s.next_key.size());
  p.next_key_id = s.next_key.empty() ? 0 : s.next_key_id;
  std::snprintf(p.wifi.ssid, sizeof p.wifi.ssid, "%s", s.ssid.c_str());
  std::snprintf(p.wifi.passphrase, sizeof p.wifi.passphrase, "%s", s.ssid.empty() ? "" : s.passphrase.c_str());
  p.wifi.local_port = s.ssid.empty() ? 0 : s.local_port;
  p.wifi.train_ip = s.ssid.empty() ? 0 : s.config.uplink.dest_ip;
  p.wifi.train_port = s.ssid.empty() ? 0 : s.config.uplink.port;
  p.config_blob = lxg::ByteSpan(blob.data(), blob.size());
  p.calibration = lxg::ByteSpan(s.calibration.data(), s.calibration.size());
  std::vector<std::uint8_t> out(lxg::bundle_bytes(s.key.size(), blob.size(), s.calibration.size(), s.next_key.size()));
  const auto n = lxg::encode_bundle(p, lxg::MutableByteSpan(out.data(), out.size()));
  REQUIRE(n.is_ok());
  out.resize(*n);
  return out;
}

// A stored model of the synthetic scene as a calibration file: its golden background, learned
// with `pipeline` (which the node reconfigures at boot) from the second sweep of the stream.
inline std::vector<std::uint8_t> synthetic_model(const lxg::Config& config, lxg::Pipeline& pipeline,
                                                 std::uint32_t aim_cdeg = 0) {
  lxg::Config c = config;
  c.background.frame = 1;
  lxg::PipelineSettings settings;
  REQUIRE(lxg::pipeline_settings(c, &settings).is_ok());
  REQUIRE(pipeline.configure(settings).is_ok());
  pipeline.set_cr_points_observer(nullptr, nullptr);  // no node watches this pipeline here
  const lxg::SyntheticLidar lidar(1000000000u, 26000, aim_cdeg);
  std::vector<std::uint8_t> frame(lxg::kSyntheticFrameBytes);
  for (std::uint32_t p = 0; p < 4 * lxg::kSyntheticPacketsPerTurn && !pipeline.has_background(); ++p) {
    lidar.write_frame(p, false, lxg::MutableByteSpan(frame.data(), frame.size()));
    static_cast<void>(pipeline.on_ethernet_frame(lxg::ByteSpan(frame.data(), frame.size())));
  }
  REQUIRE(pipeline.has_background());
  lxg::CalibrationFileInfo info;
  info.geometry = lxg::calibration_geometry(c);
  info.mode = lxg::BackgroundMode::kGolden;
  std::vector<std::uint8_t> out(lxg::calibration_file_bytes(c.image.width, c.image.height, false));
  const auto n = lxg::encode_calibration_file(pipeline.background(), info, lxg::MutableByteSpan(out.data(), out.size()));
  REQUIRE(n.is_ok());
  out.resize(*n);
  return out;
}

// Quick parameters for scripted tests: a short hold, a bounded warmup.
inline lxg::NodeParams test_params() {
  lxg::NodeParams p;
  p.standby_hold_ms = 1000;
  p.warmup_timeout_ms = 5000;
  return p;
}

struct Received {
  std::uint64_t world_us = 0;
  lxg::Alert alert;
  std::uint64_t session_id = 0;  // the train's session it verified under
};

class World {
 public:
  explicit World(lxg::Pipeline& pipeline) : pipeline_(pipeline) {}
  // The shared Pipeline outlives every node a test makes: it must not call a dead one back.
  ~World() { pipeline_.set_cr_points_observer(nullptr, nullptr); }
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // A new node on a fresh card holding `bundle` (empty: no bundle), booted.
  // `before_boot` runs on the fresh simulated board just before the node boots.
  void power_on(const std::vector<std::uint8_t>& bundle, const lxg::NodeParams& params = test_params(),
                const std::function<void()>& before_boot = nullptr) {
    hal::sim::reset();
    const auto image = node_image();
    hal::sim::set_image(lxg::ByteSpan(image.data(), image.size()));
    hal::sim::set_bundle(lxg::ByteSpan(bundle.data(), bundle.size()));
    if (before_boot) before_boot();
    params_ = params;
    train_ready_ = false;
    train_node_ = bundle.size() >= 16 ? lxg::load_le32(bundle.data() + 12) : 0;
    received_.clear();
    refused_.clear();
    consumed_ = 0;
    boot();
  }
  // A reset of the node: the card, the epoch store and the world go on.
  void reboot() {
    hal::sim::reboot();
    boot();
  }

  lxg::Node& node() { return *node_; }
  std::uint64_t now() const { return hal::sim::world_us(); }

  // The crossing.
  std::uint64_t spin_up_us = 1000000;
  bool streaming = true;  // false: the lidar sends nothing (a hung lidar; the link stays up)
  bool target = false;    // the person-sized target in the scene
  std::uint32_t aim_cdeg = 0;
  std::uint64_t last_packet_world_us = 0;
  std::uint64_t last_packet_node_us = 0;
  std::uint32_t packets = 0;

  void set_approach(bool on) { hal::sim::set_train_approach(on); }

  // Plays the world for `us` of world time: due lidar packets, node steps.
  void run_for(std::uint64_t us) {
    const std::uint64_t end = now() + us;
    while (now() < end) step_once(end);
    collect();
  }
  // Plays until `done()` holds (checked after every step) or `limit_us` passed; returns done().
  template <typename Done>
  bool run_until(Done done, std::uint64_t limit_us) {
    const std::uint64_t end = now() + limit_us;
    while (now() < end && !done()) step_once(end);
    collect();
    return done();
  }

  // Every alert sent so far, verified by the train side (each must be accepted).
  const std::vector<Received>& received() {
    collect();
    return received_;
  }
  const lxg::SessionTrain& train() const { return train_; }
  // What the train refused (no-session heartbeats, and what a test made it refuse), in order.
  const std::vector<lxg::Reject>& refused() {
    collect();
    return refused_;
  }
  // The train side: false stops it answering and challenging (its datagrams are lost), as a
  // train out of range would; the node's frames are still collected (and judged).
  bool train_talks = true;
  lxg::Reject expected_refusal = lxg::Reject::kNoSession;  // a refusal a test provokes
  // The train's keys: key_id/key at power-on; install/retire at any time.
  std::uint16_t train_key_id = 1;
  std::vector<std::uint8_t> train_key = node_key();
  void train_install(std::uint16_t id, const std::vector<std::uint8_t>& key) {
    collect();
    REQUIRE(train_.install_key(id, lxg::ByteSpan(key.data(), key.size())).is_ok());
  }
  void train_retire(std::uint16_t id) {
    collect();
    REQUIRE(train_.retire_key(id).is_ok());
  }
  // Every frame the node sent (answers and no-session heartbeats included), for replays.
  std::vector<std::vector<std::uint8_t>> recording() const {
    std::vector<std::vector<std::uint8_t>> out;
    for (const auto& m : hal::sim::uplink_sent()) out.push_back(m.bytes);
    return out;
  }

  // The console's lines that start with `prefix` ({"frame" for sweeps, {"node" for events).
  std::vector<std::string> lines(const std::string& prefix) const {
    std::vector<std::string> out;
    std::istringstream in(hal::sim::console_output());
    std::string l;
    while (std::getline(in, l))
      if (l.rfind(prefix, 0) == 0) out.push_back(l);
    return out;
  }
  bool console_has(const std::string& text) const { return hal::sim::console_output().find(text) != std::string::npos; }

 private:
  void boot() {
    node_ = std::make_unique<lxg::Node>(pipeline_);
    node_->boot(params_);
    session_on_us_ = UINT64_MAX;
  }

  void step_once(std::uint64_t end) {
    pump_lidar();
    const std::uint64_t before = now();
    node_->step();
    collect();
    if (now() == before) {
      const std::uint64_t left = end - now();
      hal::sim::advance_us(left < kTickUs ? left : kTickUs);
    }
  }

  // Injects every packet due by now in this power session of the lidar.
  void pump_lidar() {
    if (!hal::power_lidar_is_on()) return;
    const std::uint64_t on = hal::sim::lidar_on_since_us();
    if (on != session_on_us_) {
      session_on_us_ = on;
      next_packet_ = 0;
    }
    if (now() < on + spin_up_us) return;
    const std::uint64_t due = (now() - on - spin_up_us) * 1000u / lxg::kSyntheticPacketNs + 1u;
    const lxg::SyntheticLidar lidar(1000000000u, 26000, aim_cdeg);
    std::vector<std::uint8_t> frame(lxg::kSyntheticFrameBytes);
    for (; next_packet_ < due; ++next_packet_) {
      if (!streaming) continue;
      lidar.write_frame(static_cast<std::uint32_t>(next_packet_), target, lxg::MutableByteSpan(frame.data(), frame.size()));
      hal::sim::inject_frame(lxg::ByteSpan(frame.data(), frame.size()));
      last_packet_world_us = now();
      last_packet_node_us = hal::clock_now_us();
      ++packets;
    }
  }

  // The train side's turn: judge what the node sent, then send what the train has to say.
  void collect() {
    if (train_node_ == 0) return;  // no bundle: no node id to open a session with
    const auto& sent = hal::sim::uplink_sent();
    if (!train_ready_) {
      lxg::TrainSettings ts;
      ts.node_id = train_node_;
      const std::vector<std::uint8_t> seed(32, 0x5A);
      REQUIRE(train_.init(ts, train_key_id, lxg::ByteSpan(train_key.data(), train_key.size()),
                          lxg::ByteSpan(seed.data(), seed.size()), now()).is_ok());
      train_ready_ = true;
    }
    for (; consumed_ < sent.size(); ++consumed_) {
      Received r;
      r.world_us = sent[consumed_].t_us;
      const auto& b = sent[consumed_].bytes;
      const lxg::TrainOutcome o = train_.accept(lxg::ByteSpan(b.data(), b.size()), r.world_us, &r.alert);
      INFO("frame " << consumed_ << " at " << r.world_us << " us: " << lxg::reject_name(o.reason));
      if (o.event == lxg::TrainEvent::kAlert) {
        r.session_id = train_.session_id();
        received_.push_back(r);
      } else if (o.event == lxg::TrainEvent::kRejected) {
        refused_.push_back(o.reason);
        // Before a session the node's heartbeats say it has none; anything else is a failure
        // unless the test made the train refuse it (a retired key: unknown_key).
        CHECK((o.reason == lxg::Reject::kNoSession || o.reason == expected_refusal));
      }
    }
    if (!train_talks) return;
    std::uint8_t out[lxg::kMaxSessionFrameBytes];
    const auto n = train_.poll(now(), lxg::MutableByteSpan(out, sizeof out));
    REQUIRE(n.is_ok());
    if (*n > 0) hal::sim::inject_uplink_datagram(lxg::ByteSpan(out, *n));
  }


  static constexpr std::uint64_t kTickUs = lxg::kSyntheticPacketNs / 1000u;  // one packet period

  lxg::Pipeline& pipeline_;
  lxg::NodeParams params_;
  std::unique_ptr<lxg::Node> node_;
  std::uint64_t session_on_us_ = UINT64_MAX;
  std::uint64_t next_packet_ = 0;
  lxg::SessionTrain train_;
  bool train_ready_ = false;
  std::uint32_t train_node_ = 0;
  std::vector<Received> received_;
  std::vector<lxg::Reject> refused_;
  std::size_t consumed_ = 0;
};

}  // namespace lxgtest
