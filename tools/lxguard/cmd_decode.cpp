// lxguard decode: a VLP-16 capture as CSV points (one frame = one rotation, split where the
// azimuth wraps), or a summary of the stream and of every rejection counter.
#include <charconv>
#include <cstdio>
#include <string>
#include <vector>

#include "lxguard/ingest/sweep.h"
#include "tools/lib/args.h"
#include "tools/lib/pcap_reader.h"
#include "tools/lxguard/commands.h"

namespace lxg::cli {
namespace {

const char* return_name(ReturnKind k) {
  switch (k) {
    case ReturnKind::kStrongest: return "strongest";
    case ReturnKind::kLast: return "last";
    case ReturnKind::kSecond: return "second";
    case ReturnKind::kLastAndStrongest: return "last_strongest";
  }
  return "?";
}

// Fast CSV writer: std::to_chars into a buffer flushed in large blocks.
class CsvOut {
 public:
  ~CsvOut() { flush(); }
  void num(long long v) {
    char tmp[24];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ptr);
  }
  void str(const char* s) { buf_ += s; }
  void ch(char c) {
    buf_ += c;
    if (c == '\n' && buf_.size() > (1 << 16)) flush();
  }
  void flush() {
    if (!buf_.empty()) std::fwrite(buf_.data(), 1, buf_.size(), stdout);
    buf_.clear();
  }

 private:
  std::string buf_;
};

struct Totals {
  std::uint32_t frames = 0, full_rotations = 0;
  std::uint64_t points = 0;
  std::uint32_t lost = 0;
  bool have_position = false;
  PositionPacket last_position;
  std::string last_nmea;
};

void write_frame(const Frame& f, CsvOut* out, bool csv, Totals* t) {
  ++t->frames;
  if (f.stats.coverage_pct == 100) ++t->full_rotations;
  t->points += f.points.size();
  t->lost += f.stats.lost_packets;
  if (!csv) return;
  for (const Point& p : f.points) {
    out->num(f.stats.index);
    out->ch(',');
    out->num(p.laser);
    out->ch(',');
    out->num(p.azimuth_cdeg);
    out->ch(',');
    out->num(p.distance_mm);
    out->ch(',');
    out->num(p.x_mm);
    out->ch(',');
    out->num(p.y_mm);
    out->ch(',');
    out->num(p.z_mm);
    out->ch(',');
    out->num(p.reflectivity);
    out->ch(',');
    out->str(return_name(p.return_kind));
    out->ch('\n');
  }
}

}  // namespace

int cmd_decode(int argc, char** argv) {
  int code = 0;
  auto args = tools::parse_or_exit(
      argc, argv, "(--pcap F | --raw F) [--summary] [--source-ip A] [--data-port P] [--position-port P]",
      "Decodes VLP-16 / Puck Hi-Res data packets to CSV points, one row per return:\n"
      "  frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return\n"
      "A frame is one rotation, split where the interpolated azimuth passes 0; zero distances\n"
      "are skipped; return is strongest, last, second or last_strongest (dual mode, one return).\n"
      "Coordinates in mm in the sensor frame (no pose, no crop). HDL-32E and VLP-32C captures are\n"
      "refused with the reason. --summary prints model, return mode, rpm, frames, packets, points\n"
      "and every counter instead of the CSV.",
      {{"pcap", "F", "pcap or pcapng capture (Ethernet link type)"},
       {"raw", "F", "raw file of 1206-byte payloads back to back (vlp16-go recording.bin)"},
       {"summary", nullptr, "print the summary instead of the CSV"},
       {"source-ip", "A", "accept only datagrams from this address (default: any)"},
       {"data-port", "P", "data port (default 2368)"},
       {"position-port", "P", "position port (default 8308)"}},
      &code);
  if (!args) return code;
  std::string err;
  const bool has_pcap = args->has("pcap"), has_raw = args->has("raw");
  if (has_pcap == has_raw) {
    std::fprintf(stderr, "lxguard decode: give exactly one of --pcap F or --raw F\n");
    return 2;
  }
  if (!args->positional().empty()) {
    std::fprintf(stderr, "lxguard decode: unexpected argument '%s'\n", args->positional()[0].c_str());
    return 2;
  }
  NetConfig net;
  net.source_ip = 0;
  if (args->has("source-ip") && !parse_ipv4(args->get("source-ip").c_str(), &net.source_ip)) {
    std::fprintf(stderr, "lxguard decode: --source-ip: expected a dotted IPv4 address, got '%s'\n",
                 args->get("source-ip").c_str());
    return 2;
  }
  auto dport = args->get_int("data-port", 2368, 1, 65535, &err);
  auto pport = dport ? args->get_int("position-port", 8308, 1, 65535, &err) : std::nullopt;
  if (!dport || !pport) {
    std::fprintf(stderr, "lxguard decode: %s\n", err.c_str());
    return 2;
  }
  net.data_port = static_cast<std::uint16_t>(*dport);
  net.position_port = static_cast<std::uint16_t>(*pport);
  const std::string path = has_pcap ? args->get("pcap") : args->get("raw");
  tools::CaptureFile file;
  if (!file.open(path, &err, has_raw ? kVlp16PacketBytes : 0)) {
    std::fprintf(stderr, "lxguard decode: %s\n", err.c_str());
    return 2;
  }

  static std::vector<Point> buffer(kMaxFramePoints);
  static Sweep sweep;
  SweepConfig cfg;
  cfg.fov = FovWindow::full();
  cfg.crop = CropBox::everything();
  if (const Status s = sweep.configure(cfg, Span<Point>(buffer.data(), buffer.size())); !s) {
    std::fprintf(stderr, "lxguard decode: %s\n", s.reason());
    return 1;
  }
  const bool summary = args->has("summary");
  CsvOut out;
  if (!summary) out.str("frame,laser,azimuth_cdeg,distance_mm,x_mm,y_mm,z_mm,reflectivity,return\n");
  Totals t;
  UdpDatagram d;
  while (file.next_datagram(net, &d)) {
    if (d.kind == PayloadKind::kPosition) {
      PositionPacket pos;
      if (sweep.feed_position(d.payload, &pos)) {
        t.have_position = true;
        t.last_position = pos;
        t.last_nmea = pos.nmea ? std::string(pos.nmea, pos.nmea_length) : "";
      }
      continue;
    }
    const FeedResult r = sweep.feed(d.payload);
    if (r.frame) write_frame(*r.frame, &out, !summary, &t);
  }
  if (const Frame* f = sweep.flush()) write_frame(*f, &out, !summary, &t);
  out.flush();

  const Status model = sweep.model_status();
  const ModelIdentifier& id = sweep.identifier();
  if (!file.end_error().empty()) std::fprintf(stderr, "lxguard decode: warning: %s\n", file.end_error().c_str());
  if (summary) {
    std::printf("file: %s\nformat: %s\n", path.c_str(), capture_format_name(file.reader().format()));
    if (id.state() == IdState::kPending)
      std::printf("model: unidentified (%s)\n", id.reason());
    else
      std::printf("model: %s%s (product id 0x%02x)\n", model_name(id.model()),
                  id.state() == IdState::kRefused ? " (refused)" : "", id.product());
    std::printf("return_mode: %s\n", sweep.counters().data_packets ? return_mode_name(sweep.last_mode()) : "none");
    std::printf("rpm: %u\nframes: %u\nfull_rotations: %u\npackets: %u\nposition_packets: %u\npoints: %llu\n",
                sweep.stream_rpm(), t.frames, t.full_rotations, sweep.counters().data_packets,
                sweep.counters().position_packets, static_cast<unsigned long long>(t.points));
    if (t.have_position)
      std::printf("pps: %s\nnmea: %s\n", pps_status_name(t.last_position.pps),
                  t.last_nmea.empty() ? "(none)" : t.last_nmea.c_str());
    auto line = [](const char* group) {
      return [group](const char* name, std::uint32_t v) { std::printf("%s.%s: %u\n", group, name, v); };
    };
    file.reader().dropped().for_each(line("capture"));
    file.net_counters().for_each(line("net"));
    sweep.counters().for_each(line("vlp16"));
    sweep.events().for_each(line("sweep"));
  }
  if (!model) {
    std::fprintf(stderr, "lxguard decode: %s: refused: %s\n", path.c_str(), model.reason());
    return 1;
  }
  if (sweep.counters().data_packets == 0) {
    std::fprintf(stderr, "lxguard decode: %s: no VLP-16 data packets (%u datagrams to port %u)\n", path.c_str(),
                 file.net_counters().data_datagrams, net.data_port);
    return 1;
  }
  return 0;
}

}  // namespace lxg::cli
