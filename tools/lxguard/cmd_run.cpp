// lxguard run: the node's detection pipeline on a capture or on live UDP, one JSON line per
// frame (tools/lib/report_json.h), optionally sending the authenticated alerts.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "lxguard/app/pipeline.h"
#include "lxguard/base/fixed.h"
#include "lxguard/link/message.h"
#include "lxguard/link/session.h"
#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lib/ipv4_addr.h"
#include "tools/lib/os_random.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/report_json.h"
#include "tools/lib/run_setup.h"
#include "tools/lib/udp_recv.h"
#include "tools/lib/udp_source.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

std::uint64_t steady_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::steady_clock::now().time_since_epoch()).count());
}

// The node's side of the uplink: a secure session (lxguard/link/session.h) opened by the train,
// one alert per frame, heartbeats in between when the input is live. The train's challenges
// arrive on the session port; everything goes to the --send address.
//
// Boot epoch: a random 32-bit value from the operating system, no longer Unix seconds (two
// starts within one second reused sequence numbers). Nothing depends on epochs growing any
// more: every session has its own key from the train's fresh challenge, so a sequence number
// of an earlier run, whatever its value, can never verify in a later run's session; the epoch
// only keeps the sequence of one run distinct, and the nonce generator is seeded from the
// operating system besides.
class AlertOutput {
 public:
  bool open(const std::string& host_port, const Config& cfg, const std::string& key_path,
            std::uint16_t key_id, const tools::Ipv4Endpoint& session_at, std::string* error) {
    std::vector<std::uint8_t> key;
    if (!tools::read_key_file(key_path, &key, error)) return false;
    std::uint8_t random[4 + 32];
    if (!tools::os_random(random, sizeof random, error)) return false;
    const std::uint32_t boot_epoch = load_le32(random);
    Status s = node_.init(cfg.node.id, boot_epoch, key_id, ByteSpan(key.data(), key.size()),
                          ByteSpan(random + 4, 32), cfg.uplink.heartbeat_ms);
    std::fill(key.begin(), key.end(), 0);
    if (!s.is_ok()) {
      *error = std::string("--send: ") + s.reason();
      return false;
    }
    if (!tools::parse_endpoint(host_port, &to_, error)) {
      *error = "--send: " + *error;
      return false;
    }
    if (!udp_.bind(session_at, error)) return false;
    std::fprintf(stderr, "lxguard run: session port %u (the train's challenges arrive here)\n",
                 static_cast<unsigned>(udp_.port()));
    open_ = true;
    return true;
  }
  bool is_open() const { return open_; }
  bool in_session() const { return node_.in_session(); }
  bool heartbeat_due(std::uint64_t now_us) const { return open_ && node_.heartbeat_due(now_us); }

  // Handles what the train sent (challenges, confirms), waiting up to wait_ms for the first.
  // The node's clock is read after each datagram arrived: the answer carries it, and the
  // train allows its node times only kClockSlackUs ahead of its own.
  bool service(int wait_ms, std::string* error) {
    for (int i = 0; i < 64; ++i) {  // a bounded burst; the rest waits for the next call
      tools::Ipv4Endpoint from;
      const auto got = udp_.receive(&in_, i == 0 ? wait_ms : 0, &from, error);
      if (got == tools::UdpReceiver::Wait::kError) return false;
      if (got != tools::UdpReceiver::Wait::kDatagram) return true;
      const std::uint64_t now_us = steady_us() - t0_us_ + 1;
      std::uint8_t reply[kMaxSessionFrameBytes];
      auto n = node_.on_datagram(ByteSpan(in_.data(), in_.size()), now_us, MutableByteSpan(reply, sizeof reply));
      if (n.is_ok() && *n > 0 && !udp_.send_to(to_, reply, *n, error)) return false;
    }
    return true;
  }
  // Waits for a train to open a session, sending no-session heartbeats meanwhile.
  bool wait_for_session(std::uint64_t t0_us, std::uint64_t timeout_ms, std::string* error) {
    t0_us_ = t0_us;
    const std::uint64_t until = steady_us() + timeout_ms * 1000;
    while (!node_.in_session() && steady_us() < until) {
      const std::uint64_t now = steady_us() - t0_us + 1;
      if (node_.heartbeat_due(now)) {
        Alert a;
        a.state = NodeState::kCalibrating;
        if (!send(a, now, error)) return false;
      }
      if (!service(10, error)) return false;
    }
    return true;
  }
  void set_clock(std::uint64_t t0_us) { t0_us_ = t0_us; }

  bool send(Alert& a, std::uint64_t now_us, std::string* error) {
    std::uint8_t buf[kMaxSessionFrameBytes];
    auto n = node_.send(a, now_us, MutableByteSpan(buf, sizeof buf));
    if (!n.is_ok()) {
      *error = std::string("alert: ") + n.status().reason();
      return false;
    }
    ++sent_;
    return udp_.send_to(to_, buf, *n, error);
  }
  std::uint64_t sent() const { return sent_; }

 private:
  SessionNode node_;
  tools::UdpReceiver udp_;
  tools::Ipv4Endpoint to_{};
  std::vector<std::uint8_t> in_;
  std::uint64_t t0_us_ = 0;
  bool open_ = false;
  std::uint64_t sent_ = 0;
};


void print_counters(const NetCounters& net, const Pipeline& p, std::FILE* out) {
  std::string s = "{\"summary\":true,\"net\":{";
  bool first = true;
  auto add = [&](const char* name, std::uint32_t v) {
    if (!first) s += ',';
    first = false;
    s += std::string("\"") + name + "\":" + std::to_string(v);
  };
  net.for_each(add);
  s += "},\"vlp16\":{";
  first = true;
  p.sweep().counters().for_each(add);
  s += "},\"sweep\":{";
  first = true;
  p.sweep().events().for_each(add);
  s += "}}\n";
  std::fputs(s.c_str(), out);
}

}  // namespace

int cmd_run(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "--pcap F | --udp PORT [options]",
      "Runs the detection pipeline and prints one JSON object per field-of-view frame (JSON\n"
      "Lines). Without --background the node calibrates from its input as configured:\n"
      "background.mode \"learned\" (default) learns a per-ray range gate and the site's scatter\n"
      "from 2 x background.calibration_frames sweeps from background.frame on (see lxguard\n"
      "calibrate); \"golden\" takes frame background.frame, as the paper does (its chain bit for\n"
      "bit). Frames until then are reported as \"calibrating\";\n"
      "a refused calibration is a \"background\" fault and starts again. A fault (lost\n"
      "coverage, overload, silent lidar) is reported as state \"fault\", never as clear.",
      {{"pcap", "F", "read a pcap/pcapng capture (or raw 1206-byte records with --raw)"},
       {"raw", nullptr, "F is raw 1206-byte payloads back to back (vlp16-go recording.bin)"},
       {"udp", "PORT", "receive live lidar data on this UDP port"},
       {"bind", "ADDR", "with --udp: the local address to bind (default 0.0.0.0)"},
       {"config", "C", "JSON config (ARCHITECTURE.md); defaults are the paper's values"},
       {"background", "B", "golden background: a calibration file from lxguard calibrate, or a PGM raster"},
       {"send", "HOST:PORT", "the train (lxguard listen): send it the alert of every frame, in a secure session"},
       {"key", "K", "the node key file (default: node.key_file of the config)"},
       {"key-id", "I", "the key's id, named in every frame (default 1)"},
       {"session-port", "P", "with --send: the UDP port the train's challenges arrive on (default 0: any, printed on stderr)"},
       {"session-bind", "ADDR", "with --send: the address to bind it (default 0.0.0.0)"},
       {"session-wait-ms", "T", "with --send: wait up to T ms for the train's session before the first frame (default 5000 with --pcap, 0 with --udp)"},
       {"frames", "N", "stop after N frames"},
       {"flush-after", "N", "with --pcap: end the sweep being collected after the capture's N-th Ethernet frame, as the node does when its lidar falls silent there (lxguard replay --gap-after N)"},
       {"silence-ms", "T", "with --udp: report a lidar_silent fault after T ms without data (default 1000)"},
       {"summary", nullptr, "print the ingest counters as a last JSON line on stderr"}},
      &code);
  if (!args) return code;
  std::string error;
  const bool from_pcap = args->has("pcap"), from_udp = args->has("udp");
  if (from_pcap == from_udp) {
    std::fprintf(stderr, "lxguard run: give exactly one of --pcap F or --udp PORT\n");
    return 2;
  }
  auto max_frames = args->get_int("frames", INT64_MAX, 1, INT64_MAX, &error);
  auto silence_ms = args->get_int("silence-ms", 1000, 10, 3600000, &error);
  auto udp_port = args->get_int("udp", 0, 1, 65535, &error);
  auto key_id = args->get_int("key-id", 1, 0, 65535, &error);
  auto session_port = args->get_int("session-port", 0, 0, 65535, &error);
  auto session_wait_ms = args->get_int("session-wait-ms", from_pcap ? 5000 : 0, 0, 3600000, &error);
  auto flush_after = args->get_int("flush-after", 0, 1, INT64_MAX, &error);
  if (!flush_after || !silence_ms || !udp_port || !key_id || !session_port || !session_wait_ms) {
    std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
    return 2;
  }

  const tools::ReplayedCapture replayed{args->get("pcap"), args->has("raw") ? kVlp16PacketBytes : 0, "lxguard run"};
  auto setup = tools::RunSetup::create(args->get("config"), args->get("background"), &error, nullptr,
                                       from_pcap ? &replayed : nullptr);
  if (!setup) {
    std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
    return 2;
  }
  Pipeline& pipeline = setup->pipeline();

  AlertOutput alerts;
  if (args->has("send")) {
    const std::string key = args->has("key") ? args->get("key")
                                             : tools::resolve_key_file(args->get("config"), setup->config());
    tools::Ipv4Endpoint session_at;
    const std::string bind_text = args->get("session-bind", "0.0.0.0");
    if (!tools::parse_ipv4(bind_text, &session_at.ip)) {
      std::fprintf(stderr, "lxguard run: --session-bind: expected an IPv4 address, got '%s'\n", bind_text.c_str());
      return 2;
    }
    session_at.port = static_cast<std::uint16_t>(*session_port);
    if (!alerts.open(args->get("send"), setup->config(), key, static_cast<std::uint16_t>(*key_id), session_at,
                     &error)) {
      std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
      return 2;
    }
  }

  std::int64_t frames = 0;
  std::uint64_t t0_us = steady_us();
  if (alerts.is_open()) {
    alerts.set_clock(t0_us);
    if (!alerts.wait_for_session(t0_us, static_cast<std::uint64_t>(*session_wait_ms), &error)) {
      std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
      return 1;
    }
    if (*session_wait_ms > 0 && !alerts.in_session())
      std::fprintf(stderr, "lxguard run: no train opened a session within %lld ms: sending no-session "
                   "heartbeats only (is lxguard listen --peer aimed at the session port?)\n",
                   static_cast<long long>(*session_wait_ms));
  }
  bool send_failed = false;
  auto emit = [&](const FrameReport* r, std::uint64_t node_time_us) {
    if (!r) return;
    std::string line = tools::frame_report_json(*r);
    line += '\n';
    std::fputs(line.c_str(), stdout);
    ++frames;
    if (alerts.is_open()) {
      Alert a;
      fill_alert(*r, &a);
      // The session's freshness is judged against the train's clock: the node's clock is the
      // real one here, also when a capture is replayed (its own timestamps would run ahead).
      (void)node_time_us;
      const std::uint64_t now = steady_us() - t0_us + 1;
      if (!alerts.service(0, &error) && !send_failed) {
        std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
        send_failed = true;
      }
      if (!alerts.send(a, now, &error) && !send_failed) {
        std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
        send_failed = true;
      }
    }
  };

  if (from_pcap) {
    tools::CaptureFile file;
    if (!file.open(args->get("pcap"), &error, args->has("raw") ? kVlp16PacketBytes : 0)) {
      std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
      return 2;
    }
    UdpDatagram d;
    std::uint64_t ts_ns = 0, first_ns = 0;
    bool have_first = false;
    bool flushed = false;
    while (frames < *max_frames && file.next_datagram(pipeline.settings().net, &d, &ts_ns)) {
      if (!have_first) {
        first_ns = ts_ns;
        have_first = true;
      }
      // This datagram came after the silence: the node has flushed what it had collected.
      if (*flush_after > 0 && !flushed && file.net_counters().frames > static_cast<std::uint64_t>(*flush_after)) {
        flushed = true;
        emit(pipeline.flush(), 1 + (ts_ns - first_ns) / 1000);
        if (frames >= *max_frames) break;
      }
      // Replay: the node clock follows the capture's own timestamps.
      emit(pipeline.on_datagram(d.kind, d.payload), 1 + (ts_ns - first_ns) / 1000);
    }
    if (frames < *max_frames) emit(pipeline.flush(), 1 + (ts_ns - first_ns) / 1000);
    if (args->has("summary")) print_counters(file.net_counters(), pipeline, stderr);
    if (!file.end_error().empty()) {
      std::fprintf(stderr, "lxguard run: %s\n", file.end_error().c_str());
      return 1;
    }
    if (const std::string why = file.wrong_source_error(); !why.empty()) {
      std::fprintf(stderr, "lxguard run: %s\n", why.c_str());
      return 1;
    }
  } else {
    tools::UdpSource src;
    if (!src.open(static_cast<std::uint16_t>(*udp_port), &error, args->get("bind", "0.0.0.0"))) {
      std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
      return 2;
    }
    std::uint64_t last_data_us = steady_us();
    bool silent = false;
    while (frames < *max_frames) {
      tools::ReceivedDatagram d;
      const int got = src.receive(&d, alerts.is_open() ? 10 : 100, &error);
      const std::uint64_t now = steady_us() - t0_us + 1;
      if (got < 0) {
        std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
        return 1;
      }
      if (got == 1 && !d.oversized) {
        const std::size_t before = pipeline.net_counters().dropped.total();
        const FrameReport* r = pipeline.on_received_datagram(
            d.source_ip, static_cast<std::uint16_t>(*udp_port), d.payload);
        if (pipeline.net_counters().dropped.total() == before) {  // from the lidar
          last_data_us = steady_us();
          silent = false;
        }
        emit(r, now);
      }
      if (!silent && steady_us() - last_data_us > static_cast<std::uint64_t>(*silence_ms) * 1000) {
        silent = true;  // a silent lidar is a fault, never "clear": say so once per silent spell
        std::printf("{\"state\":\"fault\",\"alarm\":false,\"fault\":\"lidar_silent\","
                    "\"fault_reason\":\"no lidar data for %lld ms\",\"objects\":[]}\n",
                    static_cast<long long>(*silence_ms));
        std::fflush(stdout);
      }
      if (alerts.is_open() && !alerts.service(0, &error) && !send_failed) {
        std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
        send_failed = true;
      }
      if (alerts.heartbeat_due(now)) {
        Alert a;
        a.state = silent ? NodeState::kFault : (pipeline.has_background() ? NodeState::kMonitor
                                                                           : NodeState::kCalibrating);
        a.fault = silent ? FaultCode::kLidarSilent : FaultCode::kNone;
        if (!alerts.send(a, now, &error) && !send_failed) {
          std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
          send_failed = true;
        }
      }
    }
  }
  std::fflush(stdout);
  if (from_udp && args->has("summary")) print_counters(pipeline.net_counters(), pipeline, stderr);
  const Status model = pipeline.sweep().model_status();
  if (!model.is_ok()) {
    std::fprintf(stderr, "lxguard run: %s: %s\n", args->get("pcap", "input").c_str(), model.reason());
    return 1;
  }
  return send_failed ? 1 : 0;
}

}  // namespace lxg::cli
