// lxguard listen over real loopback datagrams: valid alerts printed, every bad case rejected,
// counted and named, silence reported as an alarm. Every wait is bounded by --timeout-ms.
#include <catch2/catch.hpp>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "lxguard/link/crypto.h"
#include "lxguard/link/message.h"
#include "tests/host/cli_helpers.h"
#include "tools/lib/udp_recv.h"
#include "tools/lib/udp_send.h"

using nlohmann::json;

namespace {

std::vector<std::uint8_t> key_bytes(std::uint8_t seed) {
  std::vector<std::uint8_t> k(32);
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed * 31 + i * 7);
  return k;
}
const std::vector<std::uint8_t> kKey = key_bytes(5);
constexpr std::uint64_t kEpoch = std::uint64_t{9} << 32;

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

// A message with any sequence and node time (the node's sender would refuse to go backwards;
// an attacker or a broken network is not so polite).
std::vector<std::uint8_t> message(std::uint64_t seq, std::uint64_t node_time_us, std::uint32_t node = 7,
                                  const std::vector<std::uint8_t>& key = kKey, std::size_t objects = 0) {
  lxg::Alert a;
  a.node_id = node;
  a.sequence = seq;
  a.node_time_us = node_time_us;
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
  lxg::HmacSha256 mac(lxg::ByteSpan(key.data(), key.size()));
  std::vector<std::uint8_t> out(lxg::kMaxMessageBytes);
  auto n = lxg::encode_alert(a, mac, lxg::MutableByteSpan(out.data(), out.size()));
  REQUIRE(n.is_ok());
  out.resize(*n);
  return out;
}

json next_json(lxg::test::Child& child) {
  std::string line;
  REQUIRE(child.line(&line));
  INFO("line: " << line);
  json j;
  REQUIRE_NOTHROW(j = json::parse(line));
  return j;
}

// A listener on a free loopback port (learnt from its "listening" line) and a sender aimed at it.
struct Session {
  KeyFile key;
  lxg::test::Child child;
  lxg::tools::UdpSender udp;

  explicit Session(const std::string& options)
      : child(lxg::test::kLxguard + " listen --udp 0 --key " + key.path + " " + options) {
    const json hello = next();
    REQUIRE(hello["event"] == "listening");
    REQUIRE(hello["address"] == "127.0.0.1");
    const int port = hello["port"].get<int>();
    REQUIRE(port > 0);
    std::string error;
    REQUIRE(udp.open_host_port("127.0.0.1:" + std::to_string(port), &error));
  }
  void send(const std::vector<std::uint8_t>& d) {
    std::string error;
    REQUIRE(udp.send(d.data(), d.size(), &error));
  }
  json next() { return next_json(child); }
};

}  // namespace

TEST_CASE("listen: valid alerts printed, every bad datagram rejected by name and counted") {
  // A wide freshness window: only the message held back by 15 s may be stale, however slow
  // this machine is today.
  Session s("--node 7 --count 11 --timeout-ms 20000 --silence-ms 60000 --freshness-ms 5000");
  auto send = [&](const std::vector<std::uint8_t>& d) { s.send(d); };

  const auto first = message(kEpoch | 1, 20000000, 7, kKey, 2);
  send(first);                                           // accepted
  send(first);                                           // replayed
  auto forged = message(kEpoch | 2, 20000100);
  forged.back() ^= 1;
  send(forged);                                          // bad MAC
  send(message(kEpoch | 3, 20000200, 8));                // another node
  auto cut = message(kEpoch | 3, 20000200);
  cut.resize(50);
  send(cut);                                             // truncated
  send(std::vector<std::uint8_t>(2000, 0x4c));           // oversized
  send(message(kEpoch | 4, 5000000));                    // made 15 s "earlier": held back, stale
  send(message(kEpoch | 5, 20100000));                   // accepted (2, 3, 4 never were)
  send(message(kEpoch | 3, 20200000));                   // old sequence
  auto magic = message(kEpoch | 6, 20300000);
  magic[1] = 'Y';
  send(magic);                                           // bad magic
  auto count = message(kEpoch | 6, 20300000);
  count[7] = 1;
  send(count);                                           // count inconsistent with length

  const json a1 = s.next();
  CHECK(a1["event"] == "alert");
  CHECK(a1["node"] == 7);
  CHECK(a1["epoch"] == 9);
  CHECK(a1["counter"] == 1);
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

  const char* expected[] = {"replayed", "bad_mac", "wrong_node", "truncated", "oversized", "stale"};
  for (const char* reason : expected) {
    const json r = s.next();
    CHECK(r["event"] == "reject");
    CHECK(r["reason"] == reason);
    CHECK(r["detail"].get<std::string>().size() > 5);
    CHECK(r["from"].get<std::string>().rfind("127.0.0.1:", 0) == 0);
  }
  const json a2 = s.next();
  CHECK(a2["event"] == "alert");
  CHECK(a2["counter"] == 5);
  CHECK(a2["objects"].empty());
  for (const char* reason : {"old_sequence", "bad_magic", "count_mismatch"}) {
    const json r = s.next();
    CHECK(r["event"] == "reject");
    CHECK(r["reason"] == reason);
  }

  const json c = s.next();
  REQUIRE(c["event"] == "counters");
  CHECK(c["datagrams"] == 11);
  CHECK(c["accepted"] == 2);
  CHECK(c["rejected_total"] == 9);
  for (const char* reason : {"replayed", "bad_mac", "wrong_node", "truncated", "oversized", "stale",
                             "old_sequence", "bad_magic", "count_mismatch"})
    CHECK(c["rejected"][reason] == 1);
  CHECK(c["rejected"]["bad_version"] == 0);
  CHECK(c["sequence_gaps"] == 3);
  CHECK(c["silences"] == 0);
  std::string rest;
  CHECK_FALSE(s.child.line(&rest));
  CHECK(s.child.finish() == 0);
}

TEST_CASE("listen: silence is an alarm, and a valid message ends it") {
  Session s("--count 2 --timeout-ms 10000 --silence-ms 150 --freshness-ms 60000");
  s.send(message(kEpoch | 1, 1000000));

  // The first alert, then (after 150 ms of nothing) a silence line. A silence before the first
  // alert is possible on a loaded machine and allowed.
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
  s.send(message(kEpoch | 2, 1300000));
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

TEST_CASE("listen: without --node it locks onto the first node that authenticates") {
  Session s("--count 3 --timeout-ms 10000");
  s.send(message(kEpoch | 1, 1000, 4, key_bytes(6)));  // wrong key: locks nothing
  s.send(message(kEpoch | 1, 1000, 3));
  s.send(message(kEpoch | 2, 2000, 4));
  CHECK(s.next()["reason"] == "bad_mac");
  CHECK(s.next()["node"] == 3);
  CHECK(s.next()["reason"] == "wrong_node");
  CHECK(s.next()["event"] == "counters");
  CHECK(s.child.finish() == 0);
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
  r = run(lx + " listen --udp 70000 --key " + key.path);
  CHECK(r.status == 2);
  CHECK(r.out == "lxguard listen: --udp: expected an integer in 0..65535, got '70000'\n");
  r = run(lx + " listen --udp 0 --key /nonexistent/k");
  CHECK(r.out == "lxguard listen: key file /nonexistent/k: cannot read: No such file or directory\n");
  r = run(lx + " listen --udp 0 --bind 1.2.3 --key " + key.path);
  CHECK(r.out == "lxguard listen: --bind: expected an IPv4 address, got '1.2.3'\n");
  r = run(lx + " listen --udp 0 --timeout-ms 0 --key " + key.path);
  CHECK(r.status == 2);
  // A port somebody else holds.
  lxg::tools::UdpReceiver holder;
  std::string error;
  REQUIRE(holder.bind({lxg::ipv4(127, 0, 0, 1), 0}, &error));
  r = run(lx + " listen --udp " + std::to_string(holder.port()) + " --key " + key.path);
  CHECK(r.status == 2);
  CHECK(r.out.find("cannot bind udp 127.0.0.1:" + std::to_string(holder.port())) != std::string::npos);
  r = run(lx + " listen --help");
  CHECK(r.status == 0);
  CHECK(r.out.find("--silence-ms") != std::string::npos);
}
