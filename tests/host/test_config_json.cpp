// The JSON config: ARCHITECTURE.md's example, every field, every kind of error with the field
// named; key files; IPv4 parsing.
#include <catch2/catch.hpp>

#include <fstream>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "tools/lib/config_json.h"
#include "tools/lib/ipv4_addr.h"
#include "tests/host/cli_helpers.h"

using lxg::Config;

namespace {

std::string parse_error(const std::string& text) {
  Config c;
  std::string error;
  if (lxg::tools::parse_config_json(text, &c, &error)) return "ok";
  return error;
}

Config parse_ok(const std::string& text) {
  Config c;
  std::string error;
  INFO(text);
  REQUIRE(lxg::tools::parse_config_json(text, &c, &error));
  return c;
}

using TempDir = lxg::test::TempDir;

}  // namespace

TEST_CASE("config json: ARCHITECTURE.md's example is exactly the defaults") {
  const char* example = R"({
  "lidar":      {"source_ip": "192.168.1.201", "data_port": 2368, "position_port": 8308},
  "pose":       {"translation_mm": [0, 0, 0], "rotation_deg": [0, 0, 0]},
  "fov_cdeg":   [27000, 9000],
  "cr_mm":      {"x": [-12500, 12500], "y": [3000, 14000], "z": [-1700, 2300]},
  "image":      {"width": 160, "height": 160, "point_colour": 34},
  "detect":     {"threshold": 9, "dilate_iterations": 13, "min_area": 1100, "area_measure": "contour"},
  "background": {"frame": 5},
  "tracker":    {"max_disappeared": 5, "gate_mm": 3000},
  "alarm":      {"hold_off_frames": 3},
  "node":       {"id": 1, "key_file": "node.key"}
})";
  CHECK(parse_ok(example) == Config());
  CHECK(parse_ok("{}") == Config());
  CHECK(parse_ok(" { } \n") == Config());
}

TEST_CASE("config json: every field is read, and the printed config reads back the same") {
  const Config c = parse_ok(R"({
    "lidar": {"source_ip": "10.0.0.7", "data_port": 2370, "position_port": 8310},
    "pose": {"translation_mm": [-1500, 0, 4200], "rotation_deg": [-2.5, 179.99, 0.01]},
    "fov_cdeg": [100, 36000],
    "cr_mm": {"x": [-20000, 9000], "y": [-5000, 30000], "z": [-3000, -100]},
    "image": {"width": 200, "height": 150, "point_colour": 40},
    "detect": {"threshold": 11, "dilate_iterations": 8, "min_area": 900, "area_measure": "box"},
    "background": {"frame": 23},
    "tracker": {"max_disappeared": 7, "gate_mm": 2500, "alpha_q15": 20000, "beta_q15": 9000,
                "max_gap_us": 1500000},
    "alarm": {"hold_off_frames": 10},
    "node": {"id": 3735928559, "key_file": "/etc/lxguard/node7.key"},
    "uplink": {"dest_ip": "172.16.1.2", "port": 5600, "heartbeat_ms": 100}
  })");
  CHECK(c.lidar.source_ip == lxg::ipv4(10, 0, 0, 7));
  CHECK(c.lidar.data_port == 2370);
  CHECK(c.lidar.position_port == 8310);
  CHECK(c.pose.translation_mm[0] == -1500);
  CHECK(c.pose.translation_mm[2] == 4200);
  CHECK(c.pose.rotation_cdeg[0] == -250);
  CHECK(c.pose.rotation_cdeg[1] == 17999);
  CHECK(c.pose.rotation_cdeg[2] == 1);
  CHECK(c.fov.start_cdeg == 100);
  CHECK(c.fov.end_cdeg == 36000);
  CHECK(c.cr.x == lxg::RangeMm{-20000, 9000});
  CHECK(c.cr.y == lxg::RangeMm{-5000, 30000});
  CHECK(c.cr.z == lxg::RangeMm{-3000, -100});
  CHECK(c.image.width == 200);
  CHECK(c.image.height == 150);
  CHECK(c.image.point_colour == 40);
  CHECK(c.detect.threshold == 11);
  CHECK(c.detect.dilate_iterations == 8);
  CHECK(c.detect.min_area == 900);
  CHECK(c.detect.area_measure == lxg::AreaMeasure::kBox);
  CHECK(c.background.frame == 23);
  CHECK(c.tracker.max_disappeared == 7);
  CHECK(c.tracker.gate_mm == 2500);
  CHECK(c.tracker.alpha_q15 == 20000);
  CHECK(c.tracker.beta_q15 == 9000);
  CHECK(c.tracker.max_gap_us == 1500000);
  CHECK(c.alarm.hold_off_frames == 10);
  CHECK(c.node.id == 3735928559u);
  CHECK(std::string(c.node.key_file) == "/etc/lxguard/node7.key");
  CHECK(c.uplink.dest_ip == lxg::ipv4(172, 16, 1, 2));
  CHECK(c.uplink.port == 5600);
  CHECK(c.uplink.heartbeat_ms == 100);

  for (int indent : {-1, 0, 2}) {
    const std::string text = lxg::tools::config_to_json(c, indent);
    INFO(text);
    CHECK(parse_ok(text) == c);
  }
  CHECK(lxg::tools::config_to_json(c).find("\"rotation_deg\": [-2.5, 179.99, 0.01]") != std::string::npos);
  CHECK(lxg::tools::config_to_json(Config()).find("\"rotation_deg\": [0, 0, 0]") != std::string::npos);
  // A partial config changes only what it names.
  Config partial;
  partial.detect.threshold = 7;
  CHECK(parse_ok(R"({"detect": {"threshold": 7}})") == partial);
}

TEST_CASE("config json: errors name the field") {
  struct Case {
    const char* json;
    const char* error;
  };
  const Case cases[] = {
      {"[]", "config: expected a JSON object at the top level"},
      {"5", "config: expected a JSON object at the top level"},
      {R"({"detectx": {}})", "detectx: unknown field"},
      {R"({"detect": {"treshold": 3}})", "detect.treshold: unknown field"},
      {R"({"cr_mm": {"w": [0, 1]}})", "cr_mm.w: unknown field"},
      {R"({"detect": 5})", "detect: expected an object"},
      {R"({"detect": {"threshold": "9"}})", "detect.threshold: expected an integer in 0..255"},
      {R"({"detect": {"threshold": 9.5}})", "detect.threshold: expected an integer in 0..255"},
      {R"({"detect": {"threshold": true}})", "detect.threshold: expected an integer in 0..255"},
      {R"({"detect": {"threshold": null}})", "detect.threshold: expected an integer in 0..255"},
      {R"({"detect": {"threshold": 256}})", "detect.threshold: expected an integer in 0..255"},
      {R"({"detect": {"threshold": -1}})", "detect.threshold: expected an integer in 0..255"},
      {R"({"detect": {"threshold": 255}})", "detect.threshold: must be 0..254 (nothing is above 255)"},
      {R"({"detect": {"min_area": 30000}})", "detect.min_area: must be below the largest area the image allows"},
      {R"({"detect": {"area_measure": "area"}})", R"(detect.area_measure: expected "contour", "pixels" or "box")"},
      {R"({"detect": {"area_measure": 0}})", R"(detect.area_measure: expected "contour", "pixels" or "box")"},
      {R"({"cr_mm": {"x": [1]}})", "cr_mm.x: expected [min, max] integers"},
      {R"({"cr_mm": {"x": [1, "2"]}})", "cr_mm.x: expected [min, max] integers"},
      {R"({"cr_mm": {"y": {"min": 1}}})", "cr_mm.y: expected [min, max] integers"},
      {R"({"cr_mm": {"z": [1, 3000000000]}})", "cr_mm.z: expected [min, max] integers"},
      {R"({"cr_mm": {"x": [5, 1]}})", "cr_mm.x: min must be below max"},
      {R"({"fov_cdeg": [1, 2, 3]})", "fov_cdeg: expected [start, end] integers"},
      {R"({"fov_cdeg": [-1, 9000]})", "fov_cdeg: expected [start, end] integers"},
      {R"({"fov_cdeg": [100, 100]})", "fov_cdeg: start and end must differ ([0, 36000] is the full circle)"},
      {R"({"fov_cdeg": [36000, 100]})", "fov_cdeg: start must be 0..35999"},
      {R"({"pose": {"translation_mm": [0, 0]}})", "pose.translation_mm: expected [x, y, z] integers"},
      {R"({"pose": {"translation_mm": [0, 0, 200000]}})", "pose.translation_mm: each must be within +-100000 mm"},
      {R"({"pose": {"rotation_deg": [0, 0, "a"]}})", "pose.rotation_deg: expected [x, y, z] numbers"},
      {R"({"pose": {"rotation_deg": 0}})", "pose.rotation_deg: expected [x, y, z] numbers"},
      {R"({"pose": {"rotation_deg": [0, 0, 180.5]}})", "pose.rotation_deg: each must be within +-180 deg"},
      {R"({"pose": {"rotation_deg": [0, -1e300, 0]}})", "pose.rotation_deg: each must be within +-180 deg"},
      {R"({"lidar": {"source_ip": "192.168.1"}})", R"(lidar.source_ip: expected an IPv4 address "a.b.c.d")"},
      {R"({"lidar": {"source_ip": "192.168.1.256"}})", R"(lidar.source_ip: expected an IPv4 address "a.b.c.d")"},
      {R"({"lidar": {"source_ip": "01.2.3.4"}})", R"(lidar.source_ip: expected an IPv4 address "a.b.c.d")"},
      {R"({"lidar": {"source_ip": 3232235977}})", R"(lidar.source_ip: expected an IPv4 address "a.b.c.d")"},
      {R"({"lidar": {"data_port": 0}})", "lidar.data_port: must be 1..65535"},
      {R"({"lidar": {"data_port": 70000}})", "lidar.data_port: expected an integer in 0..65535"},
      {R"({"lidar": {"data_port": 8308}})", "lidar.position_port: must differ from lidar.data_port"},
      {R"({"image": {"width": 0}})", "image.width: must be 1..256"},
      {R"({"image": {"height": 300}})", "image.height: must be 1..256"},
      {R"({"image": {"point_colour": 0}})", "image.point_colour: must be 1..255 (0 draws nothing)"},
      {R"({"background": {"frame": -5}})", "background.frame: expected an integer in 0..4294967295"},
      {R"({"tracker": {"gate_mm": 0}})", "tracker.gate_mm: must be 1..100000"},
      {R"({"tracker": {"alpha_q15": 40000}})", "tracker.alpha_q15: must be 1..32768"},
      {R"({"tracker": {"beta_q15": -1}})", "tracker.beta_q15: must be 1..32768"},
      {R"({"tracker": {"max_gap_us": 3600000000}})", "tracker.max_gap_us: must be 1 us..1 h"},
      {R"({"tracker": {"max_gap_us": -1}})", "tracker.max_gap_us: expected an integer in 0..4294967295"},
      {R"({"tracker": {"max_disappeared": 5000}})", "tracker.max_disappeared: must be 0..1000"},
      {R"({"alarm": {"hold_off_frames": 1.0}})", "alarm.hold_off_frames: expected an integer in 0..4294967295"},
      {R"({"node": {"id": 0}})", "node.id: must be 1..4294967295"},
      {R"({"node": {"id": 4294967296}})", "node.id: expected an integer in 0..4294967295"},
      {R"({"node": {"key_file": ""}})", "node.key_file: must be a non-empty path"},
      {R"({"node": {"key_file": 5}})", "node.key_file: expected a path string"},
      {R"({"uplink": {"dest_ip": "0.0.0.0"}})", "uplink.dest_ip: must not be 0.0.0.0"},
      {R"({"uplink": {"port": 0}})", "uplink.port: must be 1..65535"},
      {R"({"uplink": {"heartbeat_ms": 5000}})", "uplink.heartbeat_ms: must be 20..1000"},
      {R"({"image": {"width": 100}, "image": {"width": 120}})", "image: duplicate field"},
      {R"({"image": {"width": 100, "width": 120}})", "image.width: duplicate field"},
      {R"({"cr_mm": {"x": [0, 1], "z": [0, 1], "x": [0, 2]}})", "cr_mm.x: duplicate field"},
  };
  for (const auto& c : cases) {
    INFO(c.json);
    CHECK(parse_error(c.json) == c.error);
  }
  const std::string long_path(300, 'k');
  CHECK(parse_error(R"({"node": {"key_file": ")" + long_path + "\"}}") == "node.key_file: longer than 255 bytes");
}

TEST_CASE("config json: syntax errors say where, and a failed parse leaves the output alone") {
  CHECK(parse_error("").rfind("JSON syntax error", 0) == 0);
  const std::string e = parse_error("{\n  \"detect\": {\"threshold\": 9,}\n}");
  CHECK(e.rfind("JSON syntax error at line 2", 0) == 0);
  CHECK(parse_error("{} {}").rfind("JSON syntax error", 0) == 0);  // trailing content
  Config c;
  c.detect.threshold = 42;
  std::string error;
  CHECK_FALSE(lxg::tools::parse_config_json(R"({"image": {"width": 100}, "detect": {"threshold": 255}})", &c, &error));
  CHECK(c.detect.threshold == 42);
  CHECK(c.image.width == 160);
}

TEST_CASE("config json: files, and key paths relative to the config") {
  TempDir dir;
  Config c;
  std::string error;
  const std::string good = dir.write("site.json", R"({"node": {"id": 9, "key_file": "keys/n9.key"}})");
  REQUIRE(lxg::tools::load_config_file(good, &c, &error));
  CHECK(c.node.id == 9);
  CHECK(lxg::tools::resolve_key_file(good, c) == dir.path() + "/keys/n9.key");
  CHECK(lxg::tools::resolve_key_file("site.json", c) == "keys/n9.key");
  REQUIRE(lxg::set_key_file(&c, "/abs/n9.key", 11));
  CHECK(lxg::tools::resolve_key_file(good, c) == "/abs/n9.key");

  const std::string bad = dir.write("bad.json", R"({"tracker": {"gate_mm": -1}})");
  CHECK_FALSE(lxg::tools::load_config_file(bad, &c, &error));
  CHECK(error == bad + ": tracker.gate_mm: expected an integer in 0..4294967295");
  CHECK_FALSE(lxg::tools::load_config_file(dir.path() + "/missing.json", &c, &error));
  CHECK(error == dir.path() + "/missing.json: cannot read: No such file or directory");
}

TEST_CASE("key files: raw bytes or hex, short and degenerate keys refused") {
  TempDir dir;
  std::vector<std::uint8_t> key;
  std::string error;
  auto read = [&](const std::string& name, const std::string& content) {
    return lxg::tools::read_key_file(dir.write(name, content), &key, &error);
  };
  std::string raw;
  for (int i = 0; i < 32; ++i) raw += static_cast<char>(0x80 + i * 3);  // binary, not hex
  REQUIRE(read("raw.key", raw));
  CHECK(key == std::vector<std::uint8_t>(raw.begin(), raw.end()));

  std::string hex;
  for (int i = 0; i < 32; ++i) {
    hex += "0123456789abcdefABCDEF"[i % 22];
    hex += "fedcba9876543210"[i % 16];
  }
  REQUIRE(read("hex.key", "  " + hex + "\n"));
  REQUIRE(key.size() == 32);
  CHECK(key[0] == 0x0f);
  CHECK(key[1] == 0x1e);
  CHECK(key[10] == 0xa5);
  CHECK(key[16] == 0xaf);  // "A" then "f"

  CHECK_FALSE(read("short.key", raw.substr(0, 31)));
  CHECK(error == "key file " + dir.path() + "/short.key: 31 bytes, need at least 32 (or 64 hex digits)");
  CHECK_FALSE(read("shorthex.key", hex.substr(0, 62) + "\n"));
  CHECK(error == "key file " + dir.path() + "/shorthex.key: 62 hex digits, need at least 64 (32 bytes)");
  CHECK_FALSE(read("odd.key", hex + "a"));
  CHECK(error == "key file " + dir.path() + "/odd.key: odd number of hex digits");
  CHECK_FALSE(read("zeros.key", std::string(32, '\0')));
  CHECK(error == "key file " + dir.path() + "/zeros.key: every byte is the same (not a random key)");
  CHECK_FALSE(read("zeroshex.key", std::string(64, '0')));
  CHECK(error == "key file " + dir.path() + "/zeroshex.key: every byte is the same (not a random key)");
  CHECK_FALSE(read("big.key", std::string(4097, 'x')));
  CHECK(error == "key file " + dir.path() + "/big.key: larger than 4096 bytes (not a key file?)");
  CHECK_FALSE(lxg::tools::read_key_file(dir.path() + "/none.key", &key, &error));
  CHECK(error == "key file " + dir.path() + "/none.key: cannot read: No such file or directory");
  CHECK(key.size() == 32);  // failures leave the last good key alone
}

TEST_CASE("ipv4: strict dotted quads and HOST:PORT endpoints") {
  std::uint32_t ip = 0;
  REQUIRE(lxg::tools::parse_ipv4("192.168.1.201", &ip));
  CHECK(ip == lxg::ipv4(192, 168, 1, 201));
  REQUIRE(lxg::tools::parse_ipv4("0.0.0.0", &ip));
  CHECK(ip == 0);
  REQUIRE(lxg::tools::parse_ipv4("255.255.255.255", &ip));
  CHECK(ip == 0xFFFFFFFFu);
  for (const char* bad : {"", "1.2.3", "1.2.3.4.5", "1.2.3.256", "01.2.3.4", "1.2.3.4 ", " 1.2.3.4",
                          "1..3.4", "a.b.c.d", "1.2.3.-4", "1234.1.1.1", "1.2.3.4."})
    CHECK_FALSE(lxg::tools::parse_ipv4(bad, &ip));
  CHECK(lxg::tools::format_ipv4(lxg::ipv4(10, 0, 255, 7)) == "10.0.255.7");

  lxg::tools::Ipv4Endpoint e;
  std::string error;
  REQUIRE(lxg::tools::parse_endpoint("127.0.0.1:47800", &e, &error));
  CHECK(e.ip == lxg::ipv4(127, 0, 0, 1));
  CHECK(e.port == 47800);
  REQUIRE(lxg::tools::parse_endpoint("localhost:9", &e, &error));
  CHECK(e.ip == lxg::ipv4(127, 0, 0, 1));
  CHECK(lxg::tools::format_endpoint(e) == "127.0.0.1:9");
  CHECK_FALSE(lxg::tools::parse_endpoint("127.0.0.1", &e, &error));
  CHECK(error == "'127.0.0.1': expected HOST:PORT");
  CHECK_FALSE(lxg::tools::parse_endpoint("127.0.0.1:0", &e, &error));
  CHECK(lxg::tools::parse_endpoint("127.0.0.1:0", &e, &error, true));
  CHECK_FALSE(lxg::tools::parse_endpoint("127.0.0.1:65536", &e, &error));
}
