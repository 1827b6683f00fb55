// The alert message: byte layout as documented, round trips, every rejection by name, bit flips
// anywhere, freshness, heartbeat and silence.
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "lxguard/link/crypto.h"
#include "lxguard/base/fixed.h"
#include "lxguard/link/message.h"

using lxg::Alert;
using lxg::AlertObject;
using lxg::NodeState;
using lxg::Reject;

namespace {

std::vector<std::uint8_t> make_key(std::uint8_t seed, std::size_t n = 32) {
  std::vector<std::uint8_t> k(n);
  for (std::size_t i = 0; i < n; ++i) k[i] = static_cast<std::uint8_t>(seed + 17 * i);
  return k;
}
lxg::ByteSpan span(const std::vector<std::uint8_t>& v) { return lxg::ByteSpan(v.data(), v.size()); }

const std::vector<std::uint8_t> kKey = make_key(1);
constexpr std::uint32_t kNode = 7;

AlertObject object(std::uint32_t id) {
  AlertObject o;
  o.id = id;
  o.points = 100 + id;
  o.bbox_mm = {-12500 + static_cast<std::int32_t>(id), 3000, -1700, 12500, 14000, 2300};
  o.centroid_mm = {-1, 5000 + static_cast<std::int32_t>(id), 250};
  o.velocity_mm_s = {-13888, 2, static_cast<std::int32_t>(id) - 8};
  o.dwell_ms = 40000 + id;
  o.unseen_frames = static_cast<std::uint16_t>(id % 3);
  o.in_cr = id % 2 == 0;
  return o;
}

Alert monitor_alert(std::size_t objects) {
  Alert a;
  a.state = NodeState::kMonitor;
  a.alarm = objects > 0;
  a.lidar_time_valid = true;
  a.lidar_t_us = 3599999999u;
  a.frame = 1234;
  a.link = {lxg::LinkState::kReady, lxg::LinkReason::kModuleReboot, 3, 17};  // round-trips too
  for (std::size_t i = 0; i < objects; ++i) REQUIRE(a.objects.push_back(object(static_cast<std::uint32_t>(i + 1))));
  return a;
}

// A message from a sender in `epoch`, already advanced by `skip` messages.
struct Node {
  lxg::AlertSender sender;
  explicit Node(std::uint32_t epoch = 3, std::uint32_t node = kNode,
                const std::vector<std::uint8_t>& key = kKey) {
    REQUIRE(sender.init(span(key), node, epoch));
  }
  std::vector<std::uint8_t> send(Alert&& a, std::uint64_t node_time_us) { return send(a, node_time_us); }
  // Stamps `a` with node id, sequence and node time, as the sender does.
  std::vector<std::uint8_t> send(Alert& a, std::uint64_t node_time_us) {
    std::vector<std::uint8_t> out(lxg::kMaxMessageBytes);
    auto n = sender.send(a, node_time_us, lxg::MutableByteSpan(out.data(), out.size()));
    REQUIRE(n.is_ok());
    out.resize(*n);
    return out;
  }
};

lxg::Receiver receiver(std::uint64_t now_us = 0, std::uint32_t expected = kNode) {
  lxg::Receiver r;
  lxg::ReceiverSettings s;
  s.expected_node = expected;
  REQUIRE(r.init(s, span(kKey), now_us));
  return r;
}

Reject feed(lxg::Receiver& r, const std::vector<std::uint8_t>& m, std::uint64_t now_us,
            Alert* out = nullptr) {
  Alert scratch;
  return r.accept(lxg::ByteSpan(m.data(), m.size()), now_us, out ? out : &scratch);
}

// Recomputes the tag after a deliberate edit, to reach the checks behind the MAC.
void remac(std::vector<std::uint8_t>& m, const std::vector<std::uint8_t>& key = kKey) {
  const std::size_t body = m.size() - lxg::kAlertTagBytes;
  lxg::hmac_sha256(span(key), lxg::ByteSpan(m.data(), body), m.data() + body);
}

void require_same(const Alert& a, const Alert& b) {
  CHECK(a.node_id == b.node_id);
  CHECK(a.sequence == b.sequence);
  CHECK(a.node_time_us == b.node_time_us);
  CHECK(a.lidar_t_us == b.lidar_t_us);
  CHECK(a.lidar_time_valid == b.lidar_time_valid);
  CHECK(a.frame == b.frame);
  CHECK(a.state == b.state);
  CHECK(a.alarm == b.alarm);
  CHECK(a.objects_truncated == b.objects_truncated);
  CHECK(a.watchdog_off == b.watchdog_off);
  CHECK(a.fault == b.fault);
  CHECK(a.link == b.link);
  REQUIRE(a.objects.size() == b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) CHECK(a.objects[i] == b.objects[i]);
}

}  // namespace

TEST_CASE("message: bytes are where the header's table says") {
  Node node(0x01020304u);
  Alert a = monitor_alert(2);
  a.objects_truncated = true;
  a.link = {lxg::LinkState::kReady, lxg::LinkReason::kWifiDisconnect, 0x0203, 0x04050607u};
  const auto m = node.send(a, 0x1122334455667788ull);
  REQUIRE(m.size() == 48 + 2 * 64 + 32);
  const std::uint8_t* p = m.data();
  CHECK(std::memcmp(p, "LXGA", 4) == 0);
  CHECK(p[4] == 2);
  CHECK(p[5] == 3);                      // monitor
  CHECK(p[6] == (1 | 2 | 4));            // alarm, lidar time valid, truncated
  CHECK(p[7] == 2);
  CHECK(lxg::load_le16(p + 8) == m.size());
  CHECK(lxg::load_le16(p + 10) == 0);    // no fault
  CHECK(lxg::load_le32(p + 12) == kNode);
  CHECK(lxg::load_le32(p + 16) == 0);    // counter of the first message of this boot
  CHECK(lxg::load_le32(p + 20) == 0x01020304u);  // boot epoch: the high half of the sequence
  CHECK(lxg::load_le32(p + 24) == 0x55667788u);
  CHECK(lxg::load_le32(p + 28) == 0x11223344u);
  CHECK(lxg::load_le32(p + 32) == 3599999999u);
  CHECK(lxg::load_le32(p + 36) == 1234u);
  CHECK(p[40] == 5);                              // link ready
  CHECK(p[41] == 5);                              // its last failure: wifi_disconnect
  CHECK(lxg::load_le16(p + 42) == 0x0203);        // drops
  CHECK(lxg::load_le32(p + 44) == 0x04050607u);   // messages lost
  const std::uint8_t* o = p + 48 + 64;  // the second object, id 2
  CHECK(lxg::load_le32(o + 0) == 2);
  CHECK(lxg::load_le32(o + 4) == 102);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(o + 8)) == -12498);
  CHECK(lxg::load_le32(o + 12) == 3000);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(o + 16)) == -1700);
  CHECK(lxg::load_le32(o + 28) == 2300);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(o + 32)) == -1);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(o + 44)) == -13888);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(o + 52)) == -6);
  CHECK(lxg::load_le32(o + 56) == 40002u);
  CHECK(lxg::load_le16(o + 60) == 2);
  CHECK(lxg::load_le16(o + 62) == 1);   // id 2 is inside the CR
  CHECK(lxg::load_le16(p + 48 + 62) == 0);
  // The tag is HMAC-SHA256 of everything before it, under the node's key.
  const auto tag = lxg::hmac_sha256(span(kKey), lxg::ByteSpan(p, m.size() - 32));
  CHECK(std::memcmp(tag.data(), p + m.size() - 32, 32) == 0);
}

TEST_CASE("message: the watchdog flag is bit 3 and round trips") {
  Node node(7);
  Alert a = monitor_alert(0);
  a.watchdog_off = true;
  const auto m = node.send(a, 1000);
  CHECK(m[6] == (2 | 8));  // lidar time valid, watchdog off
  lxg::Receiver r = receiver();
  Alert got;
  REQUIRE(feed(r, m, 1500, &got) == Reject::kNone);
  CHECK(got.watchdog_off);
}

TEST_CASE("message: round trips with 0, 1 and the maximum number of objects") {
  Node node;
  auto r = receiver();
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, lxg::kMaxMessageObjects}) {
    Alert a = monitor_alert(n);
    if (n == 1) {  // extremes of every signed field
      a.objects[0].bbox_mm = {std::numeric_limits<std::int32_t>::min(), -1, 0, 0, 0,
                              std::numeric_limits<std::int32_t>::max()};
      a.objects[0].velocity_mm_s = {std::numeric_limits<std::int32_t>::min(), 0,
                                    std::numeric_limits<std::int32_t>::max()};
      a.objects[0].points = std::numeric_limits<std::uint32_t>::max();
      a.objects[0].unseen_frames = 65535;
    }
    const auto m = node.send(a, 1000 * (n + 1));
    CHECK(m.size() == lxg::kMinMessageBytes + 64 * n);
    Alert got;
    REQUIRE(feed(r, m, 1000 * (n + 1) + 200, &got) == Reject::kNone);
    require_same(got, a);  // send() stamped node id, sequence and node time into `a`
  }
  CHECK(lxg::kMaxMessageBytes == 1104);
  CHECK(r.counters().accepted == 3);
  CHECK(r.counters().rejected_total() == 0);
}

TEST_CASE("message: every node state and fault code round trips") {
  Node node;
  auto r = receiver();
  std::uint64_t t = 10;
  const NodeState states[] = {NodeState::kStandby, NodeState::kWarmup, NodeState::kCalibrating,
                              NodeState::kMonitor};
  for (NodeState s : states) {
    Alert a;
    a.state = s;
    Alert got;
    REQUIRE(feed(r, node.send(a, t), t, &got) == Reject::kNone);
    CHECK(got.state == s);
    CHECK_FALSE(got.lidar_time_valid);
    t += 250000;
  }
  for (std::uint16_t f = 1; f < lxg::kFaultCodeCount; ++f) {
    Alert a;
    a.state = NodeState::kFault;
    a.fault = static_cast<lxg::FaultCode>(f);
    a.alarm = true;
    Alert got;
    REQUIRE(feed(r, node.send(a, t), t, &got) == Reject::kNone);
    CHECK(got.fault == a.fault);
    CHECK(std::string(lxg::fault_code_name(got.fault)) != "unknown");
    t += 250000;
  }
  CHECK(std::string(lxg::node_state_name(NodeState::kCalibrating)) == "calibrating");
  CHECK(std::string(lxg::fault_code_name(lxg::FaultCode::kFovCoverage)) == "fov_coverage");
}

TEST_CASE("message: the encoder refuses what the receiver would refuse") {
  Node node;
  std::vector<std::uint8_t> out(lxg::kMaxMessageBytes);
  const lxg::MutableByteSpan buf(out.data(), out.size());
  auto refused = [&](Alert a, const char* why) {
    auto n = node.sender.send(a, 5, buf);
    REQUIRE_FALSE(n.is_ok());
    CHECK(std::string(n.status().reason()) == why);
  };
  Alert a;
  a.state = NodeState::kFault;  // fault without a code
  refused(a, "alert: a fault code is required in the fault state and only there");
  a = Alert();
  a.fault = lxg::FaultCode::kLidarSilent;  // a code outside the fault state
  refused(a, "alert: a fault code is required in the fault state and only there");
  a = Alert();
  a.state = static_cast<NodeState>(5);
  refused(a, "alert: unknown node state");
  a = Alert();
  a.state = NodeState::kFault;
  a.fault = static_cast<lxg::FaultCode>(lxg::kFaultCodeCount);
  refused(a, "alert: unknown fault code");
  a = monitor_alert(0);
  a.lidar_t_us = lxg::kLidarHourUs;
  refused(a, "alert: lidar time must be below one hour, and 0 when not valid");
  a.lidar_time_valid = false;
  a.lidar_t_us = 5;
  refused(a, "alert: lidar time must be below one hour, and 0 when not valid");
  a = monitor_alert(3);
  a.objects[2].bbox_mm[2] = a.objects[2].bbox_mm[5] + 1;
  refused(a, "alert: object box with min > max");
  // Nothing was sent: the sequence did not advance.
  CHECK(node.sender.next_sequence() == (std::uint64_t{3} << 32));
  // A buffer one byte short.
  a = monitor_alert(2);
  auto n = node.sender.send(a, 5, lxg::MutableByteSpan(out.data(), 40 + 128 + 31));
  REQUIRE_FALSE(n.is_ok());
  CHECK(n.status().code() == lxg::StatusCode::kResourceExhausted);
  // check_alert on its own: node id 0 is never valid.
  CHECK_FALSE(lxg::check_alert(Alert()).is_ok());
}

TEST_CASE("message: sender init, sequence, monotonic node time, heartbeat") {
  lxg::AlertSender s;
  Alert a;
  std::vector<std::uint8_t> out(lxg::kMaxMessageBytes);
  const lxg::MutableByteSpan buf(out.data(), out.size());
  CHECK(s.send(a, 0, buf).status().code() == lxg::StatusCode::kFailedPrecondition);
  CHECK_FALSE(s.init(span(make_key(1, 31)), 1, 0).is_ok());  // short key
  CHECK_FALSE(s.init(span(kKey), 0, 0).is_ok());             // node 0
  CHECK_FALSE(s.init(span(kKey), 1, 0, 0).is_ok());          // no heartbeat
  CHECK_FALSE(s.init(span(kKey), 1, 0, 1001).is_ok());       // heartbeat slower than 1 s
  REQUIRE(s.init(span(kKey), 9, 42, 250));
  CHECK(s.heartbeat_due(0));  // nothing sent yet
  REQUIRE(s.send(a, 1000000, buf).is_ok());
  CHECK(a.node_id == 9);
  CHECK(a.sequence == (std::uint64_t{42} << 32));
  CHECK(lxg::sequence_epoch(a.sequence) == 42);
  CHECK_FALSE(s.heartbeat_due(1000000 + 249999));
  CHECK(s.heartbeat_due(1000000 + 250000));
  REQUIRE(s.send(a, 1000000, buf).is_ok());  // same time is fine (two messages in one tick)
  CHECK(lxg::sequence_counter(a.sequence) == 1);
  auto back = s.send(a, 999999, buf);
  REQUIRE_FALSE(back.is_ok());
  CHECK(std::string(back.status().reason()) == "alert sender: node time went backwards");
  CHECK(s.next_sequence() == (std::uint64_t{42} << 32 | 2));
}

TEST_CASE("message: truncated at every length, oversized, trailing bytes") {
  Node node;
  auto r = receiver();
  const auto m = node.send(monitor_alert(3), 100);
  for (std::size_t n = 0; n < m.size(); ++n) {
    std::vector<std::uint8_t> cut(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(n));
    INFO("length " << n);
    // Shorter than the length field says; below 72 bytes there is not even a header and tag.
    REQUIRE(feed(r, cut, 200) == Reject::kTruncated);
  }
  auto longer = m;
  longer.push_back(0);
  CHECK(feed(r, longer, 200) == Reject::kOversized);
  std::vector<std::uint8_t> huge(lxg::kMaxMessageBytes + 1, 0);
  std::memcpy(huge.data(), m.data(), m.size());
  CHECK(feed(r, huge, 200) == Reject::kOversized);
  CHECK(r.counters().of(Reject::kTruncated) == m.size());
  CHECK(r.counters().of(Reject::kOversized) == 2);
  CHECK(feed(r, m, 200) == Reject::kNone);  // nothing above changed the receiver
}

TEST_CASE("message: bad magic, version, object count, node, MAC, field") {
  Node node;
  auto r = receiver();
  const auto good = node.send(monitor_alert(2), 100);

  auto m = good;
  m[0] = 'l';
  CHECK(feed(r, m, 150) == Reject::kBadMagic);
  m = good;
  m[4] = 1;
  remac(m);  // even authentic: version 1 (no link fields, a shorter header) is refused by name
  CHECK(feed(r, m, 150) == Reject::kBadVersion);
  m[4] = 3;
  remac(m);
  CHECK(feed(r, m, 150) == Reject::kBadVersion);
  m = good;
  m[7] = 3;  // count says 3 objects, length says 2
  CHECK(feed(r, m, 150) == Reject::kCountMismatch);
  // A count above the maximum with a length field that matches it: still refused.
  std::vector<std::uint8_t> big(lxg::kMaxMessageBytes, 0);
  std::memcpy(big.data(), good.data(), 48);
  big[7] = static_cast<std::uint8_t>(lxg::kMaxMessageObjects + 1);
  lxg::store_le16(big.data() + 8, static_cast<std::uint16_t>(big.size()));
  CHECK(feed(r, big, 150) == Reject::kCountMismatch);

  Node other(3, kNode + 1);  // right key, other node id
  CHECK(feed(r, other.send(monitor_alert(0), 100), 150) == Reject::kWrongNode);

  Node imposter(3, kNode, make_key(99));  // right node id, wrong key
  CHECK(feed(r, imposter.send(monitor_alert(0), 100), 150) == Reject::kBadMac);
  m = good;
  m.back() ^= 0x80;
  CHECK(feed(r, m, 150) == Reject::kBadMac);

  // Authentic messages that break the rules: reserved bits, unknown state, inconsistent fault.
  m = good;
  m[6] |= 0x10;  // bit 3 is the watchdog flag; 4..7 are reserved
  remac(m);
  CHECK(feed(r, m, 150) == Reject::kBadField);
  m = good;
  m[48 + 63] = 0x80;  // reserved object flag
  remac(m);
  CHECK(feed(r, m, 150) == Reject::kBadField);
  m = good;
  m[5] = 9;
  remac(m);
  CHECK(feed(r, m, 150) == Reject::kBadField);
  m = good;
  m[10] = 1;  // a fault code while monitoring
  remac(m);
  CHECK(feed(r, m, 150) == Reject::kBadField);
  m = good;
  m[40] = lxg::kLinkStateCount;  // an unknown link state
  remac(m);
  CHECK(feed(r, m, 150) == Reject::kBadField);
  m = good;
  m[41] = lxg::kLinkReasonCount;  // an unknown link reason
  remac(m);
  CHECK(feed(r, m, 150) == Reject::kBadField);

  const auto& c = r.counters();
  CHECK(c.of(Reject::kBadMagic) == 1);
  CHECK(c.of(Reject::kBadVersion) == 2);
  CHECK(c.of(Reject::kCountMismatch) == 2);
  CHECK(c.of(Reject::kWrongNode) == 1);
  CHECK(c.of(Reject::kBadMac) == 2);
  CHECK(c.of(Reject::kBadField) == 6);
  CHECK(c.rejected_total() == 14);
  CHECK(c.accepted == 0);
  CHECK(feed(r, good, 150) == Reject::kNone);
  CHECK(std::string(lxg::reject_name(Reject::kBadMac)) == "bad_mac");
  CHECK(std::string(lxg::reject_name(Reject::kOldSequence)) == "old_sequence");
}

TEST_CASE("message: replayed and old sequence numbers, gaps, node restarts") {
  Node node(5);
  auto r = receiver();
  std::vector<std::vector<std::uint8_t>> sent;
  for (int i = 0; i < 6; ++i) sent.push_back(node.send(monitor_alert(0), 1000 + 100 * i));
  CHECK(feed(r, sent[0], 1100) == Reject::kNone);
  CHECK(feed(r, sent[0], 1100) == Reject::kReplayed);
  CHECK(feed(r, sent[2], 1300) == Reject::kNone);  // sent[1] lost
  CHECK(feed(r, sent[1], 1300) == Reject::kOldSequence);  // arrives late: superseded
  CHECK(feed(r, sent[0], 1300) == Reject::kOldSequence);
  CHECK(feed(r, sent[2], 1300) == Reject::kReplayed);
  CHECK(feed(r, sent[5], 1600) == Reject::kNone);  // 3 and 4 lost
  CHECK(r.counters().sequence_gaps == 3);
  CHECK(r.last_sequence() == (std::uint64_t{5} << 32 | 5));

  // The node reboots into epoch 6: its clock and counter restart, the receiver follows.
  Node rebooted(6);
  const auto first = rebooted.send(monitor_alert(0), 10);
  CHECK(feed(r, first, 5000000) == Reject::kNone);
  CHECK(r.counters().node_restarts == 1);
  CHECK(r.counters().sequence_gaps == 3);  // a new epoch is no gap
  // ...and the old epoch is dead: everything it sent is now old.
  CHECK(feed(r, sent[4], 5000000) == Reject::kOldSequence);
  CHECK(r.counters().of(Reject::kReplayed) == 2);
  CHECK(r.counters().of(Reject::kOldSequence) == 3);
}

TEST_CASE("message: stale messages against the fastest delivery, with clock drift allowed") {
  Node node;
  auto r = receiver(0);
  // Receiver clock = node clock + 7 s + delay. Fastest delivery so far: 2 ms.
  const std::uint64_t off = 7000000;
  CHECK(feed(r, node.send(monitor_alert(0), 1000000), 1000000 + off + 5000) == Reject::kNone);
  CHECK(feed(r, node.send(monitor_alert(0), 1100000), 1100000 + off + 2000) == Reject::kNone);
  // 400 ms late: inside the 500 ms window.
  CHECK(feed(r, node.send(monitor_alert(0), 1200000), 1200000 + off + 402000) == Reject::kNone);
  // 600 ms late: held back, stale.
  CHECK(feed(r, node.send(monitor_alert(0), 1300000), 1300000 + off + 602000) == Reject::kStale);
  // The baseline did not move: a normal message is still accepted.
  CHECK(feed(r, node.send(monitor_alert(0), 1400000), 1400000 + off + 3000) == Reject::kNone);
  CHECK(r.counters().of(Reject::kStale) == 1);

  // A node clock 150 ppm slow for 2 hours: the offset grows by 1.08 s, all of it allowed.
  std::uint64_t node_us = 1400000, recv_us = 1400000 + off + 3000;
  for (int i = 0; i < 72; ++i) {
    node_us += 100000000;                       // 100 s of node time
    recv_us += 100000000 + 15000;               // 100.015 s of receiver time
    REQUIRE(feed(r, node.send(monitor_alert(0), node_us), recv_us) == Reject::kNone);
  }
  // But a message held back by one second on top of that is still stale.
  node_us += 100000;
  CHECK(feed(r, node.send(monitor_alert(0), node_us), recv_us + 100000 + 1000000) == Reject::kStale);
}

TEST_CASE("message: node times of 2^63 and more, and far-future jumps, under valid tags") {
  Node node;
  auto r = receiver(0);
  REQUIRE(feed(r, node.send(monitor_alert(0), 1000000), 8000000) == Reject::kNone);
  // A valid tag over a node time of 2^63, 2^63 + 1 and 2^64 - 1: the signed subtraction in the
  // freshness check used to overflow here. Now they are named, and nothing moved.
  for (std::uint64_t t : {std::uint64_t{1} << 63, (std::uint64_t{1} << 63) + 1, ~std::uint64_t{0}}) {
    auto m = node.send(monitor_alert(0), 1100000);
    for (int i = 0; i < 8; ++i) m[24 + i] = static_cast<std::uint8_t>(t >> (8 * i));
    remac(m);
    CHECK(feed(r, m, 8100000) == Reject::kBadField);
  }
  // The encoder refuses them too.
  lxg::Alert a = monitor_alert(0);
  std::vector<std::uint8_t> out(lxg::kMaxMessageBytes);
  CHECK_FALSE(node.sender.send(a, std::uint64_t{1} << 63, lxg::MutableByteSpan(out.data(), out.size())).is_ok());
  // 2^62 (valid, but hours ahead of the receiver's clock) would make every later message look
  // stale: it is a clock jump, and the stream goes on.
  auto far = node.send(monitor_alert(0), 1200000);
  for (int i = 0; i < 8; ++i) far[24 + i] = static_cast<std::uint8_t>((std::uint64_t{1} << 62) >> (8 * i));
  remac(far);
  CHECK(feed(r, far, 8200000) == Reject::kClockJump);
  CHECK(feed(r, node.send(monitor_alert(0), 1300000), 8300000) == Reject::kNone);
  // A new epoch (a reboot) may start anywhere below 2^63, even right at the edge.
  Node rebooted(4);
  CHECK(feed(r, rebooted.send(monitor_alert(0), (std::uint64_t{1} << 63) - 1), 8400000) == Reject::kNone);
  CHECK(feed(r, rebooted.send(monitor_alert(0), (std::uint64_t{1} << 63) - 1), 8500000) == Reject::kNone);
  CHECK(r.counters().of(Reject::kClockJump) == 1);
}

TEST_CASE("message: wrong node, and locking onto the first authentic node") {
  auto r = receiver(0, 0);  // no expected node
  Node a(1, 11), b(1, 12);
  CHECK(r.node_id() == 0);
  CHECK(feed(r, b.send(monitor_alert(0), 10), 10) == Reject::kNone);
  CHECK(r.node_id() == 12);
  CHECK(feed(r, a.send(monitor_alert(0), 20), 20) == Reject::kWrongNode);
  // A forged message claiming a new node does not lock anything: it fails its MAC.
  auto r2 = receiver(0, 0);
  Node forger(1, 13, make_key(77));
  CHECK(feed(r2, forger.send(monitor_alert(0), 10), 10) == Reject::kBadMac);
  CHECK(r2.node_id() == 0);
}

TEST_CASE("message: every single-bit flip anywhere in a full message is rejected") {
  Node node;
  const auto good = node.send(monitor_alert(lxg::kMaxMessageObjects), 100);
  auto r = receiver();
  auto m = good;
  std::size_t by_mac = 0;
  for (std::size_t byte = 0; byte < m.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      m[byte] = static_cast<std::uint8_t>(m[byte] ^ (1u << bit));
      const Reject why = feed(r, m, 200);
      m[byte] = good[byte];
      INFO("byte " << byte << " bit " << bit);
      REQUIRE(why != Reject::kNone);
      // The framing checks come first; everything else must fail authentication.
      if (byte < 4) REQUIRE(why == Reject::kBadMagic);
      else if (byte == 4) REQUIRE(why == Reject::kBadVersion);
      else if (byte == 7) REQUIRE(why == Reject::kCountMismatch);
      else if (byte == 8 || byte == 9)
        REQUIRE((why == Reject::kTruncated || why == Reject::kOversized ||
                 why == Reject::kCountMismatch));
      else if (byte >= 12 && byte < 16) REQUIRE(why == Reject::kWrongNode);
      else {
        REQUIRE(why == Reject::kBadMac);
        ++by_mac;
      }
    }
  }
  CHECK(by_mac == 8 * (good.size() - 12));  // all but magic, version, count, length, node
  CHECK(r.counters().accepted == 0);
  CHECK(feed(r, good, 200) == Reject::kNone);
}

TEST_CASE("message: random datagrams are never accepted and never read out of bounds") {
  auto r = receiver();
  std::uint32_t x = 2024;
  auto next = [&] { return x = x * 1664525u + 1013904223u; };
  Node node;
  const auto good = node.send(monitor_alert(4), 100);
  for (int i = 0; i < 3000; ++i) {
    // Half pure noise, half a real header with noise after it (reaches the MAC check).
    std::vector<std::uint8_t> d(i % 2 ? good.size() : next() % (lxg::kMaxMessageBytes + 64));
    for (auto& b : d) b = static_cast<std::uint8_t>(next() >> 24);
    if (i % 2) std::memcpy(d.data(), good.data(), 16);
    REQUIRE(feed(r, d, 200) != Reject::kNone);
  }
  CHECK(r.counters().rejected_total() == 3000);
}

TEST_CASE("message: silence is reported once per spell and ends with a valid message") {
  Node node;
  auto r = receiver(1000000);  // silence window 1 s
  CHECK_FALSE(r.check_silence(1500000));
  CHECK(r.check_silence(2000001));  // never heard anything: silence is an alarm
  CHECK(r.check_silence(2500000));
  CHECK(r.counters().silences == 1);
  REQUIRE(feed(r, node.send(monitor_alert(0), 10), 2600000) == Reject::kNone);
  CHECK_FALSE(r.check_silence(2600000));
  CHECK_FALSE(r.check_silence(3600000));
  // Rejected datagrams do not end silence: a flood of forgeries is still silence.
  Node imposter(3, kNode, make_key(50));
  CHECK(feed(r, imposter.send(monitor_alert(0), 20), 3700000) == Reject::kBadMac);
  CHECK(r.check_silence(3700000));
  CHECK(r.silent_for_us(3700000) == 1100000);
  CHECK(r.counters().silences == 2);
  // An uninitialised receiver is always silent and accepts nothing.
  lxg::Receiver none;
  Alert out;
  CHECK(none.check_silence(0));
  const auto m = node.send(monitor_alert(0), 30);
  CHECK(none.accept(lxg::ByteSpan(m.data(), m.size()), 0, &out) == Reject::kNotReady);
  lxg::ReceiverSettings s;
  CHECK_FALSE(none.init(s, span(make_key(1, 16)), 0).is_ok());
  s.silence_us = 0;
  CHECK_FALSE(none.init(s, span(kKey), 0).is_ok());
}
