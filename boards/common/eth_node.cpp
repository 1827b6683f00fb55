#include "boards/common/eth_node.h"

#include <cstdint>
#include <cstring>
#include <new>

#include "boards/common/gem.h"
#include "boards/common/print.h"
#include "hal/clock.h"
#include "hal/eth.h"
#include "lxguard/app/pipeline.h"
#include "lxguard/base/limits.h"
#include "lxguard/link/message.h"
#include "lxguard/site/config.h"

namespace lxg::fw {
namespace {

// Several MB (pipeline.h), built in place when the path runs: a Pipeline is constant-initialised
// with non-zero members, so a static one would sit in .data and in firmware.bin byte for byte;
// this storage is .bss (zeroed at reset, not in the image).
alignas(Pipeline) std::uint8_t g_node_pipeline_storage[sizeof(Pipeline)];
std::uint8_t g_frame[kMaxFrameBytes];

template <std::size_t N>
void print_array(const std::array<std::int32_t, N>& a) {
  print("[");
  for (std::size_t i = 0; i < N; ++i) {
    if (i) print(",");
    print_i32(a[i]);
  }
  print("]");
}

void print_report(const FrameReport& r) {
  print("{\"frame\":");
  print_u32(r.frame);
  print(",\"t_us\":");
  print_u32(r.t_us);
  print(",\"state\":\"");
  print(node_state_name(r.state));
  print("\",\"alarm\":");
  print(r.alarm ? "true" : "false");
  if (r.fault != FaultCode::kNone) {
    print(",\"fault\":\"");
    print(fault_code_name(r.fault));
    print("\"");
  }
  print(",\"objects\":[");
  for (std::size_t i = 0; i < r.objects.size(); ++i) {
    const Object& o = r.objects[i];
    const std::uint32_t id = i < r.object_ids.size() ? r.object_ids[i] : 0;
    const Track* track = nullptr;
    for (const Track& t : r.tracks)
      if (id != 0 && t.id == id) track = &t;
    if (i) print(",");
    print("{\"id\":");
    print_u32(id);
    print(",\"box_px\":[");
    print_u32(o.box_x);
    print(",");
    print_u32(o.box_y);
    print(",");
    print_u32(o.box_w);
    print(",");
    print_u32(o.box_h);
    print("],\"bbox_mm\":");
    print_array(o.bbox_mm);
    print(",\"centroid_mm\":");
    print_array(o.centroid_mm);
    print(",\"size_mm\":");
    print_array(o.size_mm);
    print(",\"velocity_mm_s\":");
    print_array(track ? track->velocity_mm_s : std::array<std::int32_t, 3>{});
    print(",\"points\":");
    print_u32(o.points);
    print("}");
  }
  print("]}\n");
}

void print_counters(const NetCounters& net) {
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
  print(" times");
  print("; net: data ");
  print_u32(net.data_datagrams);
  print(", position ");
  print_u32(net.position_datagrams);
  std::uint32_t dropped = 0;
  net.dropped.for_each([&dropped](const char*, std::uint32_t v) { dropped += v; });
  print(", dropped ");
  print_u32(dropped);
  print("\n");
}

}  // namespace

EthNodeOptions parse_eth_node_options(const char* command_line) {
  EthNodeOptions o;
  const char* at = std::strstr(command_line, "config-at=0x");
  if (at == nullptr) return o;
  std::uint32_t v = 0;
  for (const char* p = at + 12; *p != '\0' && *p != ' '; ++p) {
    const char c = *p;
    const std::uint32_t digit = c >= '0' && c <= '9' ? static_cast<std::uint32_t>(c - '0')
                              : c >= 'a' && c <= 'f' ? static_cast<std::uint32_t>(c - 'a' + 10)
                              : c >= 'A' && c <= 'F' ? static_cast<std::uint32_t>(c - 'A' + 10) : 16u;
    if (digit == 16u) return o;  // not hex: no blob (run_eth_node then says which config it used)
    v = v << 4 | digit;
  }
  o.config_blob_address = v;
  return o;
}

int run_eth_node(const EthNodeOptions& options) {
  Pipeline& pipeline = *new (g_node_pipeline_storage) Pipeline();  // placement: no heap
  PipelineSettings settings;
  Config config;  // the defaults, as `lxguard run` without --config
  Status s;
  if (options.config_blob_address != 0) {
    const auto* blob = reinterpret_cast<const std::uint8_t*>(static_cast<std::uintptr_t>(options.config_blob_address));
    s = decode_config_blob(ByteSpan(blob, kConfigBlobBytes), &config);
    if (!s.is_ok()) {
      print("eth-node: config blob at ");
      print_hex32(options.config_blob_address);
      print(": ");
      print(s.reason());
      print("\n");
      return 1;
    }
    print("eth-node: config from the blob at ");
    print_hex32(options.config_blob_address);
    print("\n");
  }
  if (s.is_ok()) s = pipeline_settings(config, &settings);
  if (s.is_ok()) s = pipeline.configure(settings);
  if (!s.is_ok()) {
    print("eth-node: pipeline: ");
    print(s.reason());
    print("\n");
    return 1;
  }
  hal::EthConfig eth;  // broadcast (the VLP-16's default destination) and the node's address
  s = hal::eth_init(eth);
  if (!s.is_ok()) {
    print("eth-node: ");
    print(s.reason());
    print("\n");
    return 1;
  }
  print("eth-node: receiving (link ");
  print(hal::eth_link_up() ? "up" : "down");
  print(")\n");

  std::uint64_t last_us = hal::clock_now_us();
  bool any = false;
  std::uint32_t sweeps = 0;
  // Node time spent in the pipeline per sweep (every frame's share, the sweep's completion
  // included). Under QEMU -icount shift=0 one microsecond is exactly 1000 guest instructions.
  std::uint64_t sweep_us = 0, total_us = 0, max_us = 0;
  bool silent = false;
  for (;;) {
    std::size_t len = 0;
    const Status r = hal::eth_receive(MutableByteSpan(g_frame, sizeof g_frame), &len);
    const std::uint64_t now = hal::clock_now_us();
    if (r.is_ok()) {
      if (silent) {
        print("eth-node: recovered: frames again after ");
        print_u64((now - last_us) / 1000);
        print(" ms\n");
        silent = false;
      }
      any = true;
      last_us = now;
      const FrameReport* rep = pipeline.on_ethernet_frame(ByteSpan(g_frame, len));
      sweep_us += hal::clock_now_us() - now;
      if (rep != nullptr) {
        print_report(*rep);
        ++sweeps;
        total_us += sweep_us;
        if (sweep_us > max_us) max_us = sweep_us;
        sweep_us = 0;
      }
      continue;
    }
    if (r.code() != StatusCode::kUnavailable) {  // counted by the driver; say it once per drop
      print("eth-node: ");
      print(r.reason());
      print("\n");
      continue;
    }
    const std::uint64_t idle_ms = (now - last_us) / 1000;
    if (any && !silent && idle_ms >= options.silence_fault_ms) {
      print("eth-node: FAULT lidar_silent: no frame for ");
      print_u64(idle_ms);
      print(" ms (node clock)\n");
      silent = true;
    }
    if (any && idle_ms >= options.idle_stop_ms) break;
    if (!any && idle_ms >= options.first_frame_timeout_ms) {
      print("eth-node: no frame within the first-frame timeout\n");
      print_counters(pipeline.net_counters());
      return 1;
    }
  }
  if (const FrameReport* rep = pipeline.flush()) {
    print_report(*rep);
    ++sweeps;
  }
  print("eth-node: stream ended, ");
  print_u32(sweeps);
  print(" sweeps; pipeline per sweep: mean ");
  print_u64(sweeps ? total_us / sweeps : 0);
  print(" us, max ");
  print_u64(max_us);
  print(" us (node clock)\n");
  print_counters(pipeline.net_counters());
  return 0;
}

}  // namespace lxg::fw
