// The simulator (tools/lib/sim): determinism, packets a VLP-16 decoder accepts, ray-casting
// geometry against hand-computed hits, the labels' rules (k points, CR, FoV, occlusion, one
// scan line), weather, mis-aim, and the frame contract checked by an independent decoder.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/host/cli_helpers.h"
#include "tools/lib/sim/scenarios.h"
#include "tools/lib/sim/simulator.h"

using namespace lxg::sim;

namespace {

// --- an independent decoder: pcap -> Ethernet/IPv4/UDP -> VLP-16, double precision ---------

std::uint16_t le16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
         (std::uint32_t{p[3]} << 24);
}
std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }

// RFC 1071 sum; a correct header or datagram (with its pseudo-header) sums to 0xffff.
std::uint32_t sum16(const std::uint8_t* p, std::size_t n, std::uint32_t s = 0) {
  for (std::size_t i = 0; i < n; i += 2) s += (std::uint32_t{p[i]} << 8) | (i + 1 < n ? p[i + 1] : 0);
  while (s >> 16) s = (s & 0xffff) + (s >> 16);
  return s;
}

struct Udp {
  std::uint64_t epoch_us;
  std::uint16_t dst_port;
  std::vector<std::uint8_t> payload;
};

struct Capture {
  std::vector<Udp> packets;
  int bad = 0;  // frames that fail any check
  std::string why;
};

Capture parse_pcap(const std::string& bytes) {
  Capture c;
  const auto* d = reinterpret_cast<const std::uint8_t*>(bytes.data());
  REQUIRE(bytes.size() >= 24);
  REQUIRE(le32(d) == 0xa1b2c3d4u);
  REQUIRE(le16(d + 4) == 2);
  REQUIRE(le32(d + 20) == 1);  // Ethernet
  std::size_t off = 24;
  auto fail = [&](const char* w) {
    ++c.bad;
    c.why = w;
  };
  while (off + 16 <= bytes.size()) {
    const std::uint64_t epoch = std::uint64_t{le32(d + off)} * 1000000 + le32(d + off + 4);
    const std::uint32_t len = le32(d + off + 8);
    REQUIRE(le32(d + off + 12) == len);
    REQUIRE(off + 16 + len <= bytes.size());
    const std::uint8_t* f = d + off + 16;
    off += 16 + len;
    if (len < 42) { fail("short frame"); continue; }
    if (std::memcmp(f, "\xff\xff\xff\xff\xff\xff", 6) != 0) { fail("dst mac"); continue; }
    if (f[6] != 0x60 || f[7] != 0x76 || f[8] != 0x88) { fail("not a Velodyne MAC"); continue; }
    if (be16(f + 12) != 0x0800) { fail("ethertype"); continue; }
    const std::uint8_t* ip = f + 14;
    if (ip[0] != 0x45 || ip[9] != 17) { fail("ip version/proto"); continue; }
    if (be16(ip + 2) != len - 14) { fail("ip length"); continue; }
    if (sum16(ip, 20) != 0xffff) { fail("ip checksum"); continue; }
    if (std::memcmp(ip + 12, "\xc0\xa8\x01\xc9\xff\xff\xff\xff", 8) != 0) { fail("ip addresses"); continue; }
    const std::uint8_t* udp = ip + 20;
    const std::size_t ulen = be16(udp + 4);
    if (ulen != len - 34) { fail("udp length"); continue; }
    std::uint8_t pseudo[12];
    std::memcpy(pseudo, ip + 12, 8);
    pseudo[8] = 0;
    pseudo[9] = 17;
    pseudo[10] = udp[4];
    pseudo[11] = udp[5];
    if (be16(udp + 6) == 0 || sum16(udp, ulen, sum16(pseudo, 12)) != 0xffff) { fail("udp checksum"); continue; }
    if (be16(udp) != be16(udp + 2)) { fail("udp ports"); continue; }
    c.packets.push_back({epoch, be16(udp + 2), std::vector<std::uint8_t>(udp + 8, udp + ulen)});
  }
  REQUIRE(off == bytes.size());
  return c;
}

constexpr double kElevDeg[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};

struct DecodedPoint {
  int laser;
  int az_cdeg;      // interpolated, rounded down
  double range_mm;
  double x, y, z;   // mm
  int window;       // FoV pass it belongs to, -1 outside
  std::uint32_t packet_ts;
};

// Decodes data packets, numbering FoV passes [fov_start, fov_end) from 0 as they begin.
struct Decoded {
  std::vector<DecodedPoint> points;
  std::map<int, std::uint32_t> window_first_ts;
  std::vector<std::uint32_t> ts;
  std::vector<std::vector<int>> block_az;  // per packet
  int dual_differ = 0, dual_order_bad = 0;
};

Decoded decode(const Capture& c, int fov_start = 27000, int fov_end = 9000) {
  Decoded out;
  const int span = ((fov_end - fov_start) % 36000 + 36000) % 36000;
  int window = -1;
  bool inside = false;
  for (const auto& u : c.packets) {
    if (u.dst_port != 2368) continue;
    REQUIRE(u.payload.size() == 1206);
    const std::uint8_t* p = u.payload.data();
    const std::uint32_t ts = le32(p + 1200);
    const bool dual = p[1204] == 0x39;
    out.ts.push_back(ts);
    std::vector<int> az;
    for (int b = 0; b < 12; ++b) {
      REQUIRE(le16(p + b * 100) == 0xEEFF);
      az.push_back(le16(p + b * 100 + 2));
      REQUIRE(az.back() < 36000);
    }
    out.block_az.push_back(az);
    const int n = dual ? 6 : 12;
    for (int j = 0; j < n; ++j) {
      const int b0 = dual ? 2 * j : j;
      const int next = dual ? 2 * (j + 1) : j + 1, prev = dual ? 2 * (j - 1) : j - 1;
      const double step = j + 1 < n ? (az[next] - az[b0] + 36000) % 36000 : (az[b0] - az[prev] + 36000) % 36000;
      for (int ch = 0; ch < 32; ++ch) {
        const int l = ch % 16;
        const double off_us = (ch / 16) * 55.296 + l * 2.304;
        const int a = static_cast<int>(std::floor(az[b0] + step * off_us / 110.592 + 1e-9)) % 36000;
        const bool in = (a - fov_start + 36000) % 36000 < span;
        if (in && !inside) out.window_first_ts[++window] = ts;
        inside = in;
        for (int k = 0; k < (dual ? 2 : 1); ++k) {
          const std::uint8_t* rec = p + (b0 + k) * 100 + 4 + ch * 3;
          const int dist = le16(rec);
          if (dist == 0) continue;
          if (k == 1) {
            const std::uint8_t* even = p + b0 * 100 + 4 + ch * 3;
            if (le16(even) == dist && even[2] == rec[2]) continue;  // one point, not two
            ++out.dual_differ;
            if (le16(even) != 0 && le16(even) < dist) ++out.dual_order_bad;  // last is farthest
          }
          const double r = dist * 2.0, e = kElevDeg[l] * M_PI / 180, al = a / 100.0 * M_PI / 180;
          out.points.push_back({l, a, r, r * std::cos(e) * std::sin(al), r * std::cos(e) * std::cos(al),
                                r * std::sin(e), in ? window : -1, ts});
        }
      }
    }
  }
  return out;
}

bool in_cr(const DecodedPoint& p, const CrMm& cr = {}) {
  return cr.contains(static_cast<std::int32_t>(std::lround(p.x)), static_cast<std::int32_t>(std::lround(p.y)),
                     static_cast<std::int32_t>(std::lround(p.z)));
}

struct Out {
  std::string pcap, labels;
  SimStats stats;
  std::vector<nlohmann::json> frames() const {
    std::vector<nlohmann::json> v;
    std::istringstream in(labels);
    std::string line;
    while (std::getline(in, line)) v.push_back(nlohmann::json::parse(line));
    return v;
  }
};

Out run(const World& w, const SimOptions& o) {
  std::ostringstream pcap, labels;
  Out r;
  r.stats = simulate(w, o, &pcap, &labels);
  r.pcap = pcap.str();
  r.labels = labels.str();
  return r;
}

World scenario(const SimOptions& o) {
  std::string err;
  auto w = build_world(o.scenario, o.seed, capture_duration_us(o) * 1e-6, o.clear_s, &err);
  REQUIRE(w);
  return *w;
}

// A world with nothing in it but what the test adds.
World bare_world() {
  World w;
  w.scenario = "test";
  w.site.ground.enabled = false;
  return w;
}

// A small-object target standing still at (x, y) from t = 0, bottom at z0 (scene frame, m):
// a support region under it holds it at that height.
void box_target(World* w, std::int32_t id, double x, double y, double z0, double size) {
  w->site.supports.push_back({x - 0.01, x + 0.01, y - 0.01, y + 0.01, z0 - w->site.ground.z});
  Target t;
  t.id = id;
  t.cls = TargetClass::kSmallObject;
  t.look.length = t.look.width = t.look.height = size;
  t.look.refl_body = 50;
  t.path = {{0.0, x, y, 0.0, 0.0}};
  t.hold_end = true;
  w->targets.push_back(t);
}

SimOptions ideal_options(int frames = 3) {
  SimOptions o;
  o.frames = frames;
  o.sensor.ideal = true;
  o.clear_s = 0;
  return o;
}

}  // namespace

TEST_CASE("sim: the same seed gives the same bytes, another seed other bytes") {
  SimOptions o;
  o.scenario = "busy";
  o.frames = 8;
  o.clear_s = 0;
  o.seed = 7;
  const World w = scenario(o);
  const Out a = run(w, o), b = run(scenario(o), o);
  CHECK(a.pcap == b.pcap);
  CHECK(a.labels == b.labels);
  o.seed = 8;
  const Out c = run(scenario(o), o);
  CHECK(c.pcap.size() == a.pcap.size());  // same timing, same packet count
  CHECK(c.pcap != a.pcap);
}

TEST_CASE("sim: packets are valid VLP-16 frames with true timing (single return)") {
  SimOptions o;
  o.scenario = "default";
  o.gps = true;
  o.start_us = 3'599'000'000u;  // wraps past the hour after one second
  o.frames = 12;
  const Out r = run(scenario(o), o);
  const Capture c = parse_pcap(r.pcap);
  INFO(c.why);
  REQUIRE(c.bad == 0);
  int data = 0, position = 0;
  std::uint64_t prev_epoch = 0;
  std::int64_t prev_ts = -1;
  std::uint64_t first_epoch = 0;
  std::uint32_t first_ts = 0;
  for (const auto& u : c.packets) {
    CHECK(u.epoch_us >= prev_epoch);
    prev_epoch = u.epoch_us;
    if (u.dst_port == 8308) {
      ++position;
      REQUIRE(u.payload.size() == 512);
      const std::uint32_t ts = le32(u.payload.data() + 198);
      CHECK(ts % 1000000 == 0);
      CHECK(u.payload[202] == 2);
      const std::string nmea(reinterpret_cast<const char*>(u.payload.data()) + 206);
      REQUIRE(nmea.rfind("$GPRMC,", 0) == 0);
      const auto star = nmea.find('*');
      REQUIRE(star != std::string::npos);
      unsigned cs = 0;
      for (std::size_t i = 1; i < star; ++i) cs ^= static_cast<unsigned char>(nmea[i]);
      CHECK(std::stoul(nmea.substr(star + 1, 2), nullptr, 16) == cs);
      CHECK(nmea.substr(star + 3) == "\r\n");
      // hhmmss: 10:mm:ss before the hour wraps, 11:mm:ss after; mm:ss is the timestamp's.
      const int secs = static_cast<int>(ts / 1000000);
      char mmss[16];
      std::snprintf(mmss, sizeof mmss, "%02d%02d", secs / 60, secs % 60);
      CHECK(nmea.substr(7, 2) == (secs < 1800 ? "11" : "10"));
      CHECK(nmea.substr(9, 4) == mmss);
      continue;
    }
    REQUIRE(u.dst_port == 2368);
    REQUIRE(u.payload.size() == 1206);
    const std::uint8_t* p = u.payload.data();
    CHECK(p[1204] == 0x37);
    CHECK(p[1205] == 0x22);
    const std::uint32_t ts = le32(p + 1200);
    CHECK(ts < 3'600'000'000u);
    if (data == 0) {
      first_epoch = u.epoch_us;
      first_ts = ts;
    } else {
      // Timestamps step by 1327.104 us (modulo the hour), and pcap times keep pace with them.
      std::int64_t dt = static_cast<std::int64_t>(ts) - prev_ts;
      if (dt < 0) dt += 3'600'000'000LL;
      CHECK(dt >= 1327);
      CHECK(dt <= 1328);
      std::int64_t lidar_elapsed = static_cast<std::int64_t>(ts) - first_ts;
      if (lidar_elapsed < 0) lidar_elapsed += 3'600'000'000LL;
      CHECK(std::llabs(static_cast<std::int64_t>(u.epoch_us - first_epoch) - lidar_elapsed) <= 2);
    }
    prev_ts = ts;
    ++data;
  }
  CHECK(position >= 1);
  CHECK(position <= 2);
  CHECK(data == static_cast<int>(r.stats.packets));
  const Decoded d = decode(c);
  bool wrapped = false;
  for (std::size_t i = 1; i < d.ts.size(); ++i) wrapped |= d.ts[i] < d.ts[i - 1];
  CHECK(wrapped);
  // Azimuth: monotone through each packet and across packets, 0.4 deg per block at 600 rpm.
  int prev = -1;
  for (const auto& az : d.block_az)
    for (int a : az) {
      if (prev >= 0) {
        const int step = (a - prev + 36000) % 36000;
        CHECK(step >= 39);
        CHECK(step <= 41);
      }
      prev = a;
    }
}

TEST_CASE("sim: dual return pairs blocks, keeps the last return in the even block") {
  SimOptions o;
  o.scenario = "busy";
  o.frames = 6;
  o.dual = true;
  o.rpm = 1200;
  o.weather = WeatherKind::kRain;
  const Out r = run(scenario(o), o);
  const Capture c = parse_pcap(r.pcap);
  REQUIRE(c.bad == 0);
  std::int64_t prev_ts = -1;
  for (const auto& u : c.packets) {
    const std::uint8_t* p = u.payload.data();
    CHECK(p[1204] == 0x39);
    for (int b = 0; b < 12; b += 2) CHECK(le16(p + b * 100 + 2) == le16(p + (b + 1) * 100 + 2));
    const std::uint32_t ts = le32(p + 1200);
    if (prev_ts >= 0) {
      CHECK(ts - prev_ts >= 663);
      CHECK(ts - prev_ts <= 664);
    }
    prev_ts = ts;
  }
  const Decoded d = decode(c);
  CHECK(d.dual_differ > 100);     // beam edges and rain give second returns...
  CHECK(d.dual_order_bad == 0);   // ...and the even block always holds the farthest
  // 1200 rpm: 0.8 deg per block pair.
  const auto& az = d.block_az[3];
  CHECK((az[2] - az[0] + 36000) % 36000 >= 79);
  CHECK((az[2] - az[0] + 36000) % 36000 <= 81);
}

TEST_CASE("sim: ray casting hits primitives where hand computation puts them") {
  const Material m{50, 0, 0};
  World w = bare_world();
  // A wall whose near face is the plane y = 10 m.
  w.site.prims.push_back(make_box_lohi({-100, 10, -50}, {100, 11, 50}, m));
  Caster caster(w.site);
  for (double az : {-40.0, -12.5, 0.0, 7.3, 33.0})
    for (double el : {-15.0, -1.0, 0.0, 9.0, 15.0}) {
      const double a = az * kDegToRad, e = el * kDegToRad;
      const Vec3 d{std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
      Hit h;
      REQUIRE(caster.cast({{0, 0, 0}, d}, az < 0 ? az + 360 : az, e, 1, 200, &h));
      CHECK(h.t == Approx(10.0 / (std::cos(e) * std::cos(a))).epsilon(1e-12));  // R = d / cos
      CHECK(h.cos_inc == Approx(std::cos(e) * std::cos(a)).epsilon(1e-12));
    }
  // Nothing behind the sensor.
  Hit h;
  CHECK_FALSE(caster.cast({{0, 0, 0}, {0, -1, 0}}, 180, 0, 1, 200, &h));

  // Each primitive kind, head-on along +y.
  double t = 0, c = 0;
  const Ray ray{{0, 0, 0}, {0, 1, 0}};
  CHECK(intersect(make_sphere({0, 10, 0}, 1.0, m), ray, 100, &t, &c));
  CHECK(t == Approx(9.0));
  CHECK(c == Approx(1.0));
  CHECK(intersect(make_cylinder({0, 10, -1}, 0.5, 2.0, m), ray, 100, &t, &c));
  CHECK(t == Approx(9.5));
  CHECK(intersect(make_box({0, 10, 0}, {2, 2, 2}, 45 * kDegToRad, m), ray, 100, &t, &c));
  CHECK(t == Approx(10 - std::sqrt(2.0)));  // a corner turned to the sensor
  CHECK(c == Approx(std::sqrt(0.5)));
  CHECK_FALSE(intersect(make_cylinder({0, 10, 0.5}, 0.5, 2.0, m), ray, 100, &t, &c));  // above the ray
  CHECK_FALSE(intersect(make_sphere({0, 10, 0}, 1.0, m), ray, 8.5, &t, &c));           // beyond t_max
  // A cylinder seen from above through its cap.
  CHECK(intersect(make_cylinder({3, 0, -5}, 1.0, 3.0, m), Ray{{3, 0, 0}, {0, 0, -1}}, 100, &t, &c));
  CHECK(t == Approx(2.0));
  // The ground plane: R = h / sin(-elevation).
  World g = bare_world();
  g.site.ground.enabled = true;
  g.site.ground.roughness_m = 0;
  g.site.ground.z = -1.85;
  Caster gc(g.site);
  for (double el : {-15.0, -7.0, -1.0}) {
    const double e = el * kDegToRad;
    REQUIRE(gc.cast({{0, 0, 0}, {0, std::cos(e), std::sin(e)}}, 0, e, 1, 200, &h));
    CHECK(h.t == Approx(1.85 / std::sin(-e)).epsilon(1e-12));
    CHECK(h.owner == kOwnerGround);
  }
}

TEST_CASE("sim: an ideal sensor in front of a wall reports R = d / cos to 2 mm") {
  World w = bare_world();
  w.site.prims.push_back(make_box_lohi({-30, 10, -20}, {30, 10.5, 20}, Material{50, 0, 0}));
  SimOptions o = ideal_options(2);
  const Decoded d = decode(parse_pcap(run(w, o).pcap));
  int checked = 0;
  for (const auto& p : d.points) {
    if (p.window < 0) continue;
    const double e = kElevDeg[p.laser] * M_PI / 180;
    const double a = (p.az_cdeg > 18000 ? p.az_cdeg - 36000 : p.az_cdeg) / 100.0 * M_PI / 180;
    const double expect = 10000.0 / (std::cos(e) * std::cos(a));
    // 2 mm quantisation, plus the true firing azimuth being up to 0.01 deg past the decoded one.
    // The block azimuth is rounded, its step too, and the firing's is rounded down: the true
    // azimuth can be up to ~2.3 cdeg (4e-4 rad) away from the decoded one.
    CHECK(std::fabs(p.range_mm - expect) <= 1.0 + expect * std::tan(std::fabs(a)) * 4e-4);
    CHECK(std::fabs(p.y - 10000.0) <= 1.5 + std::fabs(p.x) * 4e-4);
    ++checked;
  }
  CHECK(checked > 5000);
}

TEST_CASE("sim: labels list targets with at least k points inside the CR and the FoV") {
  World w = bare_world();
  box_target(&w, 1, -2.0, 8.0, -1.0, 0.5);  // inside the CR
  box_target(&w, 2, 4.0, 2.0, -1.0, 0.5);   // in the FoV, in front of the CR
  box_target(&w, 3, 3.0, -8.0, -1.0, 0.5);  // behind the sensor: outside the FoV
  SimOptions o = ideal_options(3);
  const Out r = run(w, o);
  const Decoded d = decode(parse_pcap(r.pcap));
  const auto frames = r.frames();
  REQUIRE(frames.size() == 3);
  int hits_behind = 0;
  for (const auto& p : d.points) hits_behind += p.y < -5000;
  CHECK(hits_behind > 20);  // target 3 is hit, but outside the FoV
  for (int f = 0; f < 3; ++f) {
    // Only target 1, with every CR point of the frame (nothing else is in the CR).
    int cr = 0;
    for (const auto& p : d.points) cr += p.window == f && in_cr(p);
    REQUIRE(frames[f]["targets"].size() == 1);
    const auto& t = frames[f]["targets"][0];
    CHECK(t["id"] == 1);
    CHECK(t["class"] == "small_object");
    CHECK(t["points"] == cr);
    CHECK(frames[f]["cr_points"] == cr);
    CHECK(t["bbox_mm"] == nlohmann::json({-2250, 7750, -1000, -1750, 8250, -500}));
    for (int i = 0; i < 3; ++i) {
      CHECK(t["hits_bbox_mm"][i] >= t["bbox_mm"][i].get<int>() - 2);
      CHECK(t["hits_bbox_mm"][i + 3] <= t["bbox_mm"][i + 3].get<int>() + 2);
    }
    CHECK(t["velocity_mm_s"] == nlohmann::json({0, 0, 0}));
  }
  // k above the count: the target is not listed.
  o.min_points = frames[0]["targets"][0]["points"].get<int>() + 1;
  const auto strict = run(w, o).frames();
  CHECK(strict[0]["targets"].empty());
  o.min_points = frames[0]["targets"][0]["points"].get<int>();
  CHECK(run(w, o).frames()[0]["targets"].size() == 1);
}

TEST_CASE("sim: a 0.3 m object crossed by one scan line is still labelled") {
  World w = bare_world();
  // At 8.5 m only the -1 deg laser passes through z -0.3..0 (-3 deg is at -0.45, +1 at +0.15).
  box_target(&w, 1, 1.0, 8.5, -0.3, 0.3);
  const Out r = run(w, ideal_options(2));
  const Decoded d = decode(parse_pcap(r.pcap));
  std::set<int> lasers;
  int n = 0;
  for (const auto& p : d.points)
    if (p.window == 0 && in_cr(p)) {
      lasers.insert(p.laser);
      ++n;
    }
  CHECK(lasers == std::set<int>{14});  // laser 14 is -1 deg
  CHECK(n >= 3);
  const auto frames = r.frames();
  REQUIRE(frames[0]["targets"].size() == 1);
  CHECK(frames[0]["targets"][0]["points"] == n);
  // Its box is its true geometry, not the one line of hits.
  CHECK(frames[0]["targets"][0]["bbox_mm"][2] == -300);
  CHECK(frames[0]["targets"][0]["bbox_mm"][5] == 0);
}

TEST_CASE("sim: a target hidden behind a wall is not labelled; without the wall it is") {
  World w = bare_world();
  box_target(&w, 1, 0.0, 10.0, -1.0, 0.6);
  World walled = w;
  walled.site.prims.push_back(make_box_lohi({-2, 5, -5}, {2, 5.3, 5}, Material{40, 0, 0}));
  const auto open_frames = run(w, ideal_options(2)).frames();
  const auto hidden_frames = run(walled, ideal_options(2)).frames();
  REQUIRE(open_frames[0]["targets"].size() == 1);
  CHECK(open_frames[0]["targets"][0]["points"].get<int>() > 20);  // two lines of ~17
  CHECK(hidden_frames[0]["targets"].empty());
  CHECK(hidden_frames[1]["targets"].empty());
  CHECK(hidden_frames[0]["cr_points"].get<int>() > 0);  // the wall itself is in the CR
}

TEST_CASE("sim: the frame contract holds against an independent decoder") {
  for (const bool dual : {false, true}) {
    SimOptions o;
    o.scenario = "default";
    o.frames = 6;
    o.clear_s = 0;
    o.dual = dual;
    o.rpm = dual ? 900 : 300;
    o.fov = dual ? FovCdeg{30000, 6000} : FovCdeg{27000, 9000};
    const Out r = run(scenario(o), o);
    const Decoded d = decode(parse_pcap(r.pcap), o.fov.start, o.fov.end);
    const auto frames = r.frames();
    REQUIRE(frames.size() == 6);
    REQUIRE(d.window_first_ts.size() == 6);  // the capture holds exactly N complete windows
    std::map<int, int> cr;
    for (const auto& p : d.points)
      if (p.window >= 0 && in_cr(p)) ++cr[p.window];
    for (int f = 0; f < 6; ++f) {
      CHECK(frames[f]["frame"] == f);
      CHECK(frames[f]["t_us"] == d.window_first_ts.at(f));
      CHECK(frames[f]["cr_points"] == cr[f]);
      int labelled = 0;
      for (const auto& t : frames[f]["targets"]) labelled += t["points"].get<int>();
      CHECK(labelled <= cr[f]);
    }
    // The first firing is at fov_end, outside the window; the last packet closes the last one.
    CHECK(d.points.front().window == -1);
    CHECK(d.points.back().window == -1);
  }
}

TEST_CASE("sim: scenarios label their targets; ids are stable; boxes hold the hits") {
  SimOptions o;
  o.frames = 300;
  o.clear_s = 0;
  for (const char* name : {"small-object", "lying-person", "stalled-car"}) {
    o.scenario = name;
    const auto frames = run(scenario(o), o).frames();
    std::map<int, std::string> classes;
    std::set<std::string> seen;
    for (const auto& f : frames)
      for (const auto& t : f["targets"]) {
        CHECK(t["points"].get<int>() >= o.min_points);
        const int id = t["id"];
        const std::string cls = t["class"];
        seen.insert(cls);
        if (classes.count(id) && classes[id] != cls) CHECK((classes[id] == "pedestrian" && cls == "lying_person"));
        classes[id] = cls;
        for (int i = 0; i < 3; ++i) {
          CHECK(t["bbox_mm"][i].get<int>() <= t["bbox_mm"][i + 3].get<int>());
          // Noise (+-3.5 cm) can put a hit slightly outside the true geometry.
          CHECK(t["hits_bbox_mm"][i].get<int>() >= t["bbox_mm"][i].get<int>() - 60);
          CHECK(t["hits_bbox_mm"][i + 3].get<int>() <= t["bbox_mm"][i + 3].get<int>() + 60);
        }
      }
    INFO(name);
    if (std::string(name) == "small-object") CHECK(seen.count("small_object"));
    if (std::string(name) == "lying-person") CHECK(seen.count("lying_person"));
    if (std::string(name) == "stalled-car") CHECK(seen.count("car"));
  }
  // The clear period keeps the first frames empty.
  o.scenario = "busy";
  o.clear_s = 5;
  o.frames = 55;
  const auto frames = run(scenario(o), o).frames();
  for (int f = 0; f < 50; ++f) CHECK(frames[f]["targets"].empty());
}

TEST_CASE("sim: rain and snow add near returns and lose some far ones") {
  SimOptions o;
  o.scenario = "empty";
  o.frames = 10;
  auto count = [&](std::optional<WeatherKind> wk, int* near, int* far) {
    o.weather = wk;
    const Decoded d = decode(parse_pcap(run(scenario(o), o).pcap));
    *near = *far = 0;
    for (const auto& p : d.points) {
      const double horiz = std::hypot(p.x, p.y);
      // Near: in free air where the clear scene has nothing (above the ground, short range).
      *near += p.range_mm >= 500 && p.range_mm < 10000 && p.z > -1500 && horiz < 2500;
      *far += p.range_mm > 30000;
    }
    return d.points.size();
  };
  int near_clear, far_clear, near_rain, far_rain, near_snow, far_snow;
  const auto firings = static_cast<int>(count(std::nullopt, &near_clear, &far_clear));
  count(WeatherKind::kRain, &near_rain, &far_rain);
  count(WeatherKind::kSnow, &near_snow, &far_snow);
  CHECK(near_clear < 10);
  CHECK(near_rain > 100);
  CHECK(near_snow > near_rain);
  CHECK(far_rain < far_clear);
  CHECK(far_snow < far_rain);
  CHECK(firings > 0);
}

TEST_CASE("sim: a mis-aimed sensor sees the scene rotated by the stated rotation") {
  World w = bare_world();
  w.site.ground.enabled = true;
  w.site.ground.roughness_m = 0;
  SimOptions o = ideal_options(1);
  o.misaim_deg = 2.0;
  const Decoded d = decode(parse_pcap(run(w, o).pcap));
  const Mat3 r = misaim_rotation(2.0);
  double zmin = 1e9, zmax = -1e9;
  int n = 0;
  for (const auto& p : d.points) {
    zmin = std::min(zmin, p.z);
    zmax = std::max(zmax, p.z);
    const Vec3 s = r * Vec3{p.x, p.y, p.z};
    // Back in the scene frame every point lies on the ground (2 mm steps, azimuth rounding).
    CHECK(std::fabs(s.z + 1850.0) <= 2.0 + 2e-4 * std::hypot(p.x, p.y));
    ++n;
  }
  CHECK(n > 1000);
  CHECK(zmax - zmin > 300);  // in the sensor frame the ground is tilted
}

TEST_CASE("sim: options are checked and the scenarios are listed") {
  SimOptions o;
  o.rpm = 299;
  REQUIRE(validate(o));
  CHECK(validate(o)->find("--rpm") != std::string::npos);
  o.rpm = 1200;
  CHECK_FALSE(validate(o));
  o.fov = {36000, 0};
  CHECK(validate(o)->find("--fov") != std::string::npos);
  std::string err;
  CHECK_FALSE(build_world("nowhere", 1, 10, 5, &err));
  CHECK(err.find("nowhere") != std::string::npos);
  std::set<std::string> names;
  for (const auto& s : scenario_list()) {
    names.insert(s.name);
    CHECK(build_world(s.name, 3, 20, 5, &err));
  }
  for (const char* want : {"empty", "quiet", "default", "busy", "stalled-car", "lying-person",
                           "small-object", "wheelchair", "cyclists", "night-rain"})
    CHECK(names.count(want));
}

TEST_CASE("sim: the CLI writes the three files, the same bytes twice, and refuses bad input") {
  using lxg::test::kLxguard;
  const lxg::test::TempDir dir;
  auto cli = [&](const std::string& args) { return lxg::test::run(kLxguard + " sim " + args); };
  auto slurp = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string args = "--scenario quiet --seed 5 --frames 4 --rpm 1200 --gps --out " + dir.path();
  REQUIRE(cli(args + "/a").status == 0);
  REQUIRE(cli(args + "/b").status == 0);
  for (const char* ext : {".pcap", ".labels.jsonl", ".scene.json"}) {
    const std::string a = slurp(dir.path() + "/a" + ext);
    CHECK(!a.empty());
    CHECK(a == slurp(dir.path() + "/b" + ext));
  }
  const auto scene = nlohmann::json::parse(slurp(dir.path() + "/a.scene.json"));
  CHECK(scene["scenario"] == "quiet");
  CHECK(scene["rpm"] == 1200);
  CHECK(scene["capture"]["frames"] == 4);
  CHECK(!scene["site"]["prims"].empty());
  // The CR and FoV can come from the pipeline's config, so labels and detections agree.
  const std::string site = dir.write("site.json", R"({"fov_cdeg": [0, 36000], "cr_mm": {"z": [-1500, 2300]}})");
  REQUIRE(cli("--frames 2 --config " + site + " --out " + dir.path() + "/d").status == 0);
  const auto sc = nlohmann::json::parse(slurp(dir.path() + "/d.scene.json"));
  CHECK(sc["fov_cdeg"] == nlohmann::json({0, 36000}));
  CHECK(sc["cr_mm"]["z"] == nlohmann::json({-1500, 2300}));
  CHECK(sc["cr_mm"]["x"] == nlohmann::json({-12500, 12500}));

  const auto list = cli("--list");
  CHECK(list.status == 0);
  CHECK(list.out.find("lying-person") != std::string::npos);
  CHECK(cli("--help").status == 0);
  // Bad input: exit 2 and a one-line reason that names what is wrong.
  const std::string out = " --out " + dir.path() + "/c";
  const std::string bad = dir.write("bad.json", R"({"cr_mm": {"q": [0, 1]}})");
  const std::pair<std::string, std::string> cases[] = {
      {"--scenario nowhere" + out, "nowhere"},
      {"--rpm 100" + out, "--rpm"},
      {"--rain --snow" + out, "--rain"},
      {"--fov 100,100" + out, "--fov"},
      {"--cr 1,2,3" + out, "--cr"},
      {"--config " + bad + out, "cr_mm.q"},
      {"--frames 3", "--out"},
      {"--frames 2 --out /nonexistent/dir/x", "/nonexistent/dir/x.pcap"},
  };
  for (const auto& [a, why] : cases) {
    const auto r = cli(a);
    INFO(a << " -> " << r.out);
    CHECK(r.status == 2);
    CHECK(r.out.find(why) != std::string::npos);
    CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  }
}

// --- real-sensor effects (tools/lib/sim/effects.h), each off unless a scenario sets it ---------

TEST_CASE("sim effects: off by default; the scenarios that use them are listed and set them") {
  const World w;
  CHECK(w.effects.mixed.prob == 0);
  CHECK_FALSE(w.effects.vibration.enabled);
  CHECK(w.effects.clumps.per_s == 0);
  std::string err;
  auto mixed = build_world("mixed-pixels", 100, 30, 5, &err);
  auto shaken = build_world("vibration", 100, 30, 5, &err);
  auto dark = build_world("dark-targets", 100, 60, 5, &err);
  auto clumps = build_world("snow-clumps", 100, 30, 5, &err);
  auto plain = build_world("default", 100, 30, 5, &err);
  REQUIRE((mixed && shaken && dark && clumps && plain));
  CHECK(mixed->effects.mixed.prob > 0);
  CHECK(shaken->effects.vibration.enabled);
  CHECK(clumps->effects.clumps.per_s > 0);
  CHECK(clumps->weather.kind == WeatherKind::kSnow);
  CHECK(plain->effects.mixed.prob == 0);
  CHECK_FALSE(plain->effects.vibration.enabled);
  REQUIRE_FALSE(dark->targets.empty());
  for (const Target& t : dark->targets) {
    CHECK(t.look.refl_body <= 6);
    CHECK(t.look.refl_legs <= 6);
  }
}

TEST_CASE("sim effects: mixed pixels put returns between a post and the wall behind it") {
  World w = bare_world();
  w.site.prims.push_back(make_box_lohi({-30, 10, -20}, {30, 10.5, 20}, Material{50, 0, 0}));
  w.site.prims.push_back(make_box_lohi({-0.3, 5, -20}, {0.3, 5.3, 20}, Material{50, 0, 0}));  // a post
  SimOptions o = ideal_options(2);
  auto between = [&](const World& world) {
    int n = 0;
    for (const auto& p : decode(parse_pcap(run(world, o).pcap)).points)
      if (p.window >= 0 && p.y > 5600 && p.y < 9700) ++n;
    return n;
  };
  CHECK(between(w) == 0);  // without the effect every return is on one surface or the other
  w.effects.mixed.prob = 1.0;
  const int mixed = between(w);
  CHECK(mixed >= 2 * 16);  // both edges of the post, every laser, both sweeps: most of them
  w.effects.mixed.prob = 0.3;
  const int some = between(w);
  CHECK(some > 0);
  CHECK(some < mixed);
}

TEST_CASE("sim effects: vibration tilts each sweep a little, knocks by 0.1-0.3 deg, then rings down") {
  Vibration v;
  v.enabled = true;
  v.knocks_per_min = 0;
  v.drift_deg_per_min = 0;
  const VibrationPath quiet(v, 7, 60, 600);
  double sum2 = 0;
  for (int s = 0; s < 600; ++s) {
    double pitch, roll;
    quiet.at(s * 0.1, s, &pitch, &roll);
    CHECK(std::fabs(pitch) <= 3.6 * v.jitter_deg);
    sum2 += pitch * pitch;
  }
  CHECK(std::sqrt(sum2 / 600) == Approx(v.jitter_deg).epsilon(0.2));
  v.jitter_deg = 0;
  v.knocks_per_min = 30;
  const VibrationPath knocked(v, 7, 60, 600);
  double peak = 0;
  for (int i = 0; i < 60000; ++i) {
    double pitch, roll;
    knocked.at(i * 0.001, i / 100, &pitch, &roll);
    peak = std::max(peak, std::hypot(pitch, roll));
  }
  CHECK(peak >= 0.1);
  CHECK(peak <= 2 * v.knock_hi_deg);  // two knocks may overlap
  v.knocks_per_min = 0;
  v.drift_deg_per_min = 0.1;
  const VibrationPath drifting(v, 7, 60, 600);
  double p0, p1, r;
  drifting.at(0, 0, &p0, &r);
  drifting.at(60, 599, &p1, &r);
  CHECK(p1 - p0 == Approx(0.1));
  CHECK(v.max_tilt_deg(60) >= 0.1 + v.knock_hi_deg);

  // In the capture: the ground seen by one laser moves from sweep to sweep (ideal sensor).
  World w = bare_world();
  w.site.ground.enabled = true;
  w.site.ground.roughness_m = 0;
  SimOptions o = ideal_options(6);
  auto ground_z = [&](const World& world) {
    std::map<int, std::pair<double, int>> per;
    for (const auto& p : decode(parse_pcap(run(world, o).pcap)).points)
      if (p.window >= 0 && p.laser == 0) {
        per[p.window].first += p.range_mm;
        per[p.window].second += 1;
      }
    double lo = 1e9, hi = -1e9;
    for (const auto& [win, s] : per) {
      lo = std::min(lo, s.first / s.second);
      hi = std::max(hi, s.first / s.second);
    }
    return hi - lo;
  };
  CHECK(ground_z(w) < 1.0);
  w.effects.vibration.enabled = true;
  w.effects.vibration.jitter_deg = 0.1;
  CHECK(ground_z(w) > 10.0);  // 0.1 deg at -15 deg over 7 m of ground: tens of mm of range
}

TEST_CASE("sim effects: snow clumps are small, short-lived, drifting and never labelled") {
  SnowClumps c;
  c.per_s = 50;
  const ClumpField f(c, 3, 20);
  REQUIRE(f.enabled());
  std::size_t total = 0;
  for (int i = 10; i < 190; ++i) {
    std::vector<Prim> now;
    f.alive(i * 0.1, &now);
    total += now.size();
    for (const Prim& p : now) {
      CHECK(p.owner == kOwnerWeather);
      CHECK(p.half.x >= c.size_lo_m / 2 - 1e-9);
      CHECK(p.half.x <= c.size_hi_m / 2 + 1e-9);
      CHECK(p.mat.pass_prob == c.pass_prob);
    }
  }
  // About per_s x mean life alive at once.
  CHECK(total / 180.0 == Approx(c.per_s * 0.5 * (c.life_lo_s + c.life_hi_s)).epsilon(0.35));
  CHECK_FALSE(ClumpField(SnowClumps{}, 3, 20).enabled());

  World w = bare_world();
  w.effects.clumps.per_s = 200;
  SimOptions o = ideal_options(5);
  const Out r = run(w, o);
  int in_cr_points = 0;
  for (const auto& p : decode(parse_pcap(r.pcap)).points) in_cr_points += p.window >= 0 && in_cr(p);
  CHECK(in_cr_points > 0);  // the clumps return
  for (const auto& fr : r.frames()) CHECK(fr["targets"].empty());
}
