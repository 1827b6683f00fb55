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
#include "lxguard/ingest/synthetic.h"

namespace lxg::fw {
namespace {

constexpr std::uint32_t kMaxPackets = 200;  // two rotations need ~115
// The target only once the stream has turned once (frame 0 is the background).
constexpr std::uint32_t kTargetFromPacket = kSyntheticPacketsPerTurn;

constexpr std::uint8_t kSelfTestKey[kMinKeyBytes] = {
    0x73, 0x65, 0x6c, 0x66, 0x2d, 0x74, 0x65, 0x73, 0x74, 0x20, 0x6f, 0x6e, 0x6c, 0x79, 0x3a, 0x20,
    0x6e, 0x6f, 0x74, 0x20, 0x61, 0x20, 0x6e, 0x6f, 0x64, 0x65, 0x20, 0x6b, 0x65, 0x79, 0x2e, 0x01};

std::uint8_t g_frame[kSyntheticFrameBytes];
std::uint8_t g_message[kMaxMessageBytes];
Alert g_alert;
Alert g_received;
SessionNode g_node;     // static, as the node keeps them
SessionTrain g_train;
SessionTrain g_fresh_train;
std::uint8_t g_reply[kMaxSessionFrameBytes];
std::uint8_t g_frame_out[kMaxSessionFrameBytes];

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
void check_target_frame(const Pipeline& pipeline, const FrameReport& r, std::uint32_t target_returns,
                        const PipelineSettings& s, Seen* seen) {
  std::uint32_t target_points = 0;
  bool inside = r.objects.size() == 1;
  for (const Point& p : pipeline.last_points()) {
    if (p.distance_mm >= kSyntheticTargetMaxRangeMm) continue;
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

void pipeline_self_checks(SelfCheck& checks, Pipeline& pipeline) {
  if constexpr (!LXG_WIDE_POINTS) {
    // The firmware's points hold 16-bit coordinates (point.h): a CR they cannot hold is refused
    // by name, never cropped into wrapped coordinates.
    Config beyond;
    beyond.cr.x.max_mm = 40000;
    const Status st = validate(beyond);
    checks.expect(!st.is_ok() && std::strncmp(st.reason(), "cr_mm.x:", 8) == 0,
                  "config: a CR beyond the 16-bit points is refused, naming cr_mm.x");
  }
  if constexpr (kRangeGateBins < kRangeGateTurnBins) {
    // The range gate's tables hold the FoV's window (range_gate.h): a wider FoV with the gate on
    // (the default learned mode) is refused by name.
    Config wide;
    wide.fov.start_cdeg = 0;
    wide.fov.end_cdeg = 30000;
    const Status st = validate(wide);
    checks.expect(!st.is_ok() && std::strncmp(st.reason(), "fov_cdeg:", 9) == 0,
                  "config: a FoV wider than the range gate's tables is refused, naming fov_cdeg");
  }
  PipelineSettings settings;
  Config config;            // the paper's defaults, 160 x 160
  config.background.frame = 0;
  // The paper's chain, which two rotations can check whole: the learned default needs 2N sweeps
  // of calibration, checked by the host and node suites.
  config.background.mode = BackgroundMode::kGolden;
  const bool configured = pipeline_settings(config, &settings).is_ok() && pipeline.configure(settings).is_ok();
  checks.expect(configured, "pipeline: configured from the default config");
  if (!configured) return;

  const SyntheticLidar lidar;
  Seen seen;
  std::uint32_t target_returns = 0, packets = 0;
  for (std::uint32_t p = 0; p < kMaxPackets; ++p) {
    target_returns += lidar.write_frame(p, p >= kTargetFromPacket, MutableByteSpan(g_frame, sizeof g_frame));
    ++packets;
    const FrameReport* r = pipeline.on_ethernet_frame(ByteSpan(g_frame, sizeof g_frame));
    if (r == nullptr) continue;
    if (r->frame == 0) {
      seen.background_frame = r->state == NodeState::kCalibrating && r->fault == FaultCode::kNone &&
                              pipeline.has_background() && r->sweep.coverage_pct == 100;
      continue;
    }
    check_target_frame(pipeline, *r, target_returns, settings, &seen);
    break;
  }
  checks.expect(pipeline.net_counters().data_datagrams == packets, "pipeline: every frame accepted by net");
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
