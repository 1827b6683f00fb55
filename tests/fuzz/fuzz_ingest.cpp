// libFuzzer target over the whole ingest path: capture parsing (pcap / pcapng), net (Ethernet /
// IPv4 / UDP), vlp16 (data and position packets, model identification) and sweep (frame assembly,
// Cartesian conversion, crop, pose), with invariants checked on every frame.
//
// Input layout: byte 0 selects a mode, the rest is the data:
//   mode % 4 == 0: a sequence of UDP payloads, each prefixed by a 2-byte little-endian length
//                  (lengths above what is left are clamped), fed to Sweep::feed / feed_position;
//   mode % 4 == 1: one Ethernet frame per length-prefixed chunk, through net then the sweep;
//   mode % 4 == 2: a capture file (pcap / pcapng) through the whole chain;
//   mode % 4 == 3: like 0, but each payload is the previous one with a few bytes replaced, so
//                  streams of nearly valid packets reach the frame logic.
// Bits 2..3 of the mode pick the window (full circle, the paper's 270..90, a narrow one, a
// near-full one), bit 4 a mounting pose.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "lxguard/ingest/capture.h"
#include "lxguard/ingest/net.h"
#include "lxguard/ingest/sweep.h"
#include "lxguard/ingest/vlp16.h"

using namespace lxg;

namespace {

Point g_buffer[4096];
Sweep g_sweep;

void check(bool ok) {
  if (!ok) std::abort();
}

void check_frame(const Frame* f, const SweepConfig& cfg) {
  if (!f) return;
  check(f->points.size() <= sizeof g_buffer / sizeof g_buffer[0]);
  check(f->points.size() == f->stats.points);
  check(f->stats.coverage_pct <= 100);
  check(f->stats.covered_cdeg <= cfg.fov.width_cdeg());
  for (const Point& p : f->points) {
    check(p.laser < 16);
    check(p.distance_mm != 0 && p.distance_mm <= 131070);
    check(p.azimuth_cdeg < 36000);
    check(cfg.fov.contains(p.azimuth_cdeg));
    check(cfg.crop.contains(p.x_mm, p.y_mm, p.z_mm));
  }
}

void feed_payload(ByteSpan payload, bool position, const SweepConfig& cfg) {
  if (position) {
    PositionPacket pos;
    if (g_sweep.feed_position(payload, &pos) && pos.nmea) check(pos.nmea_length > 0 && pos.nmea_length < 128);
    return;
  }
  const FeedResult r = g_sweep.feed(payload);
  check_frame(r.frame, cfg);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  SweepConfig cfg;
  const FovWindow windows[4] = {FovWindow::full(), FovWindow{27000, 9000}, FovWindow{100, 300}, FovWindow{12345, 12000}};
  cfg.fov = windows[(mode >> 2) & 3];
  cfg.crop = (mode & 0x20) ? CropBox{} : CropBox::everything();
  if (mode & 0x10) {
    const double rot[3] = {1.5, -2.0, 33.0};
    const std::int32_t tr[3] = {100, -2000, 1500};
    cfg.pose = *make_pose(rot, tr);
  }
  check(g_sweep.configure(cfg, Span<Point>(g_buffer)).is_ok());
  NetConfig net;
  net.source_ip = 0;
  NetCounters nc;
  std::uint32_t offered = 0;

  if ((mode & 3) == 2) {
    CaptureReader r;
    if (r.open(ByteSpan(data, size))) {
      CaptureRecord rec;
      while (r.next(&rec)) {
        check(rec.data.data() >= data && rec.data.data() + rec.data.size() <= data + size);
        UdpDatagram d;
        if (parse_frame(rec.data, net, &nc, &d)) {
          ++offered;
          feed_payload(d.payload, d.kind == PayloadKind::kPosition, cfg);
        }
      }
    }
  } else {
    std::vector<std::uint8_t> prev;
    std::size_t o = 0;
    while (o + 2 <= size) {
      std::size_t n = static_cast<std::size_t>(data[o] | (data[o + 1] << 8));
      o += 2;
      // Lengths near 1206/512 are likely: map the top bit to the packet sizes.
      if (n & 0x8000) n = (n & 1) ? 512 : 1206;
      if (n > size - o) n = size - o;
      std::vector<std::uint8_t> chunk(data + o, data + o + n);  // exact size: ASan sees overreads
      o += n;
      if ((mode & 3) == 3 && !prev.empty()) {
        std::vector<std::uint8_t> next = prev;
        for (std::size_t i = 0; i + 2 < chunk.size() && i < 24; i += 3)
          next[static_cast<std::size_t>(chunk[i] | chunk[i + 1] << 8) % next.size()] = chunk[i + 2];
        chunk = next;
      }
      if ((mode & 3) == 1) {
        UdpDatagram d;
        if (parse_frame(ByteSpan(chunk.data(), chunk.size()), net, &nc, &d)) {
          check(d.payload.data() >= chunk.data() && d.payload.data() + d.payload.size() <= chunk.data() + chunk.size());
          ++offered;
          feed_payload(d.payload, d.kind == PayloadKind::kPosition, cfg);
        }
      } else {
        ++offered;
        feed_payload(ByteSpan(chunk.data(), chunk.size()), chunk.size() == 512, cfg);
      }
      prev = chunk;
    }
  }
  check_frame(g_sweep.flush(), cfg);
  const Vlp16Counters& c = g_sweep.counters();
  // Every payload is counted exactly once: decoded, accepted, or dropped under one reason.
  check(std::uint64_t{c.data_packets} + c.position_packets + c.dropped.total() == offered);
  check(nc.frames == nc.data_datagrams + nc.position_datagrams + nc.dropped.total());
  return 0;
}
