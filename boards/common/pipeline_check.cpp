#include "boards/common/pipeline_check.h"

#include <cstdint>
#include <cstring>

#include "boards/common/print.h"
#include "lxguard/site/config.h"
#include "lxguard/ingest/geom.h"
#include "lxguard/link/message.h"
#include "lxguard/link/session.h"
#include "lxguard/ingest/net.h"
#include "lxguard/app/pipeline.h"
#include "lxguard/image/raster_map.h"

namespace lxg::fw {
namespace {

// Stream geometry: 600 rpm-like, 40 cdeg per block (two 16-laser sequences, 20 cdeg apart),
// starting outside the default field of view [270, 90) deg so that frame 0 is whole.
constexpr std::uint32_t kStartCdeg = 26000;
constexpr std::uint32_t kBlockCdeg = 40;
constexpr std::uint32_t kPacketNs = 1327104;  // 24 firing sequences of 55.296 us
constexpr std::uint32_t kStartUs = 1000000000u;
constexpr std::uint32_t kMaxPackets = 200;    // two rotations need ~115

// The scene (horizontal ranges in mm, azimuths in cdeg).
constexpr std::uint32_t kPostRangeMm = 12000;
constexpr std::uint32_t kPostSpacingCdeg = 2000;
constexpr std::uint32_t kPostWidthCdeg = 60;
constexpr std::uint32_t kTargetRangeMm = 6000;
constexpr std::uint32_t kTargetFromCdeg = 35500, kTargetToCdeg = 35950;  // -5 .. -0.5 deg
constexpr std::uint32_t kTargetAfterCdeg = 36000;  // only once the stream has turned once
constexpr std::uint32_t kTargetMaxRangeMm = 9000;  // tells target returns from the posts'

constexpr std::size_t kHeaderBytes = 14 + 20 + 8;
constexpr std::size_t kFrameBytes = kHeaderBytes + kVlp16PacketBytes;

constexpr std::uint8_t kSelfTestKey[kMinKeyBytes] = {
    0x73, 0x65, 0x6c, 0x66, 0x2d, 0x74, 0x65, 0x73, 0x74, 0x20, 0x6f, 0x6e, 0x6c, 0x79, 0x3a, 0x20,
    0x6e, 0x6f, 0x74, 0x20, 0x61, 0x20, 0x6e, 0x6f, 0x64, 0x65, 0x20, 0x6b, 0x65, 0x79, 0x2e, 0x01};

Pipeline g_pipeline;  // static, as the node keeps it
std::uint8_t g_frame[kFrameBytes];
std::uint8_t g_message[kMaxMessageBytes];
Alert g_alert;
Alert g_received;
SessionNode g_node;     // static, as the node keeps them
SessionTrain g_train;
SessionTrain g_fresh_train;
std::uint8_t g_reply[kMaxSessionFrameBytes];
std::uint8_t g_frame_out[kMaxSessionFrameBytes];


// Ethernet II, IPv4 from 192.168.1.201 (checksummed), UDP 2368 -> 2368 without checksum: what a
// VLP-16 sends.
void write_headers(std::uint8_t* f) {
  static constexpr std::uint8_t kEth[14] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x60, 0x76,
                                            0x88, 0x00, 0x00, 0x01, 0x08, 0x00};
  std::memcpy(f, kEth, sizeof kEth);
  std::uint8_t* ip = f + 14;
  static constexpr std::uint8_t kIp[20] = {0x45, 0, 0, 0, 0, 0, 0x40, 0, 0x40, 17, 0, 0,
                                           192,  168, 1, 201, 255, 255, 255, 255};
  std::memcpy(ip, kIp, sizeof kIp);
  store_be16(ip + 2, static_cast<std::uint16_t>(20 + 8 + kVlp16PacketBytes));
  store_be16(ip + 10, static_cast<std::uint16_t>(ones_complement_finish(ones_complement_add(0, ByteSpan(ip, 20)))));
  std::uint8_t* udp = ip + 20;
  store_be16(udp, 2368);
  store_be16(udp + 2, 2368);
  store_be16(udp + 4, static_cast<std::uint16_t>(8 + kVlp16PacketBytes));
  store_be16(udp + 6, 0);
}

struct Raw {
  std::uint16_t post[kLasers];    // 2 mm units for the post range, 0 where no post return
  std::uint16_t target[kLasers];  // likewise for the target
};

// Distance (2 mm units) of a return at horizontal range r_mm for each laser: the inverse of
// geom's r_xy = raw * 2cos(w).
Raw make_raw_table() {
  Raw t{};
  for (std::size_t l = 0; l < kLasers; ++l) {
    const std::int16_t elev = kVlp16Geometry.elevation_cdeg[l];
    const auto c = static_cast<std::uint64_t>(kVlp16Geometry.cos2_q24[l]);
    const auto raw = [c](std::uint64_t r_mm) { return static_cast<std::uint16_t>(((r_mm << 24) + c / 2) / c); };
    if (elev >= -700 && elev <= -300) t.post[l] = raw(kPostRangeMm);      // lasers -7, -5, -3 deg
    if (elev <= -100) t.target[l] = raw(kTargetRangeMm);                  // 1.75 m tall from the road
  }
  return t;
}

// Packet p of the stream; returns the target returns it holds.
std::uint32_t write_packet(std::uint32_t p, const Raw& raw, std::uint8_t* payload) {
  std::uint32_t target_returns = 0;
  for (std::uint32_t b = 0; b < kBlocksPerPacket; ++b) {
    const std::uint32_t offset = (p * kBlocksPerPacket + b) * kBlockCdeg;
    const std::uint32_t az = (kStartCdeg + offset) % kFullTurnCdeg;
    put_block_header(payload, b, static_cast<std::uint16_t>(az));
    for (std::uint32_t c = 0; c < kChannelsPerBlock; ++c) {
      const std::uint32_t a = (az + (c / kLasers) * (kBlockCdeg / 2)) % kFullTurnCdeg;
      const std::size_t l = c % kLasers;
      std::uint16_t d = 0;
      const bool in_view = a >= 27000 + 2000 || a <= 9000 - 2000;  // +-70 deg: posts stay in the CR
      if (offset >= kTargetAfterCdeg && a >= kTargetFromCdeg && a <= kTargetToCdeg && raw.target[l] != 0) {
        d = raw.target[l];
        ++target_returns;
      } else if (in_view && a % kPostSpacingCdeg < kPostWidthCdeg) {
        d = raw.post[l];
      }
      put_record(payload, b, c, d, d ? 40 : 0);
    }
  }
  const std::uint32_t t_us = kStartUs + static_cast<std::uint32_t>(static_cast<std::uint64_t>(p) * kPacketNs / 1000);
  put_packet_trailer(payload, t_us, ReturnMode::kStrongest, kProductVlp16);
  return target_returns;
}

struct Seen {
  bool background_frame = false;  // frame 0: calibrating, no fault, background set
  bool detected = false;          // frame 1 checks, below
  bool target_points = false;
  bool tracked_alarm = false;
  bool alert_verified = false;
  bool session_verified = false;
  std::uint32_t points = 0;
  Object object;
};

// The same alert through a secure session (session.h) on this board: challenge, answer,
// confirm, the alert verifies at the train; a fresh train (a recording replayed) rejects it.
bool check_session(const Object& object) {
  TrainSettings ts;
  ts.node_id = 1;
  static constexpr std::uint8_t kSeed[32] = {0x5e, 0x1f, 0x7e, 0x57};  // a test seed, not random
  const ByteSpan key(kSelfTestKey, sizeof kSelfTestKey);
  if (!g_node.init(1, 1, 1, key) || !g_train.init(ts, 1, key, ByteSpan(kSeed, sizeof kSeed), 0) ||
      !g_fresh_train.init(ts, 1, key, ByteSpan(kSeed, sizeof kSeed), 0))
    return false;
  const auto challenge = g_train.poll(10, MutableByteSpan(g_frame_out, sizeof g_frame_out));
  if (!challenge || *challenge == 0) return false;
  const auto answer = g_node.on_datagram(ByteSpan(g_frame_out, *challenge), 5000, MutableByteSpan(g_reply, sizeof g_reply));
  if (!answer || *answer == 0) return false;
  if (g_train.accept(ByteSpan(g_reply, *answer), 20, &g_received).event != TrainEvent::kSessionOpen) return false;
  const auto confirm = g_train.poll(30, MutableByteSpan(g_frame_out, sizeof g_frame_out));
  if (!confirm || *confirm == 0) return false;
  if (!g_node.on_datagram(ByteSpan(g_frame_out, *confirm), 5020, MutableByteSpan(g_reply, sizeof g_reply)) ||
      !g_node.in_session())
    return false;
  const auto n = g_node.send(g_alert, 5100, MutableByteSpan(g_frame_out, sizeof g_frame_out));
  if (!n) return false;
  if (g_fresh_train.accept(ByteSpan(g_frame_out, *n), 120, &g_received).event == TrainEvent::kAlert) return false;
  return g_train.accept(ByteSpan(g_frame_out, *n), 120, &g_received).event == TrainEvent::kAlert && g_received.alarm &&
         g_received.objects.size() == 1 && g_received.objects[0].bbox_mm == object.bbox_mm;
}

// Frame 1: one object holding every target return, tracked, alarm raised; its alert verifies.
void check_target_frame(const FrameReport& r, std::uint32_t target_returns, const PipelineSettings& s, Seen* seen) {
  std::uint32_t target_points = 0;
  bool inside = r.objects.size() == 1;
  for (const Point& p : g_pipeline.last_points()) {
    if (p.distance_mm >= kTargetMaxRangeMm) continue;
    ++target_points;
    Pixel px{};
    if (!inside || !map_point(s.map, p.x_mm, p.z_mm, &px)) {
      inside = false;
      continue;
    }
    const Object& o = r.objects[0];
    inside = inside && px.col >= o.box_x && px.col < o.box_x + o.box_w && px.row >= o.box_y && px.row < o.box_y + o.box_h;
  }
  seen->target_points = target_points == target_returns && target_returns > 0;
  seen->detected = r.state == NodeState::kMonitor && r.fault == FaultCode::kNone && inside &&
                   r.objects[0].points >= target_points;
  if (r.objects.size() == 1) seen->object = r.objects[0];
  seen->points = target_points;
  seen->tracked_alarm = r.alarm && r.object_ids.size() == 1 && r.object_ids[0] != 0;

  fill_alert(r, &g_alert);
  AlertSender sender;
  Receiver receiver;
  ReceiverSettings rs;
  rs.expected_node = 1;
  if (!sender.init(ByteSpan(kSelfTestKey, sizeof kSelfTestKey), 1, 1) ||
      !receiver.init(rs, ByteSpan(kSelfTestKey, sizeof kSelfTestKey), 0))
    return;
  const auto n = sender.send(g_alert, 1000, MutableByteSpan(g_message, sizeof g_message));
  if (!n) return;
  const Reject verdict = receiver.accept(ByteSpan(g_message, *n), 2000, &g_received);
  seen->alert_verified = verdict == Reject::kNone && g_received.alarm && g_received.objects.size() == 1 &&
                         g_received.objects[0].bbox_mm == seen->object.bbox_mm;
  seen->session_verified = check_session(seen->object);
}

}  // namespace

void pipeline_self_checks(SelfCheck& checks) {
  PipelineSettings settings;
  Config config;            // the paper's defaults, 160 x 160
  config.background.frame = 0;
  const bool configured = pipeline_settings(config, &settings).is_ok() && g_pipeline.configure(settings).is_ok();
  checks.expect(configured, "pipeline: configured from the default config");
  if (!configured) return;

  const Raw raw = make_raw_table();
  write_headers(g_frame);
  Seen seen;
  std::uint32_t target_returns = 0, packets = 0;
  for (std::uint32_t p = 0; p < kMaxPackets; ++p) {
    target_returns += write_packet(p, raw, g_frame + kHeaderBytes);
    ++packets;
    const FrameReport* r = g_pipeline.on_ethernet_frame(ByteSpan(g_frame, sizeof g_frame));
    if (r == nullptr) continue;
    if (r->frame == 0) {
      seen.background_frame = r->state == NodeState::kCalibrating && r->fault == FaultCode::kNone &&
                              g_pipeline.has_background() && r->sweep.coverage_pct == 100;
      continue;
    }
    check_target_frame(*r, target_returns, settings, &seen);
    break;
  }
  checks.expect(g_pipeline.net_counters().data_datagrams == packets, "pipeline: every frame accepted by net");
  checks.expect(seen.background_frame, "pipeline: frame 0 whole, taken as the golden background");
  checks.expect(seen.target_points, "pipeline: every target return decoded into frame 1's CR points");
  checks.expect(seen.detected, "pipeline: frame 1 has one object whose box holds the target");
  checks.expect(seen.tracked_alarm, "pipeline: the object is tracked and raises the alarm");
  checks.expect(seen.alert_verified, "message: the frame's alert encodes, authenticates and verifies");
  checks.expect(seen.session_verified, "session: handshake, the alert verifies in the session, not at a fresh train");
  print("pipeline: ");
  print_u32(packets);
  print(" packets, frame 1: object box ");
  print_u32(seen.object.box_x);
  print(",");
  print_u32(seen.object.box_y);
  print(" ");
  print_u32(seen.object.box_w);
  print("x");
  print_u32(seen.object.box_h);
  print(" px, ");
  print_u32(seen.object.points);
  print(" points (target ");
  print_u32(seen.points);
  print(")\n");
}

}  // namespace lxg::fw
