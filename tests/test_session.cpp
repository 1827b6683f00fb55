// Secure sessions (session.h): the handshake, recordings replayed to a fresh receiver, to a
// restarted one and after a node reboot (never accepted), delayed streams, lost and late
// handshake messages (retried, silence meanwhile), bounded jumps, key rotation, and the
// single-message attacks on session frames. Also HKDF (RFC 5869) and the nonce generator.
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <vector>

#include "lxguard/base/fixed.h"
#include "lxguard/link/crypto.h"
#include "lxguard/link/drbg.h"
#include "lxguard/link/message.h"
#include "lxguard/link/session.h"

using lxg::Alert;
using lxg::NodeState;
using lxg::Reject;
using lxg::TrainEvent;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes make_key(std::uint8_t seed, std::size_t n = 32) {
  Bytes k(n);
  for (std::size_t i = 0; i < n; ++i) k[i] = static_cast<std::uint8_t>(seed + 29 * i);
  return k;
}
lxg::ByteSpan span(const Bytes& v) { return lxg::ByteSpan(v.data(), v.size()); }
Bytes hex(const char* h) {
  Bytes out;
  for (std::size_t i = 0; h[i] && h[i + 1]; i += 2) {
    auto nib = [](char c) { return static_cast<std::uint8_t>(c <= '9' ? c - '0' : c - 'a' + 10); };
    out.push_back(static_cast<std::uint8_t>(nib(h[i]) << 4 | nib(h[i + 1])));
  }
  return out;
}

const Bytes kKey = make_key(3);
const Bytes kKey2 = make_key(90);
constexpr std::uint32_t kNode = 7;
const Bytes kSeed = make_key(200, 32);

Alert clear_alert() {
  Alert a;
  a.state = NodeState::kMonitor;
  a.lidar_time_valid = true;
  a.lidar_t_us = 1000;
  a.frame = 5;
  return a;  // no objects, no alarm: an "all clear"
}

lxg::TrainSettings train_settings() {
  lxg::TrainSettings s;
  s.node_id = kNode;
  return s;
}

// A node and a train on an in-memory link. The node's clock is the train's plus an offset (the
// clocks are not synchronised). Every datagram either way can be inspected, dropped or delayed
// by the test.
struct Link {
  lxg::SessionNode node;
  lxg::SessionTrain train;
  std::uint64_t now = 1000000;               // train clock
  std::uint64_t node_offset = 77000000000;   // node clock = now + offset
  std::vector<Bytes> recording;              // every frame the node sent

  explicit Link(std::uint32_t epoch = 1, const Bytes& node_key = kKey, const Bytes& train_key = kKey,
                std::uint16_t node_kid = 1, std::uint16_t train_kid = 1) {
    REQUIRE(node.init(kNode, epoch, node_kid, span(node_key)));
    REQUIRE(train.init(train_settings(), train_kid, span(train_key), span(kSeed), now));
  }
  std::uint64_t node_now() const { return now + node_offset; }

  Bytes poll() {
    Bytes out(lxg::kMaxSessionFrameBytes);
    auto n = train.poll(now, lxg::MutableByteSpan(out.data(), out.size()));
    REQUIRE(n.is_ok());
    out.resize(*n);
    return out;
  }
  // The node's reply to a train frame (empty when none, or refused).
  Bytes to_node(const Bytes& d) {
    Bytes out(lxg::kMaxSessionFrameBytes);
    auto n = node.on_datagram(span(d), node_now(), lxg::MutableByteSpan(out.data(), out.size()));
    if (!n.is_ok()) return {};
    out.resize(*n);
    return out;
  }
  Bytes from_node(Alert a = clear_alert()) {
    Bytes out(lxg::kMaxSessionFrameBytes);
    auto n = node.send(a, node_now(), lxg::MutableByteSpan(out.data(), out.size()));
    REQUIRE(n.is_ok());
    out.resize(*n);
    recording.push_back(out);
    return out;
  }
  lxg::TrainOutcome to_train(const Bytes& d) {
    Alert a;
    return train.accept(span(d), now, &a);
  }
  // Challenge, answer, confirm with no loss; true when the node is in the session after.
  bool handshake() {
    const Bytes ch = poll();
    if (ch.size() != lxg::kChallengeBytes) return false;
    const Bytes ans = to_node(ch);
    now += 3000;
    if (to_train(ans).event != TrainEvent::kSessionOpen) return false;
    const Bytes conf = poll();
    if (conf.size() != lxg::kConfirmBytes) return false;
    to_node(conf);
    now += 2000;
    return node.in_session();
  }
  // One sweep: the node sends, the train receives after `delay_us`.
  Reject sweep(std::uint64_t delay_us = 1000, std::uint64_t period_us = 100000) {
    now += period_us - delay_us;
    const Bytes d = from_node();
    now += delay_us;
    return to_train(d).reason;
  }
};

std::uint32_t accepted_of(lxg::SessionTrain& train, const std::vector<Bytes>& frames, std::uint64_t& now,
                          std::uint64_t step_us = 100000) {
  std::uint32_t n = 0;
  for (const Bytes& f : frames) {
    now += step_us;
    Alert a;
    if (train.accept(span(f), now, &a).event == TrainEvent::kAlert) ++n;
  }
  return n;
}

}  // namespace

TEST_CASE("hkdf: RFC 5869 test cases 1 and 3", "[session][crypto]") {
  const Bytes ikm(22, 0x0b);
  Bytes okm(42);
  REQUIRE(lxg::hkdf_sha256(span(hex("000102030405060708090a0b0c")), span(ikm), span(hex("f0f1f2f3f4f5f6f7f8f9")),
                           lxg::MutableByteSpan(okm.data(), okm.size())));
  CHECK(okm == hex("3cb25f25faacd57a90434f64d0362f2a2d2d0a90cf1a5a4c5db02d56ecc4c5bf34007208d5b887185865"));
  REQUIRE(lxg::hkdf_sha256(lxg::ByteSpan(), span(ikm), lxg::ByteSpan(), lxg::MutableByteSpan(okm.data(), okm.size())));
  CHECK(okm == hex("8da4e775a563c18f715f802a063c5a31b8a11f5c5ee1879ec3454e5f3c738d2d9d201395faa4b61a96c8"));
  Bytes big(lxg::kMaxHkdfBytes + 1);
  CHECK_FALSE(lxg::hkdf_sha256(span(ikm), span(ikm), span(ikm), lxg::MutableByteSpan(big.data(), big.size())));
  CHECK_FALSE(lxg::hkdf_sha256(span(ikm), span(ikm), span(ikm), lxg::MutableByteSpan()));
}

TEST_CASE("drbg: deterministic per seed, new with every epoch and every stir", "[session][drbg]") {
  auto draw = [](std::uint32_t epoch, bool stir) {
    lxg::HmacDrbg d;
    std::uint8_t e[4];
    lxg::store_le32(e, epoch);
    d.instantiate(span(kKey), lxg::ByteSpan(e, 4));
    if (stir) d.stir(span(make_key(1, 8)));
    Bytes out(48);
    REQUIRE(d.generate(lxg::MutableByteSpan(out.data(), out.size())));
    Bytes second(48);
    REQUIRE(d.generate(lxg::MutableByteSpan(second.data(), second.size())));
    CHECK(out != second);  // never the same nonce twice from one state
    return out;
  };
  CHECK(draw(1, false) == draw(1, false));
  CHECK(draw(1, false) != draw(2, false));
  CHECK(draw(1, false) != draw(1, true));
  lxg::HmacDrbg never;
  std::uint8_t b[4];
  CHECK_FALSE(never.generate(lxg::MutableByteSpan(b, 4)));
}

TEST_CASE("session: handshake, then every alert of the session accepted", "[session]") {
  Link l;
  CHECK_FALSE(l.train.in_session());
  REQUIRE(l.handshake());
  CHECK(l.train.session_id() == l.node.session_id());
  CHECK(l.train.session_id() != 0);
  for (int i = 0; i < 50; ++i) REQUIRE(l.sweep() == Reject::kNone);
  CHECK(l.train.counters().receiver.accepted == 50);
  CHECK(l.train.counters().receiver.rejected_total() == 0);
  CHECK(l.train.counters().sessions == 1);
  CHECK(l.node.counters().sessions == 1);
  // A full alert with objects round trips too.
  Alert a = clear_alert();
  a.alarm = true;
  for (std::uint32_t i = 0; i < lxg::kMaxMessageObjects; ++i) {
    lxg::AlertObject o;
    o.id = i + 1;
    REQUIRE(a.objects.push_back(o));
  }
  l.now += 100000;
  const Bytes full = l.from_node(a);
  CHECK(full.size() == lxg::kMaxSessionFrameBytes);
  Alert got;
  REQUIRE(l.train.accept(span(full), l.now, &got).event == TrainEvent::kAlert);
  CHECK(got.objects.size() == lxg::kMaxMessageObjects);
  CHECK(got.alarm);
}

TEST_CASE("session: a node without a session sends only no-session heartbeats, never a clear", "[session]") {
  Link l;
  const Bytes beat = l.from_node();
  CHECK(beat.size() == lxg::kNoSessionBytes);
  CHECK(l.to_train(beat).reason == Reject::kNoSession);
  CHECK(l.train.counters().no_session_beats == 1);
  l.now += 1500000;
  CHECK(l.to_train(l.from_node()).reason == Reject::kNoSession);
  CHECK(l.train.check_silence(l.now));  // no valid message: silence, an alarm
}

TEST_CASE("session: recordings replayed to a fresh receiver, a restarted one, after a node reboot", "[session]") {
  Link l;
  REQUIRE(l.handshake());
  for (int i = 0; i < 13; ++i) REQUIRE(l.sweep() == Reject::kNone);
  const std::vector<Bytes> recording = l.recording;  // the handshake's answer is in it too? no: alerts only
  REQUIRE(recording.size() == 13);

  SECTION("a fresh receiver, at the recording's pace, before and after it opens its own session") {
    lxg::SessionTrain fresh;
    std::uint64_t now = l.now + 10000000;
    REQUIRE(fresh.init(train_settings(), 1, span(kKey), span(make_key(9)), now));
    CHECK(accepted_of(fresh, recording, now) == 0);
    CHECK(fresh.counters().receiver.of(Reject::kWrongSession) == 13);
    CHECK(fresh.check_silence(now + 2000000));
  }
  SECTION("the same receiver after a restart (re-initialised), even with the same seed") {
    REQUIRE(l.train.init(train_settings(), 1, span(kKey), span(kSeed), l.now));
    std::uint64_t now = l.now;
    CHECK(accepted_of(l.train, recording, now) == 0);
    // It opens a new session with the real node; the recording still never verifies.
    l.now = now;
    REQUIRE(l.handshake());
    CHECK(l.node.session_id() != 0);
    now = l.now;
    CHECK(accepted_of(l.train, recording, now) == 0);
    l.now = now;
    CHECK(l.sweep() == Reject::kNone);
  }
  SECTION("after a node reboot: the new boot's session does not accept the old one's recording") {
    REQUIRE(l.node.init(kNode, 2, 1, span(kKey)));  // the boot epoch went up
    l.now += 100000;
    CHECK(l.to_train(l.from_node()).reason == Reject::kNoSession);  // asks for a renewal
    REQUIRE(l.handshake());
    std::uint64_t now = l.now;
    CHECK(accepted_of(l.train, recording, now) == 0);
    l.now = now;
    CHECK(l.sweep() == Reject::kNone);
  }
  SECTION("the train's own live session, replayed later: old sequence numbers, or stale") {
    std::uint64_t now = l.now;
    CHECK(accepted_of(l.train, recording, now) == 0);
    CHECK(l.train.counters().receiver.of(Reject::kOldSequence) + l.train.counters().receiver.of(Reject::kReplayed) == 13);
  }
}

TEST_CASE("session: an answer replayed from an old handshake never opens a session", "[session]") {
  Link l;
  const Bytes ch = l.poll();
  const Bytes ans = l.to_node(ch);
  REQUIRE(l.to_train(ans).event == TrainEvent::kSessionOpen);
  lxg::SessionTrain fresh;
  REQUIRE(fresh.init(train_settings(), 1, span(kKey), span(make_key(11)), l.now));
  Alert a;
  CHECK(fresh.accept(span(ans), l.now, &a).reason == Reject::kUnexpected);  // no challenge open
  Bytes c(lxg::kMaxSessionFrameBytes);
  REQUIRE(fresh.poll(l.now, lxg::MutableByteSpan(c.data(), c.size())).is_ok());
  CHECK(fresh.accept(span(ans), l.now, &a).reason == Reject::kUnexpected);  // another Rt
  CHECK(fresh.counters().sessions == 0);
}

TEST_CASE("session: a delayed stream is rejected within the freshness bound", "[session]") {
  Link l;
  REQUIRE(l.handshake());
  REQUIRE(l.sweep(1000) == Reject::kNone);
  // Delays below freshness - retry - drift always pass; anything above freshness never does.
  const std::uint64_t f = lxg::kDefaultFreshnessUs, r = lxg::kDefaultRetryUs;
  CHECK(l.sweep(f - r - 20000, f) == Reject::kNone);
  CHECK(l.sweep(f + 1000, 2 * f) == Reject::kStale);
  CHECK(l.sweep(1000) == Reject::kNone);
  // A whole stream delayed by a constant 2 s (the attacker holds every message back) after an
  // honest handshake: every message is stale.
  std::vector<Bytes> held;
  for (int i = 0; i < 20; ++i) {
    l.now += 100000;
    held.push_back(l.from_node());
  }
  std::uint64_t now = l.now;  // message i arrives 2 s after it was sent
  std::uint32_t accepted = 0;
  for (const Bytes& d : held) {
    now += 100000;
    Alert a;
    if (l.train.accept(span(d), now, &a).event == TrainEvent::kAlert) ++accepted;
  }
  CHECK(accepted == 0);
  CHECK(l.train.counters().receiver.of(Reject::kStale) >= 20);
}

TEST_CASE("session: a delayed handshake never opens a session; silence meanwhile", "[session]") {
  Link l;
  // Every frame from the node arrives 2 s late: the answer is late, and is retried forever.
  for (int i = 0; i < 20; ++i) {
    const Bytes ch = l.poll();
    const Bytes ans = ch.empty() ? Bytes() : l.to_node(ch);
    l.now += 300000;
    if (!ans.empty()) {
      const auto o = l.to_train(ans);
      CHECK((o.reason == Reject::kLateAnswer || o.reason == Reject::kUnexpected));
    }
  }
  CHECK_FALSE(l.train.in_session());
  CHECK(l.train.check_silence(l.now));
}

TEST_CASE("session: a lost challenge, a late answer and a lost confirm are retried", "[session]") {
  Link l;
  const std::uint64_t start = l.now;
  const Bytes lost = l.poll();
  REQUIRE(lost.size() == lxg::kChallengeBytes);
  CHECK(l.poll().empty());  // not yet: retry_us has not passed
  l.now += lxg::kDefaultRetryUs;
  const Bytes ch2 = l.poll();  // the retry, a new Rt
  REQUIRE(ch2.size() == lxg::kChallengeBytes);
  CHECK(std::memcmp(ch2.data() + 20, lost.data() + 20, 16) != 0);
  CHECK(l.train.counters().challenges == 2);

  // Answered late: the node answers, the answer arrives after retry_us.
  const Bytes late = l.to_node(ch2);
  l.now += lxg::kDefaultRetryUs + 1;
  CHECK(l.to_train(late).reason == Reject::kLateAnswer);
  // Meanwhile the node has no session and the train is silent: an alarm.
  l.now += lxg::kDefaultSilenceUs;
  CHECK(l.train.check_silence(l.now));
  CHECK(l.to_train(l.from_node()).reason == Reject::kNoSession);

  // The retry is answered in time; the first confirm is lost, the second arrives.
  const Bytes ch3 = l.poll();
  REQUIRE(ch3.size() == lxg::kChallengeBytes);
  REQUIRE(l.to_train(l.to_node(ch3)).event == TrainEvent::kSessionOpen);
  const Bytes lost_confirm = l.poll();
  REQUIRE(lost_confirm.size() == lxg::kConfirmBytes);
  l.now += 100000;
  CHECK(l.to_train(l.from_node()).reason == Reject::kNoSession);  // node still without session
  l.now += lxg::kDefaultRetryUs;
  const Bytes confirm = l.poll();
  REQUIRE(confirm.size() == lxg::kConfirmBytes);
  l.to_node(confirm);
  REQUIRE(l.node.in_session());
  CHECK(l.sweep() == Reject::kNone);
  CHECK_FALSE(l.train.check_silence(l.now));
  CHECK(l.train.counters().receiver.silences == 1);
  INFO("time to first accepted alert " << (l.now - start));
}

TEST_CASE("session: renewal every rekey period, no alert lost or rejected across it", "[session]") {
  Link l;
  REQUIRE(l.handshake());
  const std::uint64_t first = l.train.session_id();
  std::uint32_t rejected = 0;
  for (int i = 0; i < 1300; ++i) {  // 130 s of sweeps: two renewals
    if (l.sweep() != Reject::kNone) ++rejected;
    // The train's frames reach the node within the sweep.
    const Bytes out = l.poll();
    if (!out.empty()) {
      const Bytes reply = l.to_node(out);
      if (!reply.empty()) REQUIRE(l.to_train(reply).event == TrainEvent::kSessionOpen);
    }
  }
  CHECK(rejected == 0);
  CHECK(l.train.counters().sessions == 3);
  CHECK(l.train.session_id() != first);
  CHECK(l.node.session_id() == l.train.session_id());
  CHECK_FALSE(l.train.check_silence(l.now));
}

namespace {

// Forges valid-tag frames of the live session: the test knows the key and saw Rt and Rn.
struct Forger {
  lxg::HmacSha256 mac;
  std::uint64_t id = 0;
  void learn(const Bytes& answer) {
    const lxg::SessionSecrets s =
        lxg::derive_session(span(kKey), kNode, 1, answer.data() + 20, answer.data() + 36);
    mac.set_key(lxg::ByteSpan(s.key, sizeof s.key));
    id = s.id;
  }
  Bytes alert(std::uint64_t seq, std::uint64_t node_us) {
    Bytes out(lxg::kMaxSessionFrameBytes);
    const std::uint8_t head[20] = {'L', 'X', 'G', 'S', 1, 4, 1, 0, kNode, 0, 0, 0};
    std::memcpy(out.data(), head, 20);
    for (int i = 0; i < 8; ++i) out[12 + i] = static_cast<std::uint8_t>(id >> (8 * i));
    Alert a = clear_alert();
    a.node_id = kNode;
    a.sequence = seq;
    a.node_time_us = node_us;
    auto n = lxg::encode_alert_framed(a, mac, lxg::MutableByteSpan(out.data(), out.size()), 20);
    REQUIRE(n.is_ok());
    out.resize(*n);
    return out;
  }
};

}  // namespace

TEST_CASE("session: bounded jumps: node times ahead of the train's clock, sequence steps", "[session]") {
  Link l;
  const Bytes ch = l.poll();
  const Bytes ans = l.to_node(ch);
  REQUIRE(l.to_train(ans).event == TrainEvent::kSessionOpen);
  l.to_node(l.poll());
  Forger f;
  f.learn(ans);
  const std::uint64_t tn0 = lxg::load_le32(ans.data() + 52) | std::uint64_t{lxg::load_le32(ans.data() + 56)} << 32;
  const std::uint64_t seq0 = lxg::load_le32(ans.data() + 60) | std::uint64_t{lxg::load_le32(ans.data() + 64)} << 32;
  l.now += 100000;
  CHECK(l.to_train(f.alert(seq0 + 1, tn0 + 100000)).reason == Reject::kNone);
  // One second ahead of what the train's clock allows.
  CHECK(l.to_train(f.alert(seq0 + 2, tn0 + 1100000)).reason == Reject::kClockJump);
  // 2^62 and the largest time an alert may carry: no overflow, named.
  CHECK(l.to_train(f.alert(seq0 + 2, std::uint64_t{1} << 62)).reason == Reject::kClockJump);
  CHECK(l.to_train(f.alert(seq0 + 2, lxg::kMaxNodeTimeUs - 1)).reason == Reject::kClockJump);
  // Before the session (or backwards).
  CHECK(l.to_train(f.alert(seq0 + 2, tn0 - 1)).reason == Reject::kClockJump);
  // A sequence step of 1000 in 1 ms of node time; the largest sequence.
  CHECK(l.to_train(f.alert(seq0 + 1001, tn0 + 101000)).reason == Reject::kSequenceJump);
  CHECK(l.to_train(f.alert(std::numeric_limits<std::uint64_t>::max(), tn0 + 101000)).reason == Reject::kSequenceJump);
  // Nothing moved: the next honest step is accepted.
  CHECK(l.to_train(f.alert(seq0 + 2, tn0 + 101000)).reason == Reject::kNone);
  CHECK(l.train.counters().receiver.accepted == 2);
}

TEST_CASE("session: every single-bit flip and every truncation of a session alert is rejected", "[session]") {
  Link l;
  REQUIRE(l.handshake());
  Alert a = clear_alert();
  lxg::AlertObject o;
  o.id = 1;
  REQUIRE(a.objects.push_back(o));
  l.now += 100000;
  const Bytes good = l.from_node(a);
  for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
    Bytes bad = good;
    bad[bit / 8] = static_cast<std::uint8_t>(bad[bit / 8] ^ (1u << (bit % 8)));
    Alert out;
    INFO("bit " << bit);
    REQUIRE(l.train.accept(span(bad), l.now, &out).event == TrainEvent::kRejected);
  }
  for (std::size_t n = 0; n < good.size(); ++n) {
    Alert out;
    REQUIRE(l.train.accept(lxg::ByteSpan(good.data(), n), l.now, &out).event == TrainEvent::kRejected);
  }
  Bytes longer = good;
  longer.push_back(0);
  Alert out;
  CHECK(l.train.accept(span(longer), l.now, &out).reason == Reject::kOversized);
  CHECK(l.train.counters().receiver.accepted == 0);
  CHECK(l.to_train(good).reason == Reject::kNone);  // the original still verifies
  CHECK(l.to_train(good).reason == Reject::kReplayed);
  // Wrong node, a train's frame sent back, an unknown key id.
  Bytes other = good;
  other[8] = 8;
  CHECK(l.to_train(other).reason == Reject::kWrongNode);
  Bytes confirm_like(lxg::kConfirmBytes, 0);
  std::memcpy(confirm_like.data(), "LXGS", 4);
  confirm_like[4] = 1;
  confirm_like[5] = 3;
  confirm_like[6] = 1;
  confirm_like[8] = kNode;
  CHECK(l.to_train(confirm_like).reason == Reject::kBadFrame);
  Bytes kid = good;
  kid[6] = 9;
  CHECK(l.to_train(kid).reason == Reject::kUnknownKey);
}

TEST_CASE("session: random datagrams are never accepted at either end", "[session]") {
  Link l;
  REQUIRE(l.handshake());
  std::uint32_t x = 12345;
  auto rnd = [&x] { return x = x * 1664525u + 1013904223u; };
  for (int i = 0; i < 3000; ++i) {
    Bytes d(rnd() % 1200);
    for (auto& b : d) b = static_cast<std::uint8_t>(rnd() >> 24);
    if (i % 2 == 0 && d.size() >= 20) {  // a plausible header: only the rest is random
      std::memcpy(d.data(), "LXGS", 4);
      d[4] = 1;
      d[5] = static_cast<std::uint8_t>(1 + rnd() % 5);
      d[6] = 1;
      d[7] = 0;
      lxg::store_le32(d.data() + 8, kNode);
    }
    Alert a;
    REQUIRE(l.train.accept(span(d), l.now, &a).event == TrainEvent::kRejected);
    Bytes reply(lxg::kMaxSessionFrameBytes);
    const std::uint64_t sid = l.node.session_id();
    (void)l.node.on_datagram(span(d), l.node_now(), lxg::MutableByteSpan(reply.data(), reply.size()));
    REQUIRE(l.node.session_id() == sid);  // a random confirm never switches the node
  }
  CHECK(l.sweep() == Reject::kNone);
}

TEST_CASE("session: key ids and rotation with an overlap", "[session]") {
  SECTION("the train holds old and new, the node only the new: the train alternates and finds it") {
    Link l(1, kKey2, kKey2, 2, 2);
    REQUIRE(l.train.install_key(1, span(kKey)));  // the newest, but the node does not have it yet
    bool open = false;
    for (int i = 0; i < 6 && !open; ++i) {
      const Bytes ch = l.poll();
      if (!ch.empty()) {
        const Bytes ans = l.to_node(ch);
        if (!ans.empty()) open = l.to_train(ans).event == TrainEvent::kSessionOpen;
      }
      l.now += lxg::kDefaultRetryUs;
    }
    REQUIRE(open);
    l.to_node(l.poll());
    REQUIRE(l.node.in_session());
    CHECK(l.sweep() == Reject::kNone);
  }
  SECTION("the node holds old and new (site bundle overlap), the train moves to the new") {
    Link l;
    REQUIRE(l.node.install_key(2, span(kKey2)));
    REQUIRE(l.handshake());  // still under key 1
    CHECK(l.sweep() == Reject::kNone);
    lxg::SessionTrain newer;
    REQUIRE(newer.init(train_settings(), 2, span(kKey2), span(kSeed), l.now));
    l.train = newer;
    REQUIRE(l.handshake());
    CHECK(l.sweep() == Reject::kNone);
    // The node retires the old key: a challenge under it is refused.
    REQUIRE(l.node.retire_key(1));
    CHECK_FALSE(l.node.retire_key(1));
    lxg::SessionTrain old;
    REQUIRE(old.init(train_settings(), 1, span(kKey), span(kSeed), l.now));
    Bytes ch(lxg::kChallengeBytes);
    REQUIRE(*old.poll(l.now, lxg::MutableByteSpan(ch.data(), ch.size())) == lxg::kChallengeBytes);
    CHECK(l.to_node(ch).empty());
    CHECK(l.node.in_session());  // the live session under key 2 is untouched
  }
  SECTION("a third key is refused until one is retired; a retired key's frames are unknown") {
    Link l;
    REQUIRE(l.handshake());
    const Bytes frame = l.from_node();
    REQUIRE(l.train.install_key(2, span(kKey2)));
    CHECK_FALSE(l.train.install_key(3, span(make_key(5))));
    REQUIRE(l.train.retire_key(1));
    CHECK(l.to_train(frame).reason == Reject::kUnknownKey);
    CHECK_FALSE(l.train.in_session());
  }
}

TEST_CASE("session: the node answers at most one challenge per kMinAnswerGapUs", "[session]") {
  Link l;
  const Bytes ch = l.poll();
  CHECK(l.to_node(ch).size() == lxg::kAnswerBytes);
  l.now += lxg::kMinAnswerGapUs - 1;
  CHECK(l.to_node(ch).empty());  // a flood of challenges costs the node nothing more
  CHECK(l.node.counters().ignored == 1);
  l.now += 1;
  CHECK(l.to_node(ch).size() == lxg::kAnswerBytes);
  CHECK(l.node.counters().challenges == 2);
}

TEST_CASE("session: settings and keys refused at init", "[session]") {
  lxg::SessionNode n;
  CHECK_FALSE(n.init(0, 1, 1, span(kKey)));
  CHECK_FALSE(n.init(kNode, 1, 1, span(make_key(1, 31))));
  CHECK_FALSE(n.init(kNode, 1, 1, span(make_key(1, 65))));
  CHECK_FALSE(n.init(kNode, 1, 1, span(kKey), lxg::ByteSpan(), 0));
  CHECK(n.init(kNode, 1, 1, span(kKey)));
  lxg::SessionTrain t;
  lxg::TrainSettings s = train_settings();
  CHECK(t.init(s, 1, span(kKey), span(kSeed), 0));
  CHECK_FALSE(t.init(s, 1, span(kKey), span(make_key(1, 16)), 0));
  s.retry_us = s.freshness_us;
  CHECK_FALSE(t.init(s, 1, span(kKey), span(kSeed), 0));
  s = train_settings();
  s.node_id = 0;
  CHECK_FALSE(t.init(s, 1, span(kKey), span(kSeed), 0));
  s = train_settings();
  s.rekey_us = s.max_session_us;
  CHECK_FALSE(t.init(s, 1, span(kKey), span(kSeed), 0));
}
