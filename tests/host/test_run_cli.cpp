// lxguard run over the real captures: frame reports, states, faults, errors, and the alerts it
// sends, verified end to end by `lxguard listen`.
#include <catch2/catch.hpp>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host/cli_helpers.h"
#include "lxguard/site/config.h"
#include "tools/lib/udp_recv.h"

using lxg::test::kLxguard;
using lxg::test::run;
using nlohmann::json;

namespace {
const std::string kData = "../shared/data/";
const std::string kVeloview = kData + "vlp16/veloview/vlp-16-test-90deg-1-50-frames.pcap";

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = std::string(LXG_BUILD_DIR) + "/test-run-" + name;
  std::ofstream(path) << text;
  return path;
}

std::vector<json> lines(const std::string& out) {
  std::vector<json> v;
  std::istringstream in(out);
  std::string l;
  while (std::getline(in, l))
    if (!l.empty() && l[0] == '{') v.push_back(json::parse(l));
  return v;
}
}  // namespace

TEST_CASE("run: veloview capture, golden background from frame 1: states, numbering, contract fields") {
  const auto cfg = write_file("any.json", R"({"lidar":{"source_ip":"0.0.0.0"},"background":{"frame":1,"mode":"golden"}})");
  auto r = run(kLxguard + " run --pcap " + kVeloview + " --config " + cfg);
  REQUIRE(r.status == 0);
  auto frames = lines(r.out);
  // ~50 rotations at 1200 rpm; the FoV frame [270, 90) deg closes once per rotation, plus the
  // partial one the capture starts or ends in.
  REQUIRE(frames.size() >= 50);
  REQUIRE(frames.size() <= 52);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const json& f = frames[i];
    CHECK(f["frame"] == i);
    for (const char* k : {"t_us", "state", "alarm", "objects", "coverage_pct", "cr_points"})
      CHECK(f.contains(k));
    for (const json& o : f["objects"]) {
      for (const char* k : {"id", "box_px", "bbox_mm", "centroid_mm", "size_mm", "velocity_mm_s", "points"})
        CHECK(o.contains(k));
      CHECK(o["box_px"].size() == 4);
      CHECK(o["bbox_mm"].size() == 6);
    }
    // A frame that did not cover the window is a fault, never a clear monitor frame.
    if (f["coverage_pct"] < 90) CHECK(f["state"] == "fault");
    if (f["state"] == "calibrating") CHECK(f["alarm"] == false);
  }
  // Frame 1 is the background: it and every earlier frame are calibrating (or faults).
  CHECK(frames[1]["state"] != "monitor");
  CHECK(frames[5]["state"] == "monitor");
  CHECK(frames[5]["cr_points"] > 1000);  // the default CR holds ~1380 static returns here
}

TEST_CASE("run: a source filter that matches nothing is an error, not a quiet scene") {
  // The config names the factory address; the capture's lidar is 192.168.1.200.
  const auto cfg = write_file("strict.json", R"({"lidar":{"source_ip":"192.168.1.201"},"background":{"frame":1}})");
  auto r = run(kLxguard + " run --pcap " + kVeloview + " --config " + cfg);
  CHECK(r.status == 1);
  CHECK(r.out.find("no data from the configured lidar (lidar.source_ip)") != std::string::npos);
  CHECK(r.out.find("taking the capture's one lidar source") == std::string::npos);
}

TEST_CASE("run: a capture with one lidar source and a config that sets none: it is taken, and said") {
  const std::string said = "lidar.source_ip not set; taking the capture's one lidar source 192.168.1.200";
  auto bare = run(kLxguard + " run --pcap " + kVeloview + " --frames 8");
  REQUIRE(bare.status == 0);
  CHECK(bare.out.find(said) != std::string::npos);
  CHECK(lines(bare.out).size() == 8);
  const auto cfg = write_file("nosource.json", R"({"lidar":{"data_port":2368},"background":{"frame":1}})");
  auto with_config = run(kLxguard + " run --pcap " + kVeloview + " --config " + cfg + " --frames 8");
  REQUIRE(with_config.status == 0);
  CHECK(with_config.out.find(said) != std::string::npos);
  // A capture from two sources is never guessed at: the strict filter reports what it dropped.
}

TEST_CASE("run: the defaults on vlp16-go's wide CR: rays that return on some sweeps only raise nothing") {
  // Issue 18: the CR holds ~9400 returns a sweep, with dark walls at the edge of the sensor's
  // reach that return on some shots only; before the return counts every monitored sweep (11,
  // 12 and 13) reported small-object and cluster detections of 3 to 6 dark returns.
  auto r = run(kLxguard + " run --pcap " + kData + "vlp16/vlp16-go/vlp16-go_recording_DERIVED.pcap --config " +
               "tests/data/calib/vlp16-go-wide.json");
  REQUIRE(r.status == 0);
  int monitored = 0;
  for (const json& f : lines(r.out)) {
    if (f["state"] != "monitor") continue;
    ++monitored;
    INFO("frame " << f["frame"]);
    CHECK(f["objects"].empty());
    CHECK(f["alarm"] == false);
    CHECK(f["background"]["mode"] == "learned");
    CHECK(f["cr_points"] > 9000);
  }
  CHECK(monitored == 3);
}

TEST_CASE("run: bad input is named") {
  auto missing = run(kLxguard + " run --pcap /nonexistent/x.pcap");
  CHECK(missing.status == 2);
  CHECK(missing.out.find("/nonexistent/x.pcap") != std::string::npos);
  auto both = run(kLxguard + " run --pcap a --udp 5");
  CHECK(both.status == 2);
  const auto bad = write_file("bad.json", R"({"detect":{"threshold":900}})");
  auto cfg = run(kLxguard + " run --pcap " + kVeloview + " --config " + bad);
  CHECK(cfg.status == 2);
  CHECK(cfg.out.find("detect.threshold") != std::string::npos);
}

TEST_CASE("run: an HDL-32E capture is refused with the reason") {
  const auto cfg = write_file("any2.json", R"({"lidar":{"source_ip":"0.0.0.0"}})");
  auto r = run(kLxguard + " run --pcap " + kData + "not-vlp16/hdl32e-mrpt.pcap --config " + cfg);
  CHECK(r.status == 1);
  CHECK(r.out.find("HDL-32E") != std::string::npos);
  CHECK(r.out.find("\"state\":\"monitor\"") == std::string::npos);
}

TEST_CASE("run --send: every frame's alert verifies at the train side") {
  const std::string key = std::string(LXG_BUILD_DIR) + "/test-run-node.key";
  {
    std::ofstream k(key, std::ios::binary);
    for (int i = 0; i < 32; ++i) k.put(static_cast<char>(0x40 + i * 7));
  }
  const auto cfg = write_file("send.json", R"({"lidar":{"source_ip":"0.0.0.0"},"background":{"frame":1},"node":{"id":7}})");
  // The node's session port: a free one, reserved until run takes it (the listener challenges
  // it from the start and retries until run answers).
  std::uint16_t session_port = 0;
  {
    lxg::tools::UdpReceiver probe;
    std::string error;
    REQUIRE(probe.bind({lxg::ipv4(127, 0, 0, 1), 0}, &error));
    session_port = probe.port();
  }
  lxg::test::Child listen(kLxguard + " listen --udp 0 --key " + key + " --node 7 --timeout-ms 15000 --count 400" +
                          " --peer 127.0.0.1:" + std::to_string(session_port));
  std::string l;
  REQUIRE(listen.line(&l));
  const json hello = json::parse(l);
  REQUIRE(hello["event"] == "listening");
  const int port = hello["port"];
  auto r = run(kLxguard + " run --pcap " + kVeloview + " --config " + cfg + " --key " + key +
               " --send 127.0.0.1:" + std::to_string(port) + " --session-bind 127.0.0.1 --session-port " +
               std::to_string(session_port));
  REQUIRE(r.status == 0);
  const std::size_t frames = lines(r.out).size();
  std::size_t accepted = 0, rejected = 0;
  while (listen.line(&l)) {
    const json e = json::parse(l);
    if (e["event"] == "alert") {
      ++accepted;
      CHECK(e.contains("state"));
    } else if (e["event"] == "reject" && e["reason"] != "no_session") {
      ++rejected;  // no-session heartbeats before the session opened are expected
    }
    if (accepted == frames) break;
  }
  CHECK(accepted == frames);
  CHECK(rejected == 0);
}
