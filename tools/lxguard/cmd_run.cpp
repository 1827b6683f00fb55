// lxguard run: the node's detection pipeline on a capture or on live UDP, one JSON line per
// frame (tools/lib/report_json.h), optionally sending the authenticated alerts.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "lxguard/link/message.h"
#include "lxguard/app/pipeline.h"
#include "tools/lib/args.h"
#include "tools/lib/config_json.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lib/report_json.h"
#include "tools/lib/run_setup.h"
#include "tools/lib/udp_send.h"
#include "tools/lib/udp_source.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

// Sends one alert per frame, and heartbeats in between when the input is live.
class AlertOutput {
 public:
  bool open(const std::string& host_port, const Config& cfg, const std::string& key_path,
            std::string* error) {
    std::vector<std::uint8_t> key;
    if (!tools::read_key_file(key_path, &key, error)) return false;
    const auto boot_epoch = static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::seconds>(
            std::chrono::system_clock::now().time_since_epoch()).count());
    Status s = sender_.init(ByteSpan(key.data(), key.size()), cfg.node.id, boot_epoch,
                            cfg.uplink.heartbeat_ms);
    if (!s.is_ok()) {
      *error = std::string("--send: ") + s.reason();
      return false;
    }
    if (!udp_.open_host_port(host_port, error)) return false;
    open_ = true;
    return true;
  }
  bool is_open() const { return open_; }
  bool heartbeat_due(std::uint64_t now_us) const { return open_ && sender_.heartbeat_due(now_us); }

  bool send(Alert& a, std::uint64_t now_us, std::string* error) {
    std::uint8_t buf[kMaxMessageBytes];
    auto n = sender_.send(a, now_us, MutableByteSpan(buf, sizeof buf));
    if (!n.is_ok()) {
      *error = std::string("alert: ") + n.status().reason();
      return false;
    }
    ++sent_;
    return udp_.send(buf, *n, error);
  }
  std::uint64_t sent() const { return sent_; }

 private:
  AlertSender sender_;
  tools::UdpSender udp_;
  bool open_ = false;
  std::uint64_t sent_ = 0;
};

std::uint64_t steady_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::steady_clock::now().time_since_epoch()).count());
}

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
      "background.mode \"golden\" (default) takes frame background.frame, as the paper does;\n"
      "\"learned\" learns the site's scatter from background.calibration_frames sweeps from\n"
      "that frame on (see lxguard calibrate). Frames until then are reported as \"calibrating\";\n"
      "a refused calibration is a \"background\" fault and starts again. A fault (lost\n"
      "coverage, overload, silent lidar) is reported as state \"fault\", never as clear.",
      {{"pcap", "F", "read a pcap/pcapng capture (or raw 1206-byte records with --raw)"},
       {"raw", nullptr, "F is raw 1206-byte payloads back to back (vlp16-go recording.bin)"},
       {"udp", "PORT", "receive live lidar data on this UDP port"},
       {"bind", "ADDR", "with --udp: the local address to bind (default 0.0.0.0)"},
       {"config", "C", "JSON config (ARCHITECTURE.md); defaults are the paper's values"},
       {"background", "B", "golden background: a calibration file from lxguard calibrate, or a PGM raster"},
       {"send", "HOST:PORT", "send the authenticated alert of every frame (and heartbeats) here"},
       {"key", "K", "the node key file (default: node.key_file of the config)"},
       {"frames", "N", "stop after N frames"},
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
  if (!max_frames || !silence_ms || !udp_port) {
    std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
    return 2;
  }

  auto setup = tools::RunSetup::create(args->get("config"), args->get("background"), &error);
  if (!setup) {
    std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
    return 2;
  }
  Pipeline& pipeline = setup->pipeline();

  AlertOutput alerts;
  if (args->has("send")) {
    const std::string key = args->has("key") ? args->get("key")
                                             : tools::resolve_key_file(args->get("config"), setup->config());
    if (!alerts.open(args->get("send"), setup->config(), key, &error)) {
      std::fprintf(stderr, "lxguard run: %s\n", error.c_str());
      return 2;
    }
  }

  std::int64_t frames = 0;
  std::uint64_t t0_us = steady_us();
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
      if (!alerts.send(a, node_time_us, &error) && !send_failed) {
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
    while (frames < *max_frames && file.next_datagram(pipeline.settings().net, &d, &ts_ns)) {
      if (!have_first) {
        first_ns = ts_ns;
        have_first = true;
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
    const NetCounters& net = file.net_counters();
    if (net.data_datagrams == 0 && net.dropped[NetDrop::kWrongSource] > 0) {
      // Never let a filter mismatch pass for an empty, quiet scene.
      std::fprintf(stderr,
                   "lxguard run: %s: no data from the configured lidar (lidar.source_ip); %u "
                   "datagrams came from other sources (set lidar.source_ip, or 0.0.0.0 for any)\n",
                   args->get("pcap").c_str(), net.dropped[NetDrop::kWrongSource]);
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
      const int got = src.receive(&d, 100, &error);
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
