// lxguard listen over real loopback datagrams: it opens a secure session to a node played by
// the test (a real SessionNode, plus a forger that knows the key and so can tag any alert of the
// session); valid alerts printed, every bad case rejected, counted and named, silence reported
// as an alarm, recordings replayed to a fresh listener never accepted. Every wait is bounded
// by --timeout-ms and the helpers' own deadlines.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lxguard/base/fixed.h"
#include "lxguard/link/crypto.h"
#include "lxguard/link/message.h"
#include "lxguard/link/session.h"
#include "lxguard/site/config.h"
#include "tests/host/cli_helpers.h"
#include "tools/lib/udp_recv.h"
#include "tools/lib/udp_send.h"

using nlohmann::json;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::vector<std::uint8_t> key_bytes(std::uint8_t seed) {
  std::vector<std::uint8_t> k(32);
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed * 31 + i * 7);
  return k;
}
const std::vector<std::uint8_t> kKey = key_bytes(5);
constexpr std::uint32_t kEpoch = 9;
constexpr std::uint32_t kNode = 7;

// The key file as hex, the form an engineer would paste.
struct KeyFile {
  lxg::test::TempDir dir;
  std::string path;
  KeyFile() {
    std::string hex;
    for (std::uint8_t b : kKey) {
      hex += "0123456789abcdef"[b >> 4];
      hex += "0123456789abcdef"[b & 15];
    }
    path = dir.write("node.key", hex + "\n");
  }
};

std::uint64_t steady_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::steady_clock::now().time_since_epoch()).count());
}
std::uint64_t le64(const std::uint8_t* p) { return lxg::load_le32(p) | std::uint64_t{lxg::load_le32(p + 4)} << 32; }

json next_json(lxg::test::Child& child) {
  std::string line;
  REQUIRE(child.line(&line));
  INFO("line: " << line);
  json j;
  REQUIRE_NOTHROW(j = json::parse(line));
  return j;
}

// The node's end: a socket the listener challenges (--peer), a real SessionNode answering, and
// what the test needs to forge alerts of the session it opened.
struct NodeEnd {
  lxg::tools::UdpReceiver sock;
  lxg::SessionNode node;
  lxg::tools::Ipv4Endpoint train{};
  lxg::HmacSha256 mac;
  std::uint64_t session = 0, tn0 = 0, seq0 = 0, answered_us = 0;
  std::uint64_t node_t0_us = steady_us() - 5000000;  // the node has been up for 5 s

  explicit NodeEnd(std::uint32_t epoch = kEpoch) {
    std::string error;
    REQUIRE(sock.bind({lxg::ipv4(127, 0, 0, 1), 0}, &error));
    REQUIRE(node.init(kNode, epoch, 1, lxg::ByteSpan(kKey.data(), kKey.size())));
  }
  std::uint64_t node_now() const { return steady_us() - node_t0_us; }
  std::string peer() const { return "127.0.0.1:" + std::to_string(sock.port()); }

  // Waits (bounded) for one datagram from the train; empty on timeout.
  Bytes receive(int timeout_ms) {
    Bytes d;
    lxg::tools::Ipv4Endpoint from;
    std::string error;
    if (sock.receive(&d, timeout_ms, &from, &error) != lxg::tools::UdpReceiver::Wait::kDatagram) return {};
    train = from;
    return d;
  }
  void send(const Bytes& d) {
    std::string error;
    REQUIRE(sock.send_to(train, d.data(), d.size(), &error));
  }
  // Answers challenges until a confirm switches the node into the session (up to 5 s).
  void open(bool ignore_first_challenge = false) {
    const std::uint64_t until = steady_us() + 5000000;
    bool ignored = !ignore_first_challenge;
    while (!node.in_session()) {
      REQUIRE(steady_us() < until);
      const Bytes d = receive(100);
      if (d.size() == lxg::kChallengeBytes && !ignored) {
        ignored = true;  // lost
        continue;
      }
      if (d.empty()) continue;
      Bytes reply(lxg::kMaxSessionFrameBytes);
      auto n = node.on_datagram(lxg::ByteSpan(d.data(), d.size()), node_now(), lxg::MutableByteSpan(reply.data(), reply.size()));
      if (!n.is_ok() || *n == 0) continue;
      reply.resize(*n);
      send(reply);
      const lxg::SessionSecrets s = lxg::derive_session(lxg::ByteSpan(kKey.data(), kKey.size()), kNode, 1,
                                                        reply.data() + 20, reply.data() + 36);
      mac.set_key(lxg::ByteSpan(s.key, sizeof s.key));
      session = s.id;
      tn0 = le64(reply.data() + 52);
      seq0 = le64(reply.data() + 60);
    }
  }
  // The node's own next alert (a clear, or with objects).
  Bytes real_alert(std::size_t objects = 0) {
    lxg::Alert a = alert(objects);
    Bytes out(lxg::kMaxSessionFrameBytes);
    auto n = node.send(a, node_now(), lxg::MutableByteSpan(out.data(), out.size()));
    REQUIRE(n.is_ok());
    out.resize(*n);
    return out;
  }
  static lxg::Alert alert(std::size_t objects) {
    lxg::Alert a;
    a.state = lxg::NodeState::kMonitor;
    a.alarm = objects > 0;
    a.lidar_time_valid = true;
    a.lidar_t_us = 1234567;
    a.frame = 42;
    for (std::size_t i = 0; i < objects; ++i) {
      lxg::AlertObject o;
      o.id = static_cast<std::uint32_t>(i + 1);
      o.points = 300;
      o.bbox_mm = {-1000, 5000, -1500, 800, 9500, 200};
      o.centroid_mm = {-100, 7000, -600};
      o.velocity_mm_s = {1400, -20, 0};
      o.dwell_ms = 2500;
      o.in_cr = true;
      REQUIRE(a.objects.push_back(o));
    }
    return a;
  }
  // Any alert of the session, tagged under its key: counter `k` above the answer's sequence,
  // node time `node_us` (default: now), from `node_id`.
  Bytes forged(std::uint64_t k, std::size_t objects = 0, std::uint64_t node_us = 0, std::uint32_t node_id = kNode) {
    Bytes out(lxg::kMaxSessionFrameBytes);
    const std::uint8_t head[12] = {'L', 'X', 'G', 'S', 1, 4, 1, 0};
    std::memcpy(out.data(), head, 12);
    lxg::store_le32(out.data() + 8, node_id);
    for (int i = 0; i < 8; ++i) out[12 + i] = static_cast<std::uint8_t>(session >> (8 * i));
    lxg::Alert a = alert(objects);
    a.node_id = node_id;
    a.sequence = seq0 + k;
    a.node_time_us = node_us ? node_us : node_now();
    auto n = lxg::encode_alert_framed(a, mac, lxg::MutableByteSpan(out.data(), out.size()), 20);
    REQUIRE(n.is_ok());
    out.resize(*n);
    return out;
  }
};

// A listener challenging `node`, started after it: "listening", then (skipping challenges)
// "session" once node.open() ran.
struct Listen {
  KeyFile key;
  lxg::test::Child child;
  Listen(const NodeEnd& node, const std::string& options)
      : child(lxg::test::kLxguard + " listen --udp 0 --key " + key.path + " --peer " + node.peer() + " " + options) {
    const json hello = next_any();
    REQUIRE(hello["event"] == "listening");
    REQUIRE(hello["address"] == "127.0.0.1");
    REQUIRE(hello["port"].get<int>() > 0);
  }
  json next_any() { return next_json(child); }
  // The next line that is not a challenge (those come whenever the listener retries or renews).
  json next() {
    for (;;) {
      json j = next_json(child);
      if (j["event"] != "challenge") return j;
    }
  }
};

}  // namespace

TEST_CASE("listen: valid alerts printed, every bad datagram rejected by name and counted") {
  NodeEnd node;
  // --count: the answer and 17 test datagrams. The freshness window is 1.5 s: the message held
  // back by 2.5 s is stale; the others arrive within ms, or well inside on a loaded machine.
  Listen s(node, "--node 7 --count 18 --timeout-ms 30000 --silence-ms 60000 --freshness-ms 1500 --retry-ms 1000");
  node.open();
  CHECK(s.next()["event"] == "session");

  node.send(node.real_alert());                          // the node's own first alert: accepted
  const Bytes held = node.forged(2);                     // sent now, delivered 2.5 s later
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  node.send(held);                                       // stale
  const Bytes first = node.forged(3, 2);
  node.send(first);                                      // accepted
  node.send(first);                                      // replayed
  Bytes bad_tag = node.forged(4);
  bad_tag.back() ^= 1;
  node.send(bad_tag);                                    // bad MAC
  node.send(node.forged(4, 0, 0, 8));                    // another node
  Bytes cut = node.forged(4);
  cut.resize(50);
  node.send(cut);                                        // truncated
  node.send(Bytes(2000, 0x4c));                          // oversized
  Bytes other_session = node.forged(4);
  other_session[15] ^= 0x10;
  node.send(other_session);                              // another session's
  Bytes other_key = node.forged(4);
  other_key[6] = 5;
  node.send(other_key);                                  // an unknown key id
  node.send(node.forged(4, 0, node.node_now() + 10000000));  // 10 s ahead of the train's clock
  node.send(node.forged(1000));                          // a sequence step of 997 in no time
  node.send(node.forged(7));                             // accepted (4, 5, 6 never were)
  node.send(node.forged(5));                             // old sequence
  Bytes magic = node.forged(8);
  magic[21] = 'Y';
  node.send(magic);                                      // bad magic (the alert's)
  Bytes count = node.forged(8);
  count[27] = 1;
  node.send(count);                                      // count inconsistent with length
  Bytes version = node.forged(8);
  version[4] = 2;
  node.send(version);                                    // bad version (the session header's)

  const json a0 = s.next();
  CHECK(a0["event"] == "alert");
  CHECK(a0["counter"] == 1);
  CHECK(s.next()["reason"] == "stale");
  const json a1 = s.next();
  CHECK(a1["event"] == "alert");
  CHECK(a1["node"] == 7);
  CHECK(a1["epoch"] == kEpoch);
  CHECK(a1["counter"] == 3);
  CHECK(a1["state"] == "monitor");
  CHECK(a1["alarm"] == true);
  CHECK(a1["fault"] == "none");
  CHECK(a1["t_us"] == 1234567);
  CHECK(a1["frame"] == 42);
  REQUIRE(a1["objects"].size() == 2);
  CHECK(a1["objects"][1]["id"] == 2);
  CHECK(a1["objects"][1]["bbox_mm"] == json::array({-1000, 5000, -1500, 800, 9500, 200}));
  CHECK(a1["objects"][1]["size_mm"] == json::array({1800, 4500, 1700}));
  CHECK(a1["objects"][1]["velocity_mm_s"] == json::array({1400, -20, 0}));
  CHECK(a1["objects"][1]["in_cr"] == true);

  const char* expected[] = {"replayed", "bad_mac", "wrong_node", "truncated", "oversized",
                            "wrong_session", "unknown_key", "clock_jump", "sequence_jump"};
  for (const char* reason : expected) {
    const json r = s.next();
    CHECK(r["event"] == "reject");
    CHECK(r["reason"] == reason);
    CHECK(r["detail"].get<std::string>().size() > 5);
    CHECK(r["from"].get<std::string>().rfind("127.0.0.1:", 0) == 0);
  }
  const json a2 = s.next();
  CHECK(a2["event"] == "alert");
  CHECK(a2["counter"] == 7);
  CHECK(a2["objects"].empty());
  for (const char* reason : {"old_sequence", "bad_magic", "count_mismatch", "bad_version"}) {
    const json r = s.next();
    CHECK(r["event"] == "reject");
    CHECK(r["reason"] == reason);
  }

  const json c = s.next();
  REQUIRE(c["event"] == "counters");
  CHECK(c["datagrams"] == 18);
  CHECK(c["accepted"] == 3);
  CHECK(c["rejected_total"] == 14);
  for (const char* reason : {"stale", "replayed", "bad_mac", "wrong_node", "truncated", "oversized", "wrong_session",
                             "unknown_key", "clock_jump", "sequence_jump", "old_sequence", "bad_magic",
                             "count_mismatch", "bad_version"})
    CHECK(c["rejected"][reason] == 1);
  CHECK(c["sequence_gaps"] == 4);
  CHECK(c["sessions"] == 1);
  CHECK(c["silences"] == 0);
  CHECK(s.child.finish() == 0);
}

TEST_CASE("listen: silence is an alarm, and a valid message ends it") {
  NodeEnd node;
  Listen s(node, "--node 7 --count 3 --timeout-ms 10000 --silence-ms 150 --freshness-ms 60000");
  node.open();
  node.send(node.real_alert());
  // The session, the first alert, then (after 150 ms of nothing) a silence line. A silence
  // before the first alert is possible on a loaded machine and allowed.
  bool alert = false, silence_after_alert = false;
  while (!silence_after_alert) {
    const json j = s.next();
    REQUIRE(j["event"] != "counters");  // the listener must not end before reporting silence
    if (j["event"] == "alert") alert = true;
    if (j["event"] == "silence") {
      CHECK(j["alarm"] == true);
      CHECK(j["silent_ms"].get<int>() >= 150);
      silence_after_alert = alert;
    }
  }
  node.send(node.real_alert());
  CHECK(s.next()["event"] == "resumed");
  const json a2 = s.next();
  CHECK(a2["event"] == "alert");
  CHECK(a2["counter"] == 2);
  const json c = s.next();
  REQUIRE(c["event"] == "counters");
  CHECK(c["accepted"] == 2);
  CHECK(c["silences"].get<int>() >= 1);
  CHECK(s.child.finish() == 0);
}

TEST_CASE("listen: a lost challenge is retried, silence is reported meanwhile") {
  NodeEnd node;
  Listen s(node, "--node 7 --count 2 --timeout-ms 10000 --silence-ms 100 --retry-ms 300 --freshness-ms 2000");
  node.open(true);  // the first challenge is lost
  node.send(node.real_alert());
  int challenges = 0;
  bool silence = false, session = false;
  for (;;) {
    const json j = s.next_any();
    REQUIRE(j["event"] != "counters");
    if (j["event"] == "challenge") ++challenges;
    if (j["event"] == "silence") silence = !session || silence;  // before the session opened
    if (j["event"] == "session") session = true;
    if (j["event"] == "resumed" || j["event"] == "alert") break;
  }
  CHECK(challenges >= 2);
  CHECK(silence);
  CHECK(session);
}

TEST_CASE("listen: a node without a session is not an all clear") {
  NodeEnd node;
  Listen s(node, "--node 7 --count 3 --timeout-ms 10000 --silence-ms 200");
  // The node never answers; its no-session heartbeats reach the train all the same.
  node.receive(2000);  // the first challenge tells us the train's address
  for (int i = 0; i < 3; ++i) {
    node.send(node.real_alert());  // without a session: a no-session heartbeat
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  int no_session = 0;
  bool silence = false;
  for (;;) {
    const json j = s.next();
    if (j["event"] == "counters") {
      CHECK(j["accepted"] == 0);
      CHECK(j["no_session_beats"] == 3);
      break;
    }
    CHECK(j["event"] != "alert");
    if (j["event"] == "reject") no_session += j["reason"] == "no_session";
    if (j["event"] == "silence") silence = true;
  }
  CHECK(no_session == 3);
  CHECK(silence);
}

namespace {

// Plays `frames` at 100 ms intervals to a fresh listener while `node` (if any) answers it;
// returns how many of the replayed frames it accepted (0 in every case), and how many of the
// live node's alerts sent in between.
struct Replay {
  int replayed_accepted = 0;
  int live_accepted = 0;
  bool silence = false;
};
Replay replay(NodeEnd& jammed_or_live, const std::vector<Bytes>& frames, bool live) {
  Replay r;
  Listen s(jammed_or_live, "--node 7 --timeout-ms " + std::to_string(live ? 4000 : 2500) + " --silence-ms 500");
  if (live) {
    jammed_or_live.open();
  } else {
    REQUIRE_FALSE(jammed_or_live.receive(2000).empty());  // the train's address; never answered
  }
  const std::uint64_t t0 = steady_us();
  for (const Bytes& f : frames) {
    jammed_or_live.send(f);
    if (live) jammed_or_live.send(jammed_or_live.real_alert());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  (void)t0;
  for (;;) {
    const json j = s.next();
    if (j["event"] == "counters") break;
    if (j["event"] == "silence") r.silence = true;
    if (j["event"] == "alert") {
      // The live node's alerts carry its current epoch; the recording's come from epoch kEpoch.
      if (live && j["epoch"] != kEpoch) ++r.live_accepted;
      else ++r.replayed_accepted;
    }
  }
  return r;
}

}  // namespace

TEST_CASE("listen: a recording replayed to a fresh listener, a restarted one, after a node reboot: never accepted") {
  // The recording: 13 alerts of a session that a first listener opened and accepted.
  std::vector<Bytes> recording;
  {
    NodeEnd node;
    Listen s(node, "--node 7 --count 14 --timeout-ms 10000");
    node.open();
    for (int i = 0; i < 13; ++i) {
      recording.push_back(node.real_alert());
      node.send(recording.back());
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    int accepted = 0;
    for (;;) {
      const json j = s.next();
      if (j["event"] == "counters") break;
      accepted += j["event"] == "alert";
    }
    REQUIRE(accepted == 13);  // it was a good recording
  }
  SECTION("a fresh listener (or the same one restarted: a new process), the node jammed") {
    NodeEnd attacker;  // answers nothing, replays the recording from the node's port
    const Replay r = replay(attacker, recording, false);
    CHECK(r.replayed_accepted == 0);
    CHECK(r.silence);  // and the train reports the silence: an alarm
  }
  SECTION("after a node reboot: the rebooted node's new session, the recording interleaved") {
    NodeEnd rebooted(kEpoch + 1);
    const Replay r = replay(rebooted, recording, true);
    CHECK(r.replayed_accepted == 0);
    CHECK(r.live_accepted == 13);
  }
}

TEST_CASE("listen: bad usage fails with a one-line reason") {
  using lxg::test::run;
  const std::string& lx = lxg::test::kLxguard;
  KeyFile key;
  auto r = run(lx + " listen --udp 0");
  CHECK(r.status == 2);
  CHECK(r.out == "lxguard listen: --key K is required\n");
  r = run(lx + " listen --key " + key.path);
  CHECK(r.out == "lxguard listen: --udp PORT is required\n");
  r = run(lx + " listen --udp 0 --key " + key.path + " --node 7");
  CHECK(r.out == "lxguard listen: --peer HOST:PORT is required (the node's session address)\n");
  r = run(lx + " listen --udp 0 --key " + key.path + " --peer 127.0.0.1:9");
  CHECK(r.out == "lxguard listen: --node N is required (the session names the node)\n");
  const std::string ok = " --peer 127.0.0.1:9 --node 7";
  r = run(lx + " listen --udp 0 --key " + key.path + " --peer 127.0.0.1 --node 7");
  CHECK(r.status == 2);
  CHECK(r.out.rfind("lxguard listen: --peer: ", 0) == 0);
  r = run(lx + " listen --udp 0 --key " + key.path + ok + " --retry-ms 500 --freshness-ms 500");
  CHECK(r.out == "lxguard listen: session train: retry (the longest round trip) must be below the freshness window\n");
  r = run(lx + " listen --udp 0 --key " + key.path + ok + " --next-key " + key.path + " --next-key-id 1");
  CHECK(r.out == "lxguard listen: --next-key-id must differ from --key-id\n");
  r = run(lx + " listen --udp 70000 --key " + key.path + ok);
  CHECK(r.status == 2);
  CHECK(r.out == "lxguard listen: --udp: expected an integer in 0..65535, got '70000'\n");
  r = run(lx + " listen --udp 0 --key /nonexistent/k" + ok);
  CHECK(r.out == "lxguard listen: key file /nonexistent/k: cannot read: No such file or directory\n");
  r = run(lx + " listen --udp 0 --bind 1.2.3 --key " + key.path + ok);
  CHECK(r.out == "lxguard listen: --bind: expected an IPv4 address, got '1.2.3'\n");
  r = run(lx + " listen --udp 0 --timeout-ms 0 --key " + key.path + ok);
  CHECK(r.status == 2);
  // A port somebody else holds.
  lxg::tools::UdpReceiver holder;
  std::string error;
  REQUIRE(holder.bind({lxg::ipv4(127, 0, 0, 1), 0}, &error));
  r = run(lx + " listen --udp " + std::to_string(holder.port()) + " --key " + key.path + ok);
  CHECK(r.status == 2);
  CHECK(r.out.find("cannot bind udp 127.0.0.1:" + std::to_string(holder.port())) != std::string::npos);
  r = run(lx + " listen --help");
  CHECK(r.status == 0);
  CHECK(r.out.find("--silence-ms") != std::string::npos);
}
