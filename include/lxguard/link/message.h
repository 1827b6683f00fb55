// The alert message, node to train: what the node sees and in what state it is, authenticated
// with HMAC-SHA256 under a per-node key. The train trusts nothing it cannot verify, and treats
// silence as an alarm.
//
// Wire format, version 2 (version 1 had no link fields, a 40-byte header: it is rejected as
// bad_version, never read as version 2). Little-endian, no padding, byte offsets:
//
// | offset   | size | field                                                                  |
// |----------|------|------------------------------------------------------------------------|
// | 0        | 4    | magic "LXGA" (4C 58 47 41)                                             |
// | 4        | 1    | version = 1                                                            |
// | 5        | 1    | node state: 0 standby, 1 warmup, 2 calibrating, 3 monitor, 4 fault     |
// | 6        | 1    | flags: bit 0 alarm, bit 1 lidar time valid, bit 2 objects truncated,   |
// |          |      | bit 3 watchdog off (the node runs without a hardware watchdog);        |
// |          |      | bits 4..7 zero                                                         |
// | 7        | 1    | n = object count, 0..kMaxMessageObjects                                |
// | 8        | 2    | length u16: total bytes of the message, = 48 + 64 n + 32               |
// | 10       | 2    | fault code u16 (FaultCode); non-zero exactly when the state is fault   |
// | 12       | 4    | node id u32, 1.. (0 is never a node)                                   |
// | 16       | 8    | sequence u64: (boot epoch << 32) | message counter of this boot         |
// | 24       | 8    | node time u64: microseconds since the node booted (monotonic), < 2^63  |
// | 32       | 4    | lidar time u32: microseconds past the hour of the sweep's first packet |
// |          |      | (< 3,600,000,000; 0 when the lidar time is not valid)                  |
// | 36       | 4    | frame u32: sweeps processed since boot                                 |
// | 40       | 1    | link state (LinkState, link_status.h: 5 ready, ...) when it was sent   |
// | 41       | 1    | link reason (LinkReason): why the uplink last failed, 0 none yet        |
// | 42       | 2    | link drops u16: times the uplink left "ready" since boot (saturating)  |
// | 44       | 4    | messages lost u32: messages and answers of this boot that never left   |
// |          |      | the node (refused as down or queue full, flushed, expired, failed in   |
// |          |      | the module's exchange), saturating                                     |
// | 48 + 64i | 64   | object i, below                                                        |
// | 48 + 64n | 32   | HMAC-SHA256 over bytes [0, 48 + 64 n), the full 32-byte tag            |
//
// Object record (64 bytes), coordinates in the sensor frame after the pose, like `lxguard run`:
//
// | offset | size | field                                                              |
// |--------|------|--------------------------------------------------------------------|
// | 0      | 4    | track id u32 (never reused by the node)                            |
// | 4      | 4    | points u32: lidar points inside the object's box                   |
// | 8      | 24   | bbox i32 x6, mm: x_min, y_min, z_min, x_max, y_max, z_max (min<=max)|
// | 32     | 12   | centroid i32 x3, mm                                                |
// | 44     | 12   | velocity i32 x3, mm/s (positive towards +x, REFERENCE.md 4)        |
// | 56     | 4    | dwell u32, ms the object has been inside the CR                    |
// | 60     | 2    | unseen frames u16: 0 when detected in this sweep, else sweeps held |
// | 62     | 2    | object flags u16: bit 0 inside the CR; bits 1..15 zero             |
//
// The link fields tell the train why it heard nothing, once it hears again: every message that
// gets through carries the uplink's last failure and how much was lost.
//
// Sizes: 80 bytes with no object, kMaxMessageBytes (1104) with 16: within hal::kMaxUplinkBytes
// (1472), and below even the 1232 bytes of UDP payload an IPv6-minimum (1280) path carries
// unfragmented, so a tunnel on the Wi-Fi side cannot push an alert into fragments.
//
// Sequence numbers: the high 32 bits are a boot epoch the node keeps in non-volatile memory and
// increments at every boot; the low 32 bits count messages since that boot. The number thus only
// grows, across reboots too, and the receiver rejects anything not above the last it accepted.
// The counter does not wrap: after 2^32 - 1 messages (6.8 years at 20 Hz) the sender refuses and
// the node must reboot into a new epoch.
//
// Heartbeat: a message goes out after every sweep while monitoring, and in every other state at
// least every `uplink.heartbeat_ms` (default 250 ms; never above 1 s). No message gap is longer
// than that period plus one sweep, so the train treats kDefaultSilenceUs (1 s, four heartbeats)
// without a valid message as an alarm: a dead node, a jammed link or a dropped key all look like
// an obstacle, never like a clear crossing.
//
// Freshness: the node's and the train's clocks are not synchronised. The receiver tracks the
// smallest (receiver time - node time) it has seen from the current boot epoch: the fastest
// delivery, the baseline. A message whose offset exceeds the baseline by more than the freshness
// window was held back somewhere and is rejected as stale. The baseline may rise by the allowed
// clock drift (kDefaultDriftPpm of the elapsed time) so that a slow node clock is not mistaken for
// delay. Within an epoch the node time may not run ahead of the receiver's clock by more than
// the freshness window (kClockJump), so one authentic far-future time cannot make the rest of
// the epoch look stale. Limitation: the first message of an epoch defines the baseline and
// cannot itself be judged stale, and a recording replayed to a receiver that was not running
// verifies: no one-way scheme can do better. The session layer (session.h) closes both holes
// with a challenge from the receiver; this Receiver stays for the firmware self-check and for
// links where the train cannot send.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lxguard/link/crypto.h"
#include "lxguard/link/link_status.h"
#include "lxguard/base/lidar_time.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/span.h"
#include "lxguard/base/static_vector.h"
#include "lxguard/base/status.h"

namespace lxg {

inline constexpr std::uint8_t kAlertMagic[4] = {'L', 'X', 'G', 'A'};
inline constexpr std::uint8_t kAlertVersion = 2;
inline constexpr std::size_t kAlertHeaderBytes = 48;
inline constexpr std::size_t kAlertObjectBytes = 64;
inline constexpr std::size_t kAlertTagBytes = kSha256DigestBytes;
inline constexpr std::size_t kMinMessageBytes = kAlertHeaderBytes + kAlertTagBytes;
inline constexpr std::size_t kMaxMessageBytes =
    kAlertHeaderBytes + kAlertObjectBytes * kMaxMessageObjects + kAlertTagBytes;
static_assert(kMaxMessageBytes <= 1232, "an alert must fit one datagram on a 1280-byte MTU path");
static_assert(kMaxMessageObjects <= 255, "the object count is one byte");

// Keys shorter than the hash output would weaken HMAC-SHA256 below its 256-bit design strength.
inline constexpr std::size_t kMinKeyBytes = 32;

inline constexpr std::uint32_t kDefaultHeartbeatMs = 250;
inline constexpr std::uint32_t kMaxHeartbeatMs = 1000;
inline constexpr std::uint64_t kDefaultSilenceUs = 1000000;
inline constexpr std::uint64_t kDefaultFreshnessUs = 500000;
// Two crystal oscillators of +-100 ppm each: their rates differ by up to 200 ppm.
inline constexpr std::uint32_t kDefaultDriftPpm = 200;

// The node's state on the wire (ARCHITECTURE.md "The node's states"); the app uses these codes.
enum class NodeState : std::uint8_t {
  kStandby = 0,
  kWarmup = 1,
  kCalibrating = 2,
  kMonitor = 3,
  kFault = 4,
  kCount,  // not a state: how many there are (a new state goes before it)
};
inline constexpr std::uint8_t kNodeStateCount = static_cast<std::uint8_t>(NodeState::kCount);
const char* node_state_name(NodeState s);  // "standby", ..., "fault"; "unknown" otherwise

// Why the node is in FAULT. Wire codes: never renumber, only append.
enum class FaultCode : std::uint16_t {
  kNone = 0,
  kLidarSilent = 1,     // no lidar data within the timeout
  kLidarMalformed = 2,  // lidar packets malformed beyond tolerance
  kFovCoverage = 3,     // a sweep covered too little of the field of view
  kConfig = 4,          // the configuration blob is missing or invalid
  kBackground = 5,      // no valid golden background
  kOverload = 6,        // a frame exceeded a fixed capacity (points, components)
  kInternal = 7,        // a broken invariant, a watchdog-recovered hang
  kBundle = 8,          // the site bundle is missing, corrupt, or made for another image
  kLidarLink = 9,       // the lidar's Ethernet port is down (no link, or no driver)
  kUplinkDown = 10,     // the uplink to the train is down (reported once it is back)
  kSceneMismatch = 11,  // the stored model no longer matches the scene (sensor moved?)
  kCount,               // not a code: how many there are (a new code goes before it)
};
inline constexpr std::uint16_t kFaultCodeCount = static_cast<std::uint16_t>(FaultCode::kCount);
const char* fault_code_name(FaultCode f);  // "none", "lidar_silent", ...; "unknown" otherwise

struct AlertObject {
  std::uint32_t id = 0;
  std::uint32_t points = 0;
  std::array<std::int32_t, 6> bbox_mm{};  // x_min, y_min, z_min, x_max, y_max, z_max
  std::array<std::int32_t, 3> centroid_mm{};
  std::array<std::int32_t, 3> velocity_mm_s{};
  std::uint32_t dwell_ms = 0;
  std::uint16_t unseen_frames = 0;
  bool in_cr = false;

  bool operator==(const AlertObject&) const = default;
};

// The uplink as the node saw it when it sent the message (wire bytes 40..47).
struct AlertLink {
  LinkState state = LinkState::kOff;
  LinkReason reason = LinkReason::kNone;
  std::uint16_t drops = 0;
  std::uint32_t lost = 0;

  bool operator==(const AlertLink&) const = default;
};

struct Alert {
  std::uint32_t node_id = 0;
  std::uint64_t sequence = 0;
  std::uint64_t node_time_us = 0;
  std::uint32_t lidar_t_us = 0;
  bool lidar_time_valid = false;
  std::uint32_t frame = 0;
  NodeState state = NodeState::kStandby;
  bool alarm = false;
  // The node had more objects than kMaxMessageObjects and sent the first ones; the alarm flag
  // still speaks for all of them.
  bool objects_truncated = false;
  // The node runs without a hardware watchdog (the board has none, or the bootstrap disabled
  // it for good: BOARDS.md): a hang would not reset it. Flag bit 3 (added with the node
  // application; 0 before).
  bool watchdog_off = false;
  FaultCode fault = FaultCode::kNone;
  AlertLink link;
  StaticVector<AlertObject, kMaxMessageObjects> objects;
};

inline constexpr std::uint64_t sequence_epoch(std::uint64_t seq) { return seq >> 32; }
inline constexpr std::uint32_t sequence_counter(std::uint64_t seq) {
  return static_cast<std::uint32_t>(seq);
}

// Node times stay below 2^63 us (292,000 years): (receiver - node) differences then fit int64.
inline constexpr std::uint64_t kMaxNodeTimeUs = std::uint64_t{1} << 63;

// The rules every alert obeys beyond its byte layout (known state, fault code and link state and
// reason, fault code set exactly in FAULT, lidar time below an hour and 0 when invalid, node id non-zero, node time
// below kMaxNodeTimeUs, boxes with min <= max). The encoder refuses to send and the receiver refuses to accept what breaks them.
Status check_alert(const Alert& a);

// Encodes `a` and appends its tag under `mac`'s key. Returns the message size. Refuses an alert
// that fails check_alert, or an `out` too small for it (kMaxMessageBytes always suffices).
Result<std::size_t> encode_alert(const Alert& a, HmacSha256& mac, MutableByteSpan out);
// The same, after `prefix_bytes` the caller has already written at the start of `out`: the tag
// then covers the prefix too (the session layer's header, session.h). Returns the total size.
Result<std::size_t> encode_alert_framed(const Alert& a, HmacSha256& mac, MutableByteSpan out,
                                        std::size_t prefix_bytes);

// The node side: owns the key, the node id and the sequence, and knows when a heartbeat is due.
class AlertSender {
 public:
  // Refuses keys shorter than kMinKeyBytes, node id 0, and heartbeat periods of 0 or above
  // kMaxHeartbeatMs.
  Status init(ByteSpan key, std::uint32_t node_id, std::uint32_t boot_epoch,
              std::uint32_t heartbeat_ms = kDefaultHeartbeatMs);
  // Stamps `a` with the node id, the next sequence number and `node_time_us`, then encodes it.
  // The sequence advances only when a message was produced. Refuses a node time earlier than the
  // last one sent (the node clock is monotonic) and an exhausted counter.
  Result<std::size_t> send(Alert& a, std::uint64_t node_time_us, MutableByteSpan out);
  // True when no message went out for a heartbeat period (or none ever did).
  bool heartbeat_due(std::uint64_t node_time_us) const;
  std::uint64_t next_sequence() const { return (std::uint64_t{epoch_} << 32) | counter_; }

 private:
  HmacSha256 mac_;
  std::uint32_t node_id_ = 0;
  std::uint32_t epoch_ = 0;
  std::uint32_t counter_ = 0;
  std::uint64_t period_us_ = 0;
  std::uint64_t last_sent_us_ = 0;
  bool sent_any_ = false;
  bool ready_ = false;
};

// Why the receiver dropped a datagram. Each has a counter; names are stable (JSON output).
enum class Reject : std::uint8_t {
  kNone = 0,        // accepted
  kTruncated,       // shorter than the minimum, or than its own length field
  kOversized,       // longer than kMaxMessageBytes, or than its own length field
  kBadMagic,
  kBadVersion,
  kCountMismatch,   // object count disagrees with the length field, or exceeds the maximum
  kWrongNode,       // not the node this receiver listens to
  kBadMac,
  kBadField,        // authentic but breaks check_alert: a node bug, never trusted
  kReplayed,        // the sequence number of the last accepted message again
  kOldSequence,     // below the last accepted sequence number
  kStale,           // delayed beyond the freshness window
  kNotReady,        // the receiver was never given a valid key
  // The session layer (session.h). Appended: names and counters above keep their indices.
  kNoSession,       // an authentic heartbeat of a node without a session: never an all clear
  kWrongSession,    // an alert of another session: a recording, or a session this train dropped
  kUnknownKey,      // names a key id the receiver does not hold (or no longer holds)
  kClockJump,       // node time ahead of the receiver's clock, or before its session began
  kSequenceJump,    // a sequence step larger than the node could have sent in the time elapsed
  kUnexpected,      // a handshake message matching no open challenge (late, stray or replayed)
  kLateAnswer,      // the answer to the open challenge came after the allowed round trip
  kExpired,         // the session outlived its maximum life without renewal
  kBadFrame,        // a session frame of unknown type or wrong size
  kCount,           // not a reason: how many there are (a new one goes before it)
};
inline constexpr std::size_t kRejectKinds = static_cast<std::size_t>(Reject::kCount);
const char* reject_name(Reject r);    // "truncated", "bad_mac", ... ("accepted" for kNone)
const char* reject_reason(Reject r);  // one line for an engineer

// Everything one datagram can prove about itself: framing, the node (when expected_node is not
// 0), the tag under `mac` over the first `prefix_bytes` and the alert body, and check_alert. The
// alert starts at `prefix_bytes`. No state: sequence and freshness are the caller's (Receiver
// below, SessionTrain in session.h). On kNone *out holds the alert, else it is unspecified.
Reject verify_alert_framed(ByteSpan datagram, std::size_t prefix_bytes, HmacSha256& mac,
                           std::uint32_t expected_node, Alert* out);

struct ReceiverSettings {
  std::uint32_t expected_node = 0;  // 0: lock onto the first node that authenticates
  std::uint64_t freshness_us = kDefaultFreshnessUs;
  std::uint64_t silence_us = kDefaultSilenceUs;
  std::uint32_t drift_ppm = kDefaultDriftPpm;
};

struct ReceiverCounters {
  std::uint32_t accepted = 0;
  std::uint32_t rejected[kRejectKinds] = {};  // indexed by Reject; [0] unused
  std::uint32_t sequence_gaps = 0;  // messages missing between accepted ones of one boot epoch
  std::uint32_t node_restarts = 0;  // accepted messages that opened a new boot epoch
  std::uint32_t silences = 0;       // silent spells (each counted once, when it starts)

  std::uint32_t rejected_total() const;
  std::uint32_t of(Reject r) const { return rejected[static_cast<std::size_t>(r)]; }
};

// The train side. Clocks are the receiver's own monotonic microseconds.
class Receiver {
 public:
  // Refuses keys shorter than kMinKeyBytes and zero windows. `now_us` starts the silence clock:
  // a receiver that never hears a valid message reports silence after settings.silence_us.
  Status init(const ReceiverSettings& settings, ByteSpan key, std::uint64_t now_us);

  // Verifies one datagram (`out` must not be null). On kNone, *out holds the alert and the receiver's state advanced;
  // on any rejection *out is unspecified, the matching counter went up, and nothing else changed.
  Reject accept(ByteSpan datagram, std::uint64_t now_us, Alert* out);

  // True while no valid message arrived within settings.silence_us: the train must treat this
  // as an alarm. The first call of each silent spell counts it in counters().silences.
  bool check_silence(std::uint64_t now_us);
  // Microseconds since the last valid message (or since init).
  std::uint64_t silent_for_us(std::uint64_t now_us) const;

  const ReceiverCounters& counters() const { return counters_; }
  std::uint32_t node_id() const { return node_id_; }  // 0 until locked
  bool has_sequence() const { return have_last_; }
  std::uint64_t last_sequence() const { return last_seq_; }

 private:
  Reject reject(Reject r);

  ReceiverSettings settings_{};
  HmacSha256 mac_;
  ReceiverCounters counters_{};
  std::uint32_t node_id_ = 0;
  std::uint64_t last_seq_ = 0;
  std::uint64_t last_node_us_ = 0;    // node time of the last accepted message
  bool have_last_ = false;
  std::int64_t baseline_us_ = 0;      // smallest (receiver - node) time seen in this epoch
  std::uint64_t baseline_at_us_ = 0;  // receiver time when it was set
  std::uint64_t last_valid_us_ = 0;
  bool silent_ = false;
  bool ready_ = false;
};

}  // namespace lxg
