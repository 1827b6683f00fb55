#include "lxguard/link/message.h"

#include <cstring>
#include <limits>

#include "lxguard/base/byte_io.h"

namespace lxg {
namespace {

constexpr std::uint8_t kFlagAlarm = 1u << 0;
constexpr std::uint8_t kFlagLidarTime = 1u << 1;
constexpr std::uint8_t kFlagTruncated = 1u << 2;
constexpr std::uint8_t kFlagWatchdogOff = 1u << 3;
constexpr std::uint8_t kFlagsKnown = kFlagAlarm | kFlagLidarTime | kFlagTruncated | kFlagWatchdogOff;
constexpr std::uint16_t kObjectInCr = 1u << 0;
constexpr std::uint16_t kObjectFlagsKnown = kObjectInCr;

// Offsets of the header fields the receiver reads before it trusts anything (message.h table).
constexpr std::size_t kOffVersion = 4;
constexpr std::size_t kOffCount = 7;
constexpr std::size_t kOffLength = 8;
constexpr std::size_t kOffNode = 12;

// now - node as int64, saturated at both ends: no overflow for any pair of u64 clocks.
std::int64_t clamped_offset(std::uint64_t now_us, std::uint64_t node_us) {
  constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  if (now_us >= node_us) {
    const std::uint64_t d = now_us - node_us;
    return d > kMax ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(d);
  }
  const std::uint64_t d = node_us - now_us;
  return d > kMax ? std::numeric_limits<std::int64_t>::min() : -static_cast<std::int64_t>(d);
}

constexpr std::size_t message_bytes(std::size_t objects) {
  return kAlertHeaderBytes + kAlertObjectBytes * objects + kAlertTagBytes;
}

void write_body(const Alert& a, ByteWriter& w) {
  const std::size_t n = a.objects.size();
  std::uint8_t flags = 0;
  if (a.alarm) flags |= kFlagAlarm;
  if (a.lidar_time_valid) flags |= kFlagLidarTime;
  if (a.objects_truncated) flags |= kFlagTruncated;
  if (a.watchdog_off) flags |= kFlagWatchdogOff;
  w.bytes(kAlertMagic, sizeof(kAlertMagic));
  w.u8(kAlertVersion);
  w.u8(static_cast<std::uint8_t>(a.state));
  w.u8(flags);
  w.u8(static_cast<std::uint8_t>(n));
  w.u16(static_cast<std::uint16_t>(message_bytes(n)));
  w.u16(static_cast<std::uint16_t>(a.fault));
  w.u32(a.node_id);
  w.u64(a.sequence);
  w.u64(a.node_time_us);
  w.u32(a.lidar_t_us);
  w.u32(a.frame);
  w.u8(static_cast<std::uint8_t>(a.link.state));
  w.u8(static_cast<std::uint8_t>(a.link.reason));
  w.u16(a.link.drops);
  w.u32(a.link.lost);
  for (const AlertObject& o : a.objects) {
    w.u32(o.id);
    w.u32(o.points);
    for (std::int32_t v : o.bbox_mm) w.i32(v);
    for (std::int32_t v : o.centroid_mm) w.i32(v);
    for (std::int32_t v : o.velocity_mm_s) w.i32(v);
    w.u32(o.dwell_ms);
    w.u16(o.unseen_frames);
    w.u16(o.in_cr ? kObjectInCr : 0);
  }
}

// Parses an authenticated body whose size is already known to match its object count. False
// when a reserved bit is set (check_alert judges the values afterwards).
bool read_body(ByteSpan body, Alert* a) {
  ByteReader r(body);
  r.u32();  // magic, checked already
  r.u8();   // version, checked already
  a->state = static_cast<NodeState>(r.u8());
  const std::uint8_t flags = r.u8();
  const std::size_t n = r.u8();
  r.u16();  // length, checked already
  a->fault = static_cast<FaultCode>(r.u16());
  a->node_id = r.u32();
  a->sequence = r.u64();
  a->node_time_us = r.u64();
  a->lidar_t_us = r.u32();
  a->frame = r.u32();
  a->link.state = static_cast<LinkState>(r.u8());
  a->link.reason = static_cast<LinkReason>(r.u8());
  a->link.drops = r.u16();
  a->link.lost = r.u32();
  a->alarm = (flags & kFlagAlarm) != 0;
  a->lidar_time_valid = (flags & kFlagLidarTime) != 0;
  a->objects_truncated = (flags & kFlagTruncated) != 0;
  a->watchdog_off = (flags & kFlagWatchdogOff) != 0;
  bool reserved_clear = (flags & ~kFlagsKnown) == 0;
  a->objects.clear();
  for (std::size_t i = 0; i < n; ++i) {
    AlertObject o;
    o.id = r.u32();
    o.points = r.u32();
    for (std::int32_t& v : o.bbox_mm) v = r.i32();
    for (std::int32_t& v : o.centroid_mm) v = r.i32();
    for (std::int32_t& v : o.velocity_mm_s) v = r.i32();
    o.dwell_ms = r.u32();
    o.unseen_frames = r.u16();
    const std::uint16_t oflags = r.u16();
    o.in_cr = (oflags & kObjectInCr) != 0;
    reserved_clear = reserved_clear && (oflags & ~kObjectFlagsKnown) == 0;
    if (!a->objects.push_back(o).is_ok()) return false;
  }
  return r.ok() && r.remaining() == 0 && reserved_clear;
}

}  // namespace

const char* node_state_name(NodeState s) {
  switch (s) {
    case NodeState::kStandby: return "standby";
    case NodeState::kWarmup: return "warmup";
    case NodeState::kCalibrating: return "calibrating";
    case NodeState::kMonitor: return "monitor";
    case NodeState::kFault: return "fault";
    case NodeState::kCount: break;
  }
  return "unknown";
}

const char* fault_code_name(FaultCode f) {
  switch (f) {
    case FaultCode::kNone: return "none";
    case FaultCode::kLidarSilent: return "lidar_silent";
    case FaultCode::kLidarMalformed: return "lidar_malformed";
    case FaultCode::kFovCoverage: return "fov_coverage";
    case FaultCode::kConfig: return "config";
    case FaultCode::kBackground: return "background";
    case FaultCode::kOverload: return "overload";
    case FaultCode::kInternal: return "internal";
    case FaultCode::kBundle: return "bundle";
    case FaultCode::kLidarLink: return "lidar_link";
    case FaultCode::kUplinkDown: return "uplink_down";
    case FaultCode::kSceneMismatch: return "scene_mismatch";
    case FaultCode::kCount: break;
  }
  return "unknown";
}

Status check_alert(const Alert& a) {
  if (a.node_id == 0) return Status(StatusCode::kInvalidArgument, "alert: node id 0");
  if (static_cast<std::uint8_t>(a.state) >= kNodeStateCount)
    return Status(StatusCode::kInvalidArgument, "alert: unknown node state");
  if (static_cast<std::uint16_t>(a.fault) >= kFaultCodeCount)
    return Status(StatusCode::kInvalidArgument, "alert: unknown fault code");
  if (static_cast<std::uint8_t>(a.link.state) >= kLinkStateCount)
    return Status(StatusCode::kInvalidArgument, "alert: unknown link state");
  if (static_cast<std::uint8_t>(a.link.reason) >= kLinkReasonCount)
    return Status(StatusCode::kInvalidArgument, "alert: unknown link reason");
  if ((a.state == NodeState::kFault) != (a.fault != FaultCode::kNone))
    return Status(StatusCode::kInvalidArgument,
                  "alert: a fault code is required in the fault state and only there");
  if (a.lidar_time_valid ? a.lidar_t_us >= kLidarHourUs : a.lidar_t_us != 0)
    return Status(StatusCode::kInvalidArgument,
                  "alert: lidar time must be below one hour, and 0 when not valid");
  if (a.node_time_us >= kMaxNodeTimeUs)
    return Status(StatusCode::kInvalidArgument, "alert: node time of 2^63 us or more");
  for (const AlertObject& o : a.objects)
    for (int axis = 0; axis < 3; ++axis)
      if (o.bbox_mm[axis] > o.bbox_mm[axis + 3])
        return Status(StatusCode::kInvalidArgument, "alert: object box with min > max");
  return Status::ok();
}

Result<std::size_t> encode_alert_framed(const Alert& a, HmacSha256& mac, MutableByteSpan out,
                                        std::size_t prefix_bytes) {
  LXG_TRY(check_alert(a));
  const std::size_t body = message_bytes(a.objects.size()) - kAlertTagBytes;
  if (out.size() < prefix_bytes || out.size() - prefix_bytes < body + kAlertTagBytes)
    return Status(StatusCode::kResourceExhausted, "alert: output buffer too small");
  ByteWriter w(out.subspan(prefix_bytes));
  write_body(a, w);
  if (!w.ok() || w.size() != body) return Status(StatusCode::kInternal, "alert: layout mismatch");
  mac.reset();
  mac.update(out.data(), prefix_bytes + body);
  mac.finish(out.data() + prefix_bytes + body);
  return prefix_bytes + body + kAlertTagBytes;
}

Result<std::size_t> encode_alert(const Alert& a, HmacSha256& mac, MutableByteSpan out) {
  return encode_alert_framed(a, mac, out, 0);
}

Reject verify_alert_framed(ByteSpan datagram, std::size_t prefix_bytes, HmacSha256& mac,
                           std::uint32_t expected_node, Alert* out) {
  // Framing first, from the bytes alone, so that nothing below reads past the datagram.
  if (datagram.size() < prefix_bytes) return Reject::kTruncated;
  const ByteSpan d = datagram.subspan(prefix_bytes);
  if (d.size() < kMinMessageBytes) return Reject::kTruncated;
  if (d.size() > kMaxMessageBytes) return Reject::kOversized;
  if (std::memcmp(d.data(), kAlertMagic, sizeof(kAlertMagic)) != 0) return Reject::kBadMagic;
  if (d[kOffVersion] != kAlertVersion) return Reject::kBadVersion;
  const std::size_t length = load_le16(d.data() + kOffLength);
  if (length > d.size()) return Reject::kTruncated;
  if (length < d.size()) return Reject::kOversized;
  const std::size_t count = d[kOffCount];
  if (count > kMaxMessageObjects || length != message_bytes(count)) return Reject::kCountMismatch;
  // The node id is checked before the tag: a message for another node fails either way, and
  // naming it "wrong node" rather than "bad MAC" tells the engineer what is misconfigured.
  const std::uint32_t node = load_le32(d.data() + kOffNode);
  if (expected_node != 0 && node != expected_node) return Reject::kWrongNode;

  const std::size_t body = length - kAlertTagBytes;
  std::uint8_t tag[kAlertTagBytes];
  mac.reset();
  mac.update(datagram.data(), prefix_bytes + body);
  mac.finish(tag);
  if (!constant_time_equal(tag, d.data() + body, kAlertTagBytes)) return Reject::kBadMac;
  if (!read_body(d.first(body), out) || !check_alert(*out).is_ok()) return Reject::kBadField;
  return Reject::kNone;
}

// ---------------------------------------------------------------------------------------------
// Sender

Status AlertSender::init(ByteSpan key, std::uint32_t node_id, std::uint32_t boot_epoch,
                         std::uint32_t heartbeat_ms) {
  ready_ = false;
  if (key.size() < kMinKeyBytes)
    return Status(StatusCode::kInvalidArgument, "alert sender: key shorter than 32 bytes");
  if (node_id == 0) return Status(StatusCode::kInvalidArgument, "alert sender: node id 0");
  if (heartbeat_ms == 0 || heartbeat_ms > kMaxHeartbeatMs)
    return Status(StatusCode::kInvalidArgument, "alert sender: heartbeat must be 1..1000 ms");
  mac_.set_key(key);
  node_id_ = node_id;
  epoch_ = boot_epoch;
  counter_ = 0;
  period_us_ = std::uint64_t{heartbeat_ms} * 1000;
  last_sent_us_ = 0;
  sent_any_ = false;
  ready_ = true;
  return Status::ok();
}

Result<std::size_t> AlertSender::send(Alert& a, std::uint64_t node_time_us, MutableByteSpan out) {
  if (!ready_) return Status(StatusCode::kFailedPrecondition, "alert sender: not initialised");
  if (counter_ == std::numeric_limits<std::uint32_t>::max())
    return Status(StatusCode::kResourceExhausted,
                  "alert sender: sequence counter exhausted, reboot into a new epoch");
  if (sent_any_ && node_time_us < last_sent_us_)
    return Status(StatusCode::kInvalidArgument, "alert sender: node time went backwards");
  a.node_id = node_id_;
  a.sequence = next_sequence();
  a.node_time_us = node_time_us;
  LXG_ASSIGN_OR_RETURN(const std::size_t n, encode_alert(a, mac_, out));
  ++counter_;
  last_sent_us_ = node_time_us;
  sent_any_ = true;
  return n;
}

bool AlertSender::heartbeat_due(std::uint64_t node_time_us) const {
  return !sent_any_ || node_time_us < last_sent_us_ || node_time_us - last_sent_us_ >= period_us_;
}

// ---------------------------------------------------------------------------------------------
// Receiver

const char* reject_name(Reject r) {
  switch (r) {
    case Reject::kNone: return "accepted";
    case Reject::kTruncated: return "truncated";
    case Reject::kOversized: return "oversized";
    case Reject::kBadMagic: return "bad_magic";
    case Reject::kBadVersion: return "bad_version";
    case Reject::kCountMismatch: return "count_mismatch";
    case Reject::kWrongNode: return "wrong_node";
    case Reject::kBadMac: return "bad_mac";
    case Reject::kBadField: return "bad_field";
    case Reject::kReplayed: return "replayed";
    case Reject::kOldSequence: return "old_sequence";
    case Reject::kStale: return "stale";
    case Reject::kNotReady: return "not_ready";
    case Reject::kNoSession: return "no_session";
    case Reject::kWrongSession: return "wrong_session";
    case Reject::kUnknownKey: return "unknown_key";
    case Reject::kClockJump: return "clock_jump";
    case Reject::kSequenceJump: return "sequence_jump";
    case Reject::kUnexpected: return "unexpected";
    case Reject::kLateAnswer: return "late_answer";
    case Reject::kExpired: return "expired";
    case Reject::kBadFrame: return "bad_frame";
    case Reject::kCount: break;
  }
  return "unknown";
}

const char* reject_reason(Reject r) {
  switch (r) {
    case Reject::kNone: return "valid message";
    case Reject::kTruncated: return "message shorter than its header, tag or length field";
    case Reject::kOversized: return "message longer than the maximum or than its length field";
    case Reject::kBadMagic: return "not an lxguard alert (bad magic)";
    case Reject::kBadVersion: return "unsupported message version (an older node's format: update its firmware)";
    case Reject::kCountMismatch: return "object count inconsistent with the length";
    case Reject::kWrongNode: return "message from another node";
    case Reject::kBadMac: return "authentication failed (bad HMAC tag)";
    case Reject::kBadField: return "authentic message with an invalid field (node bug)";
    case Reject::kReplayed: return "replay of the last accepted sequence number";
    case Reject::kOldSequence: return "sequence number below the last accepted one";
    case Reject::kStale: return "delayed beyond the freshness window";
    case Reject::kNotReady: return "receiver has no valid key";
    case Reject::kNoSession: return "node has no session with this train: a heartbeat, never an all clear";
    case Reject::kWrongSession: return "alert of another session (a recording, or an abandoned session)";
    case Reject::kUnknownKey: return "names a key id this receiver does not hold";
    case Reject::kClockJump: return "node time ahead of the receiver's clock or before the session";
    case Reject::kSequenceJump: return "sequence step larger than the node could have sent";
    case Reject::kUnexpected: return "handshake message matching no open challenge";
    case Reject::kLateAnswer: return "answer to the challenge after the allowed round trip";
    case Reject::kExpired: return "session older than its maximum life";
    case Reject::kBadFrame: return "session frame of unknown type or wrong size";
    case Reject::kCount: break;
  }
  return "unknown rejection";
}

std::uint32_t ReceiverCounters::rejected_total() const {
  std::uint32_t sum = 0;
  for (std::size_t i = 1; i < kRejectKinds; ++i) sum += rejected[i];
  return sum;
}

Status Receiver::init(const ReceiverSettings& settings, ByteSpan key, std::uint64_t now_us) {
  ready_ = false;
  if (key.size() < kMinKeyBytes)
    return Status(StatusCode::kInvalidArgument, "receiver: key shorter than 32 bytes");
  if (settings.freshness_us == 0 || settings.silence_us == 0)
    return Status(StatusCode::kInvalidArgument, "receiver: freshness and silence windows must be > 0");
  settings_ = settings;
  mac_.set_key(key);
  counters_ = ReceiverCounters{};
  node_id_ = settings.expected_node;
  have_last_ = false;
  last_seq_ = 0;
  baseline_us_ = 0;
  baseline_at_us_ = now_us;
  last_valid_us_ = now_us;
  silent_ = false;
  ready_ = true;
  return Status::ok();
}

Reject Receiver::reject(Reject r) {
  std::uint32_t& c = counters_.rejected[static_cast<std::size_t>(r)];
  if (c != std::numeric_limits<std::uint32_t>::max()) ++c;
  return r;
}

Reject Receiver::accept(ByteSpan d, std::uint64_t now_us, Alert* out) {
  if (!ready_) return reject(Reject::kNotReady);
  const Reject framing = verify_alert_framed(d, 0, mac_, node_id_, out);
  if (framing != Reject::kNone) return reject(framing);

  const std::uint64_t seq = out->sequence;
  const bool new_epoch = !have_last_ || sequence_epoch(seq) > sequence_epoch(last_seq_);
  if (have_last_ && seq == last_seq_) return reject(Reject::kReplayed);
  if (have_last_ && seq < last_seq_) return reject(Reject::kOldSequence);

  // Freshness against the fastest delivery seen in this epoch, allowed to creep up by the
  // clock drift. The offset (receiver - node time) is formed in unsigned arithmetic and
  // saturated to int64: a node time of 2^63 or more (a node bug under a valid tag) overflowed
  // the signed subtraction this used to be.
  const std::int64_t offset = clamped_offset(now_us, out->node_time_us);
  std::int64_t allowed = offset;
  if (!new_epoch) {
    std::uint64_t elapsed = now_us > baseline_at_us_ ? now_us - baseline_at_us_ : 0;
    if (elapsed > (std::uint64_t{1} << 44)) elapsed = std::uint64_t{1} << 44;  // 203 days: no overflow
    const auto creep = static_cast<std::int64_t>(elapsed * settings_.drift_ppm / 1000000u);
    allowed = baseline_us_ > std::numeric_limits<std::int64_t>::max() - creep
                  ? std::numeric_limits<std::int64_t>::max()
                  : baseline_us_ + creep;
    if (offset > allowed &&
        static_cast<std::uint64_t>(offset) - static_cast<std::uint64_t>(allowed) > settings_.freshness_us)
      return reject(Reject::kStale);
  }

  // Bounded jump: within an epoch the node's clock may not run ahead of the receiver's by more
  // than the freshness window (the previous message may have been that late) plus drift, nor
  // go backwards. Without it one authentic message with a far-future time would make every
  // later one look delayed (stale) for the rest of the epoch.
  if (!new_epoch) {
    if (out->node_time_us < last_node_us_) return reject(Reject::kClockJump);
    const std::uint64_t since = now_us > baseline_at_us_ ? now_us - baseline_at_us_ : 0;
    const std::uint64_t room = since + settings_.freshness_us + since / 1000000u * settings_.drift_ppm + 2000u;
    if (out->node_time_us - last_node_us_ > room) return reject(Reject::kClockJump);
  }

  // Accepted: commit.
  if (new_epoch && have_last_) ++counters_.node_restarts;
  if (!new_epoch && seq - last_seq_ > 1) {
    const std::uint64_t missing = seq - last_seq_ - 1;
    const std::uint64_t room = std::numeric_limits<std::uint32_t>::max() - counters_.sequence_gaps;
    counters_.sequence_gaps += static_cast<std::uint32_t>(missing < room ? missing : room);
  }
  baseline_us_ = offset < allowed ? offset : allowed;
  baseline_at_us_ = now_us;
  last_seq_ = seq;
  last_node_us_ = out->node_time_us;
  have_last_ = true;
  if (node_id_ == 0) node_id_ = out->node_id;
  last_valid_us_ = now_us;
  silent_ = false;
  if (counters_.accepted != std::numeric_limits<std::uint32_t>::max()) ++counters_.accepted;
  return Reject::kNone;
}

std::uint64_t Receiver::silent_for_us(std::uint64_t now_us) const {
  return now_us > last_valid_us_ ? now_us - last_valid_us_ : 0;
}

bool Receiver::check_silence(std::uint64_t now_us) {
  const bool silent = !ready_ || silent_for_us(now_us) > settings_.silence_us;
  if (silent && !silent_) ++counters_.silences;
  silent_ = silent;
  return silent;
}

}  // namespace lxg
