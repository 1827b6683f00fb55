// Secure sessions between a node and a train: no recording of an old "all clear" ever verifies.
//
// The alert message (message.h) resists every single-message attack, but under the long-term key
// alone a recorded stream replayed to a freshly started receiver (or after a node reboot) is as
// good as the original. Here, as in the Euroradio safety layer (UNISIG SUBSET-037: a three-pass
// authentication on random numbers from both peers, a session key derived from them), every
// alert is authenticated under a key that exists for one session only, and the session begins
// with a random challenge of the receiver: what was recorded before the challenge cannot verify.
//
// The handshake (three passes, like SUBSET-037's AU1/AU2/AU3):
//   train -> node  CHALLENGE  key id, node id, Rt (16 random bytes of the train)
//   node -> train  ANSWER     Rt echoed, Rn (16 random bytes of the node), node time Tn0, the
//                             last sequence number it used; tagged under the session key Ks
//   train -> node  CONFIRM    the session id; tagged under Ks: the node switches to the session
//   node -> train  ALERT      every alert and heartbeat: the session header, then a message.h
//                             alert whose tag (under Ks) covers the header too
// with Ks || session id = HKDF-SHA256(salt = Rt || Rn, ikm = K[key id],
//                                      info = "lxguard session v1" || node id || key id)
// (RFC 5869 over the HMAC of crypto.h; 40 bytes: 32 of key, 8 of session id).
//
// A node without a session sends only NO_SESSION heartbeats (tagged under the long-term key so
// the train can tell a live node with the right key from noise): they carry the node's state
// and fault but no alarm flag, no objects, and the receiver never counts them as a valid
// message. Replaying one is harmless: it says "I cannot vouch for anything".
//
// Wire format (little-endian). Every frame starts with the 20-byte session header:
//
// | offset | size | field                                                                  |
// |--------|------|------------------------------------------------------------------------|
// | 0      | 4    | magic "LXGS" (4C 58 47 53)                                             |
// | 4      | 1    | version = 1                                                            |
// | 5      | 1    | type: 1 challenge, 2 answer, 3 confirm, 4 alert, 5 no-session heartbeat |
// | 6      | 2    | key id u16: which long-term key (site bundle) the frame is under       |
// | 8      | 4    | node id u32                                                            |
// | 12     | 8    | session id u64 (0 in a challenge and a no-session heartbeat)           |
//
//   challenge  20 + 16 Rt                                                         =   36 bytes
//   answer     20 + 16 Rt + 16 Rn + 8 Tn0 + 8 last sequence + 32 tag(Ks)          =  100 bytes
//   confirm    20 + 32 tag(Ks)                                                    =   52 bytes
//   alert      20 + message.h alert (80..1104) whose tag (Ks) covers [0, end - 32)  100..1124
//   no-session 20 + 8 sequence + 8 node time + 1 state + 1 zero + 2 fault + 32 tag(K) =  72
// The largest frame (1124 bytes) still fits the 1232-byte IPv6-minimum datagram.
//
// The challenge is not authenticated (SUBSET-037's AU1 is not either): it only carries a random
// number, and a forged one makes the node open a pending session nobody can confirm. The node
// keeps its current session until a CONFIRM proves the train holds Ks, so forged challenges
// cannot interrupt a live session.
//
// Freshness, anchored in the receiver's own clock. The train notes its time t0 when it sends
// the challenge; the answer carries the node's time Tn0, read between t0 and the answer's
// arrival t1 (t1 - t0 is bounded by retry_us, else the answer is late and the challenge is
// retried). An alert with node time Tn, arriving at t, was therefore sent no earlier than
// t0 + (Tn - Tn0) - drift, so its delay is at most (t - t0) - (Tn - Tn0) + drift, which the
// receiver checks against freshness_us. The estimate errs by at most the round trip, always on
// the safe side: a message delayed by more than freshness_us is always rejected; one delayed by
// less than freshness_us - retry_us - drift is always accepted. Drift (drift_ppm of the session
// age) is bounded by renewing the session every rekey_us (a fresh challenge, a new Ks) and
// refusing sessions older than max_session_us.
//
// EN 50159's defences against the threats of an open transmission system, as used here:
//   sequence number    per session; replays, reordering and losses (gaps) are detected
//   time stamp         the node's clock in every alert, judged against the train's own clock
//                      through the challenge: delay is measured, not assumed
//   time-out           silence_us without a valid alert is an alarm; answers after retry_us are
//                      late; sessions expire after max_session_us
//   source and destination identifiers   node id in every frame; the session id names the pair
//                      (train challenge, node answer) and is bound into every tag
//   feedback message   the answer echoes Rt and the confirm proves Ks: each side knows the
//                      other is live and holds the key before the session carries alerts
//   identification procedure   the three-pass handshake with both random numbers
//   cryptographic safety code  HMAC-SHA256 under a key that exists for one session only
//
// Bounded jumps: a valid tag cannot push the receiver's state arbitrarily far. Node times may be
// ahead of what the receiver's clock allows since t0 by at most kClockSlackUs plus the drift
// (kClockJump otherwise): so node time, and with it the sequence, never runs ahead of real
// time. A sequence may step by at most kSequenceSlack + (node time elapsed since the last
// accepted alert) / kMinMessageGapUs (kSequenceJump otherwise): a node sends one alert a sweep
// (50..100 ms) plus heartbeats, far below one per millisecond, so honest streams always pass,
// and even a wrong but authentic number can lock the receiver out for no longer than the
// session lasts (rekey_us): the next session starts counting anew.
//
// Keys and rotation: every frame names its key id. Each side holds up to kMaxSessionKeys keys
// (the site bundle's current and next). The node answers a challenge under any key it holds;
// the train challenges under its newest key and, while it holds two, alternates between them on
// retries, so both orders of rolling a new key out work. The overlap is stated by the bundles:
// a key is valid at a receiver from install_key until retire_key, nothing else ends it.
//
// Cost on the node (measured under qemu-arm -cpu cortex-a7, instructions): an alert costs 20
// bytes more than a bare message.h alert and one SHA-256 compression more (the header pushes the
// MAC input over a block boundary): about 8,500 instead of 6,050 instructions without objects,
// 16,300 instead of 13,900 with three. A handshake (both ends: HKDF, the nonce, three tags)
// costs about 340,000, once per rekey_us.
//
// Boot epoch: the node's non-volatile boot counter (issue 13) is given to SessionNode::init. It
// keeps the sequence growing across reboots and, above all, seeds the nonce generator
// (drbg.h) so that a reboot never repeats a nonce. Replay across sessions does not depend on it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/link/crypto.h"
#include "lxguard/link/drbg.h"
#include "lxguard/link/message.h"

namespace lxg {

inline constexpr std::uint8_t kSessionMagic[4] = {'L', 'X', 'G', 'S'};
inline constexpr std::uint8_t kSessionVersion = 1;
inline constexpr std::size_t kSessionHeaderBytes = 20;
inline constexpr std::size_t kSessionNonceBytes = 16;
inline constexpr std::size_t kChallengeBytes = kSessionHeaderBytes + kSessionNonceBytes;
inline constexpr std::size_t kAnswerBytes = kSessionHeaderBytes + 2 * kSessionNonceBytes + 8 + 8 + 32;
inline constexpr std::size_t kConfirmBytes = kSessionHeaderBytes + 32;
inline constexpr std::size_t kNoSessionBytes = kSessionHeaderBytes + 20 + 32;
inline constexpr std::size_t kMaxSessionFrameBytes = kSessionHeaderBytes + kMaxMessageBytes;
static_assert(kMaxSessionFrameBytes <= 1232, "a session frame must fit one 1280-MTU datagram");

inline constexpr std::size_t kMaxSessionKeys = 2;      // the bundle's current and next key
inline constexpr std::size_t kMaxSessionKeyBytes = 64;
inline constexpr std::uint64_t kClockSlackUs = 2000;   // clock reading granularity, both ends
inline constexpr std::uint64_t kSequenceSlack = 64;
inline constexpr std::uint64_t kMinMessageGapUs = 1000;
inline constexpr std::uint64_t kDefaultRetryUs = 250000;
inline constexpr std::uint64_t kDefaultRekeyUs = 60000000;
inline constexpr std::uint64_t kDefaultMaxSessionUs = 120000000;
// The node answers at most one challenge per kMinAnswerGapUs: challenges are not authenticated,
// and a flood of them must not eat the sweep's time (an answer costs an HKDF and a nonce,
// about 170,000 instructions). The train retries every retry_us (250 ms), far above it.
inline constexpr std::uint64_t kMinAnswerGapUs = 50000;
// How long the node keeps a pending session (answered, not yet confirmed), in its own time.
inline constexpr std::uint64_t kPendingSessionUs = 2000000;

enum class FrameType : std::uint8_t {
  kChallenge = 1,
  kAnswer = 2,
  kConfirm = 3,
  kAlert = 4,
  kNoSession = 5,
};

// One long-term key and its id, as the site bundle gives them.
struct KeySlot {
  std::uint16_t id = 0;
  std::uint8_t bytes[kMaxSessionKeyBytes] = {};
  std::size_t size = 0;
  bool used = false;
};

// Up to kMaxSessionKeys keys. install replaces a slot of the same id, else takes a free one, else
// refuses (retire one first: a key is never dropped implicitly).
class KeyRing {
 public:
  Status install(std::uint16_t id, ByteSpan key);
  Status retire(std::uint16_t id);  // kNotFound when not held; the slot is wiped
  const KeySlot* find(std::uint16_t id) const;
  const KeySlot* newest() const;    // the one installed last, nullptr when empty
  const KeySlot* other(std::uint16_t id) const;  // a held key with another id, or nullptr
  std::size_t size() const;

 private:
  KeySlot slots_[kMaxSessionKeys];
  std::uint32_t order_[kMaxSessionKeys] = {};
  std::uint32_t installs_ = 0;
};

// The session key and id for (key, node, key id, Rt, Rn). Public for the tests' cross-checks.
struct SessionSecrets {
  std::uint8_t key[32] = {};
  std::uint64_t id = 0;  // never 0
};
SessionSecrets derive_session(ByteSpan long_term_key, std::uint32_t node_id, std::uint16_t key_id,
                              const std::uint8_t* rt, const std::uint8_t* rn);

struct SessionNodeCounters {
  std::uint32_t challenges = 0;  // challenges answered
  std::uint32_t sessions = 0;    // sessions confirmed (activated)
  std::uint32_t ignored = 0;     // datagrams from the train that were refused (rate limit included)
};

// The node side, portable: the firmware feeds it the train's datagrams (hal/uplink.h's receive
// path) and sends what it returns. Time is the node's monotonic clock, in microseconds.
class SessionNode {
 public:
  // Refuses node id 0, keys outside 32..64 bytes, heartbeats of 0 or above kMaxHeartbeatMs.
  // `jitter` seeds the nonce generator along with the keys and the epoch (drbg.h): pass what
  // varies (timer LSBs, the first lidar timestamps), or nothing.
  Status init(std::uint32_t node_id, std::uint32_t boot_epoch, std::uint16_t key_id, ByteSpan key,
              ByteSpan jitter = ByteSpan(), std::uint32_t heartbeat_ms = kDefaultHeartbeatMs);
  // Key rotation, from the site bundle. A retired key ends its session, if one runs under it.
  Status install_key(std::uint16_t key_id, ByteSpan key);
  Status retire_key(std::uint16_t key_id);
  // More unpredictability for the next nonce (a lidar timestamp, a timer's low bits).
  void stir(ByteSpan jitter) { drbg_.stir(jitter); }

  // One datagram from the train; `node_time_us` is the node's clock read after it arrived (the
  // answer carries it, and the train allows it only kClockSlackUs ahead of its own clock, so a
  // time read before a wait for the datagram is too old by the wait: a clock jump at the train).
  // Writes the reply into `reply` and returns its size, or 0 when
  // nothing is to be sent (a confirm). An error names why the datagram was refused (framing,
  // unknown key, wrong node, bad tag, no pending session); the node's state is then unchanged.
  Result<std::size_t> on_datagram(ByteSpan datagram, std::uint64_t node_time_us, MutableByteSpan reply);

  // The frame for this alert (a sweep's, or a heartbeat): in a session, the alert under the
  // session key with the next sequence number and `node_time_us` stamped in; without one, a
  // no-session heartbeat with only a's state and fault. Refuses a node time going backwards,
  // an exhausted counter, an alert failing check_alert, an `out` below kMaxSessionFrameBytes.
  Result<std::size_t> send(Alert& a, std::uint64_t node_time_us, MutableByteSpan out);
  bool heartbeat_due(std::uint64_t node_time_us) const;

  bool in_session() const { return active_.live; }
  std::uint64_t session_id() const { return active_.live ? active_.id : 0; }
  const SessionNodeCounters& counters() const { return counters_; }

 private:
  struct Slot {
    HmacSha256 mac;
    std::uint64_t id = 0;
    std::uint16_t key_id = 0;
    std::uint64_t opened_us = 0;
    bool live = false;
  };

  std::uint32_t node_id_ = 0;
  std::uint32_t epoch_ = 0;
  std::uint32_t counter_ = 0;  // messages of this boot, sessions or not: the sequence's low half
  std::uint64_t period_us_ = 0;
  std::uint64_t last_sent_us_ = 0;
  std::uint64_t last_answer_us_ = 0;
  bool answered_any_ = false;
  bool sent_any_ = false;
  bool ready_ = false;
  KeyRing keys_;
  HmacDrbg drbg_;
  Slot active_;
  Slot pending_;
  SessionNodeCounters counters_{};
};

struct TrainSettings {
  std::uint32_t node_id = 0;  // required: the challenge names it
  std::uint64_t freshness_us = kDefaultFreshnessUs;
  std::uint64_t silence_us = kDefaultSilenceUs;
  std::uint32_t drift_ppm = kDefaultDriftPpm;
  std::uint64_t retry_us = kDefaultRetryUs;        // challenge retry, and the longest round trip
  std::uint64_t rekey_us = kDefaultRekeyUs;        // a new session this often
  std::uint64_t max_session_us = kDefaultMaxSessionUs;
};

struct TrainCounters {
  ReceiverCounters receiver;          // accepted alerts, rejections by reason, gaps, silences
  std::uint32_t challenges = 0;       // challenges sent (first tries and retries)
  std::uint32_t sessions = 0;         // answers accepted: sessions opened
  std::uint32_t no_session_beats = 0; // authentic no-session heartbeats seen
};

// What one datagram from the node did at the train.
enum class TrainEvent : std::uint8_t {
  kAlert,        // a valid alert of the live session: *out holds it
  kSessionOpen,  // a valid answer: the session is open, poll() now sends the confirm
  kRejected,     // see the reason
};
struct TrainOutcome {
  TrainEvent event = TrainEvent::kRejected;
  Reject reason = Reject::kNone;
};

// The train side, portable (the host's `lxguard listen` runs it). Time is the train's monotonic
// clock, in microseconds. Silence (no valid alert within silence_us) is an alarm, from init on:
// before the first session is open, during a lost handshake, after a node reboot.
class SessionTrain {
 public:
  // Refuses node id 0, zero windows, retry_us >= freshness_us (the round trip must leave room
  // for delay), rekey_us >= max_session_us, keys outside 32..64 bytes. `seed` seeds the train's
  // nonce generator: give it 32+ bytes from the operating system's random source.
  Status init(const TrainSettings& settings, std::uint16_t key_id, ByteSpan key, ByteSpan seed,
              std::uint64_t now_us);
  Status install_key(std::uint16_t key_id, ByteSpan key);
  Status retire_key(std::uint16_t key_id);

  // The datagram to send to the node now, if any: a challenge when no session is open or
  // renewal is due and none is outstanding or the outstanding one went unanswered for
  // retry_us; a confirm after an answer, repeated every retry_us until the session's first
  // alert arrives. Returns 0 when nothing is due.
  Result<std::size_t> poll(std::uint64_t now_us, MutableByteSpan out);
  // One datagram from the node. On kAlert *out holds the alert and silence ends; on any
  // rejection the matching counter went up and the session state is unchanged.
  TrainOutcome accept(ByteSpan datagram, std::uint64_t now_us, Alert* out);

  bool check_silence(std::uint64_t now_us);   // as Receiver::check_silence
  std::uint64_t silent_for_us(std::uint64_t now_us) const;
  bool in_session() const { return current_.live; }
  std::uint64_t session_id() const { return current_.live ? current_.id : 0; }
  const TrainCounters& counters() const { return counters_; }

 private:
  struct Session {
    HmacSha256 mac;
    std::uint64_t id = 0;
    std::uint16_t key_id = 0;
    std::uint64_t t0_us = 0;        // train time the challenge went out
    std::uint64_t tn0_us = 0;       // node time in the answer
    std::uint64_t last_seq = 0;
    std::uint64_t last_node_us = 0;
    bool confirmed = false;         // an alert of it arrived: the node has switched
    bool live = false;
  };
  struct Challenge {
    std::uint8_t rt[kSessionNonceBytes] = {};
    std::uint16_t key_id = 0;
    std::uint64_t sent_us = 0;
    bool open = false;
  };

  Reject reject(Reject r);
  Reject check_alert_in(Session& s, ByteSpan d, std::uint64_t now_us, Alert* out);
  TrainOutcome on_answer(ByteSpan d, std::uint64_t now_us);

  TrainSettings settings_{};
  KeyRing keys_;
  HmacDrbg drbg_;
  Challenge challenge_;
  Session current_;
  Session previous_;  // the session before the last renewal, until the new one carries alerts
  std::uint64_t confirm_sent_us_ = 0;
  bool confirm_due_ = false;
  bool rekey_now_ = false;  // a no-session heartbeat arrived: the node may have rebooted
  std::uint32_t attempts_ = 0;
  TrainCounters counters_{};
  std::uint64_t last_valid_us_ = 0;
  bool silent_ = false;
  bool ready_ = false;
};

}  // namespace lxg
