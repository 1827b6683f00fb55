// Config: the paper's defaults, every validation rule naming its field, and the firmware blob
// (layout, round trip, every corruption refused with a reason).
#include <catch2/catch.hpp>

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "lxguard/site/config.h"
#include "lxguard/base/crc32.h"
#include "lxguard/base/fixed.h"

using lxg::Config;

namespace {

std::string reason(const Config& c) { return lxg::validate(c).reason(); }

// A config with every field away from its default (and still valid).
Config unusual() {
  Config c;
  c.lidar = {lxg::ipv4(10, 0, 0, 7), 2370, 8310};
  c.pose.translation_mm[0] = -1500;
  c.pose.translation_mm[2] = 4200;
  c.pose.rotation_cdeg[0] = -250;
  c.pose.rotation_cdeg[1] = 17999;
  c.pose.rotation_cdeg[2] = 1;
  c.fov = {100, 36000};
  c.cr.x = {-20000, 9000};
  c.cr.y = {-5000, 30000};
  c.cr.z = {-3000, -100};
  c.image = {200, 150, 40};
  c.detect = {11, 8, 900, lxg::AreaMeasure::kBox, 275, 7, 1200};
  c.detect.persist_points = 9;
  c.detect.persist_sweeps[0] = 2;
  c.detect.persist_sweeps[1] = 5;
  c.detect.persist_radius_mm = 650;
  c.detect.persist_edge_mm = 1300;
  c.detect.airborne_size_mm = 250;
  c.detect.airborne_height_mm = 450;
  c.background.frame = 23;
  c.background.mode = lxg::BackgroundMode::kLearned;
  c.background.calibration_frames = 7;
  c.background.tolerance_px[0] = 2;
  c.background.tolerance_px[1] = 1;
  c.background.spread_gain_pct = 275;
  c.background.min_returns_pct = 60;
  c.background.max_unstable_pct = 12;
  c.background.update = true;
  c.background.update_quiet_s = 90000 / 2;
  c.background.update_interval_s = 30;
  c.background.update_step = 3;
  c.background.range_gate = false;
  c.background.range_margin_mm = 350;
  c.background.isolated = false;
  c.background.isolated_gap_cdeg = 700;
  c.background.isolated_range_mm = 420;
  c.background.isolated_range_pct = 9;
  c.background.range_min_sweeps = 3;
  c.tracker = {7, 2500, 20000, 9000, 1500000, 310, 120, 90, 2100};
  c.segments = {900, 450, 40, 300, 4, 150};
  c.alarm.hold_off_frames = 10;
  c.node.id = 0xDEADBEEFu;
  c.uplink = {lxg::ipv4(172, 16, 1, 2), 5600, 100};
  return c;
}

std::vector<std::uint8_t> blob_of(const Config& c) {
  std::vector<std::uint8_t> b(lxg::kConfigBlobBytes);
  auto n = lxg::encode_config_blob(c, lxg::MutableByteSpan(b.data(), b.size()));
  REQUIRE(n.is_ok());
  REQUIRE(*n == lxg::kConfigBlobBytes);
  return b;
}

std::string decode_reason(const std::vector<std::uint8_t>& b, Config* out = nullptr) {
  Config scratch;
  return lxg::decode_config_blob(lxg::ByteSpan(b.data(), b.size()), out ? out : &scratch).reason();
}

void fix_crc(std::vector<std::uint8_t>& b) {
  lxg::store_le32(b.data() + 192, lxg::crc32(lxg::ByteSpan(b.data(), 192)));
}

}  // namespace

TEST_CASE("config: defaults are the paper's values, in learned mode, and valid") {
  const Config c;
  CHECK(c.lidar.source_ip == lxg::ipv4(192, 168, 1, 201));
  CHECK(c.lidar.data_port == 2368);
  CHECK(c.lidar.position_port == 8308);
  CHECK(c.fov.start_cdeg == 27000);
  CHECK(c.fov.end_cdeg == 9000);
  CHECK(c.cr.x == lxg::RangeMm{-12500, 12500});
  CHECK(c.cr.y == lxg::RangeMm{3000, 14000});
  CHECK(c.cr.z == lxg::RangeMm{-1700, 2300});
  CHECK(c.image.width == 160);
  CHECK(c.image.height == 160);
  CHECK(c.image.point_colour == 34);
  CHECK(c.detect.threshold == 9);
  CHECK(c.detect.dilate_iterations == 13);
  CHECK(c.detect.min_area == 1100);
  CHECK(c.detect.area_measure == lxg::AreaMeasure::kContour);
  CHECK(c.background.frame == 5);
  // The best method by default (the held-out figures' settings); "golden" is the paper's.
  CHECK(c.background.mode == lxg::BackgroundMode::kLearned);
  CHECK(c.background.range_gate);
  CHECK(c.background.isolated);
  CHECK_FALSE(c.background.update);
  CHECK(lxg::calibration_params(c).frames == lxg::CalibrationParams{}.frames);
  CHECK(lxg::calibration_params(c).tolerance_x_px == lxg::CalibrationParams{}.tolerance_x_px);
  CHECK(lxg::update_params(c).interval_s == lxg::UpdateParams{}.interval_s);
  CHECK(c.tracker.max_disappeared == 5);
  CHECK(c.tracker.gate_mm == 3000);
  // The tracker's and the alarm's own defaults, whatever they are: one source of truth.
  const lxg::TrackerParams tp = lxg::tracker_params(c);
  CHECK(tp.alpha_q15 == lxg::TrackerParams{}.alpha_q15);
  CHECK(tp.beta_q15 == lxg::TrackerParams{}.beta_q15);
  CHECK(tp.max_gap_us == lxg::TrackerParams{}.max_gap_us);
  CHECK(lxg::validate(tp).is_ok());
  CHECK(c.alarm.hold_off_frames == 3);
  CHECK(lxg::alarm_params(c).hold_off_frames == 3);
  CHECK(lxg::object_params(c).min_area == 1100);
  CHECK(lxg::object_params(c).area_measure == lxg::AreaMeasure::kContour);
  // Ours, not the paper's (the Pipeline applies them behind the range gate only).
  CHECK(c.detect.small_size_mm == 60);
  CHECK(c.detect.small_points == 3);
  CHECK(c.detect.small_depth_mm == 500);
  CHECK(lxg::object_params(c).small_size_mm == 60);
  CHECK(c.detect.persist_points == 4);
  CHECK(c.detect.persist_sweeps[0] == 3);
  CHECK(c.detect.persist_sweeps[1] == 4);
  CHECK(c.detect.persist_radius_mm == 800);
  CHECK(c.detect.persist_edge_mm == 1000);
  CHECK(lxg::persistence_params(c).enabled());
  CHECK(c.background.isolated);
  CHECK(c.node.id == 1);
  CHECK(std::string(c.node.key_file) == "node.key");
  CHECK(c.uplink.heartbeat_ms == 250);
  CHECK(lxg::validate(c).is_ok());
  CHECK(lxg::validate(unusual()).is_ok());
  CHECK(std::string(lxg::area_measure_name(lxg::AreaMeasure::kPixels)) == "pixels");
}

TEST_CASE("config: every impossible setting is refused with its field's name") {
  struct Rule {
    std::function<void(Config&)> edit;
    const char* reason;
  };
  const Rule rules[] = {
      {[](Config& c) { c.lidar.data_port = 0; }, "lidar.data_port: must be 1..65535"},
      {[](Config& c) { c.detect.small_size_mm = 5001; }, "detect.small_size_mm: must be 0..5000"},
      {[](Config& c) { c.detect.small_points = 0; }, "detect.small_points: must be 1..255"},
      {[](Config& c) { c.detect.small_depth_mm = 5001; }, "detect.small_depth_mm: must be 0..5000"},
      {[](Config& c) { c.detect.persist_sweeps[1] = 0; }, "detect.persist_sweeps: N (the second) must be 1..8"},
      {[](Config& c) { c.detect.persist_sweeps[1] = 9; }, "detect.persist_sweeps: N (the second) must be 1..8"},
      {[](Config& c) { c.detect.persist_sweeps[0] = 0; }, "detect.persist_sweeps: M (the first) must be 1..N"},
      {[](Config& c) { c.detect.persist_sweeps[0] = 5; }, "detect.persist_sweeps: M (the first) must be 1..N"},
      {[](Config& c) { c.detect.persist_radius_mm = 0; }, "detect.persist_radius_mm: must be 1..65535"},
      {[](Config& c) { c.lidar.position_port = 0; }, "lidar.position_port: must be 1..65535"},
      {[](Config& c) { c.lidar.position_port = c.lidar.data_port; },
       "lidar.position_port: must differ from lidar.data_port"},
      {[](Config& c) { c.pose.translation_mm[1] = 100001; },
       "pose.translation_mm: each must be within +-100000 mm"},
      {[](Config& c) { c.pose.rotation_cdeg[2] = -18001; },
       "pose.rotation_deg: each must be within +-180 deg"},
      {[](Config& c) { c.fov.start_cdeg = 36000; }, "fov_cdeg: start must be 0..35999"},
      {[](Config& c) { c.fov.end_cdeg = 36001; }, "fov_cdeg: end must be 0..36000"},
      {[](Config& c) { c.fov.end_cdeg = c.fov.start_cdeg; },
       "fov_cdeg: start and end must differ ([0, 36000] is the full circle)"},
      {[](Config& c) { c.cr.x = {100, 100}; }, "cr_mm.x: min must be below max"},
      {[](Config& c) { c.cr.y = {5000, 4000}; }, "cr_mm.y: min must be below max"},
      {[](Config& c) { c.cr.z.max_mm = c.cr.z.min_mm; }, "cr_mm.z: min must be below max"},
      {[](Config& c) { c.cr.x.min_mm = -100001; }, "cr_mm.x: must be within +-100000 mm"},
      {[](Config& c) { c.cr.z.max_mm = 200000; }, "cr_mm.z: must be within +-100000 mm"},
      {[](Config& c) { c.image.width = 0; }, "image.width: must be 1..256"},
      {[](Config& c) { c.image.width = 257; }, "image.width: must be 1..256"},
      {[](Config& c) { c.image.height = 0; }, "image.height: must be 1..256"},
      {[](Config& c) { c.image.height = 1000; }, "image.height: must be 1..256"},
      {[](Config& c) { c.image.point_colour = 0; }, "image.point_colour: must be 1..255 (0 draws nothing)"},
      {[](Config& c) { c.detect.threshold = 255; }, "detect.threshold: must be 0..254 (nothing is above 255)"},
      {[](Config& c) { c.detect.dilate_iterations = 256; }, "detect.dilate_iterations: must be 0..255"},
      {[](Config& c) { c.detect.area_measure = static_cast<lxg::AreaMeasure>(3); },
       "detect.area_measure: must be contour, pixels or box"},
      {[](Config& c) { c.detect.min_area = 159 * 159; },
       "detect.min_area: must be below the largest area the image allows"},
      {[](Config& c) {
         c.detect.area_measure = lxg::AreaMeasure::kPixels;
         c.detect.min_area = 160 * 160;
       },
       "detect.min_area: must be below the largest area the image allows"},
      {[](Config& c) { c.background.frame = 1000001; }, "background.frame: must be 0..1000000"},
      {[](Config& c) { c.background.mode = static_cast<lxg::BackgroundMode>(2); },
       "background.mode: must be golden or learned"},
      {[](Config& c) { c.background.calibration_frames = 0; }, "background.calibration_frames: must be 1..16"},
      {[](Config& c) { c.background.calibration_frames = 17; }, "background.calibration_frames: must be 1..16"},
      {[](Config& c) { c.background.tolerance_px[1] = 5; }, "background.tolerance_px: each must be 0..4"},
      {[](Config& c) { c.background.spread_gain_pct = 1001; }, "background.spread_gain_pct: must be 0..1000"},
      {[](Config& c) { c.background.min_returns_pct = 101; }, "background.min_returns_pct: must be 0..100"},
      {[](Config& c) { c.background.max_unstable_pct = 0; }, "background.max_unstable_pct: must be 1..100"},
      {[](Config& c) { c.background.update_quiet_s = 86401; }, "background.update_quiet_s: must be 0..86400"},
      {[](Config& c) { c.background.update_interval_s = 0; }, "background.update_interval_s: must be 1..86400"},
      {[](Config& c) { c.background.update_step = 0; }, "background.update_step: must be 1..255"},
      {[](Config& c) { c.background.range_margin_mm = 5001; }, "background.range_margin_mm: must be 0..5000"},
      {[](Config& c) { c.background.isolated_gap_cdeg = 0; }, "background.isolated_gap_cdeg: must be 1..1000"},
      {[](Config& c) { c.background.isolated_range_mm = 10001; }, "background.isolated_range_mm: must be 0..10000"},
      {[](Config& c) { c.background.isolated_range_pct = 51; }, "background.isolated_range_pct: must be 0..50"},
      {[](Config& c) { c.background.range_min_sweeps = 0; }, "background.range_min_sweeps: must be 1..16"},
      {[](Config& c) { c.background.range_min_sweeps = 17; }, "background.range_min_sweeps: must be 1..16"},
      {[](Config& c) {
         c.background.mode = lxg::BackgroundMode::kLearned;
         c.background.calibration_frames = 3;
         c.background.range_min_sweeps = 4;
       },
       "background.range_min_sweeps: must be at most background.calibration_frames"},
      {[](Config& c) { c.tracker.max_disappeared = 1001; }, "tracker.max_disappeared: must be 0..1000"},
      {[](Config& c) { c.tracker.gate_mm = 0; }, "tracker.gate_mm: must be 1..100000"},
      {[](Config& c) { c.tracker.gate_mm = 100001; }, "tracker.gate_mm: must be 1..100000"},
      {[](Config& c) { c.tracker.alpha_q15 = 0; }, "tracker.alpha_q15: must be 1..32768"},
      {[](Config& c) { c.tracker.beta_q15 = 32769; }, "tracker.beta_q15: must be 1..32768"},
      {[](Config& c) { c.tracker.max_gap_us = 0; }, "tracker.max_gap_us: must be 1 us..1 h"},
      {[](Config& c) { c.alarm.hold_off_frames = 1001; }, "alarm.hold_off_frames: must be 0..1000"},
      {[](Config& c) { c.node.id = 0; }, "node.id: must be 1..4294967295"},
      {[](Config& c) { c.node.key_file[0] = '\0'; }, "node.key_file: must be a non-empty path"},
      {[](Config& c) { std::memset(c.node.key_file, 'k', sizeof(c.node.key_file)); },
       "node.key_file: must be a non-empty path"},
      {[](Config& c) { c.uplink.dest_ip = 0; }, "uplink.dest_ip: must not be 0.0.0.0"},
      {[](Config& c) { c.uplink.port = 0; }, "uplink.port: must be 1..65535"},
      {[](Config& c) { c.uplink.heartbeat_ms = 19; }, "uplink.heartbeat_ms: must be 20..1000"},
      {[](Config& c) { c.uplink.heartbeat_ms = 1001; }, "uplink.heartbeat_ms: must be 20..1000"},
  };
  for (const auto& r : rules) {
    Config c;
    r.edit(c);
    CHECK(reason(c) == r.reason);
    CHECK(lxg::validate(c).code() == lxg::StatusCode::kInvalidArgument);
  }
}

TEST_CASE("config: the limits themselves are accepted") {
  Config c;
  c.detect.threshold = 254;
  c.detect.dilate_iterations = 255;
  c.image = {256, 256, 255};
  c.detect.min_area = 255 * 255 - 1;  // the largest contour area of 256 x 256, minus one
  c.fov = {0, 36000};
  c.cr.x = {-100000, 100000};
  c.pose.rotation_cdeg[0] = -18000;
  c.tracker = {1000, 100000, 32768, 1, 3599999999u};
  c.alarm.hold_off_frames = 0;
  c.uplink.heartbeat_ms = 1000;
  c.lidar.source_ip = 0;  // any source
  CHECK(reason(c) == "ok");
  // A one-pixel-wide image cannot hold any contour area, but pixel counts still work.
  c.image = {1, 256, 34};
  c.detect.min_area = 0;
  CHECK(reason(c) == "detect.min_area: must be below the largest area the image allows");
  c.detect.area_measure = lxg::AreaMeasure::kPixels;
  CHECK(reason(c) == "ok");
}

TEST_CASE("config: set_key_file copies, pads and refuses what does not fit") {
  Config c;
  REQUIRE(lxg::set_key_file(&c, "keys/node7.key", 14));
  CHECK(std::string(c.node.key_file) == "keys/node7.key");
  CHECK(c.node.key_file[14] == '\0');
  CHECK(c.node.key_file[lxg::kMaxKeyFilePathBytes - 1] == '\0');
  const std::string longest(lxg::kMaxKeyFilePathBytes - 1, 'p');
  CHECK(lxg::set_key_file(&c, longest.data(), longest.size()).is_ok());
  CHECK(lxg::validate(c).is_ok());
  const std::string too_long(lxg::kMaxKeyFilePathBytes, 'p');
  CHECK(std::string(lxg::set_key_file(&c, too_long.data(), too_long.size()).reason()) ==
        "node.key_file: longer than 255 bytes");
  CHECK_FALSE(lxg::set_key_file(&c, "", 0).is_ok());
  CHECK_FALSE(lxg::set_key_file(&c, "a\0b", 3).is_ok());
  CHECK(std::string(c.node.key_file) == longest);  // refusals leave the old value
}

TEST_CASE("config blob: layout at the documented offsets") {
  const Config c = unusual();
  const auto b = blob_of(c);
  CHECK(std::memcmp(b.data(), "LXGC", 4) == 0);
  CHECK(lxg::load_le16(b.data() + 4) == 8);
  CHECK(lxg::load_le16(b.data() + 6) == 0);
  CHECK(lxg::load_le32(b.data() + 8) == 196);
  CHECK(lxg::load_le32(b.data() + 12) == lxg::ipv4(10, 0, 0, 7));
  CHECK(lxg::load_le16(b.data() + 16) == 2370);
  CHECK(lxg::load_le16(b.data() + 18) == 8310);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(b.data() + 20)) == -1500);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(b.data() + 32)) == -250);
  CHECK(lxg::load_le16(b.data() + 44) == 100);
  CHECK(lxg::load_le16(b.data() + 46) == 36000);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(b.data() + 48)) == -20000);
  CHECK(static_cast<std::int32_t>(lxg::load_le32(b.data() + 68)) == -100);
  CHECK(lxg::load_le16(b.data() + 72) == 200);
  CHECK(lxg::load_le16(b.data() + 74) == 150);
  CHECK(b[76] == 40);
  CHECK(b[77] == 11);
  CHECK(lxg::load_le16(b.data() + 78) == 8);
  CHECK(lxg::load_le32(b.data() + 80) == 900);
  CHECK(b[84] == 2);
  CHECK(b[85] == 7);
  CHECK(lxg::load_le16(b.data() + 86) == 275);
  CHECK(lxg::load_le32(b.data() + 88) == 23);
  CHECK(lxg::load_le32(b.data() + 92) == 7);
  CHECK(lxg::load_le32(b.data() + 96) == 2500);
  CHECK(lxg::load_le32(b.data() + 100) == 20000);
  CHECK(lxg::load_le32(b.data() + 104) == 9000);
  CHECK(lxg::load_le32(b.data() + 108) == 1500000);
  CHECK(lxg::load_le32(b.data() + 112) == 10);
  CHECK(lxg::load_le32(b.data() + 116) == 0xDEADBEEFu);
  CHECK(lxg::load_le32(b.data() + 120) == lxg::ipv4(172, 16, 1, 2));
  CHECK(lxg::load_le16(b.data() + 124) == 5600);
  CHECK(lxg::load_le16(b.data() + 126) == 100);
  CHECK(b[128] == 1);  // learned
  CHECK(b[129] == 2);
  CHECK(b[130] == 1);
  CHECK(b[131] == 1);
  CHECK(lxg::load_le16(b.data() + 132) == 7);
  CHECK(lxg::load_le16(b.data() + 134) == 275);
  CHECK(b[136] == 60);
  CHECK(b[137] == 12);
  CHECK(b[138] == 3);
  CHECK(b[139] == 0);
  CHECK(lxg::load_le32(b.data() + 140) == 45000);
  CHECK(lxg::load_le32(b.data() + 144) == 30);
  CHECK(b[148] == 0);  // range_gate off
  CHECK(b[149] == 3);
  CHECK(lxg::load_le16(b.data() + 150) == 350);
  CHECK(b[152] == 0);  // isolated off
  CHECK(b[153] == 9);
  CHECK(lxg::load_le16(b.data() + 154) == 700);
  CHECK(lxg::load_le16(b.data() + 156) == 420);
  CHECK(lxg::load_le16(b.data() + 158) == 1200);
  CHECK(b[160] == 9);
  CHECK(b[161] == 2);
  CHECK(b[162] == 5);
  CHECK(b[163] == 0);
  CHECK(lxg::load_le16(b.data() + 164) == 650);
  CHECK(lxg::load_le16(b.data() + 166) == 1300);
  CHECK(lxg::load_le16(b.data() + 168) == 310);  // tracker.manoeuvre_mm
  CHECK(lxg::load_le16(b.data() + 170) == 120);
  CHECK(lxg::load_le16(b.data() + 172) == 90);
  CHECK(lxg::load_le16(b.data() + 174) == 2100);
  CHECK(lxg::load_le16(b.data() + 176) == 900);  // segments.theta_cdeg
  CHECK(lxg::load_le16(b.data() + 178) == 450);
  CHECK(lxg::load_le16(b.data() + 180) == 40);
  CHECK(lxg::load_le16(b.data() + 182) == 300);
  CHECK(b[184] == 4);
  CHECK(b[185] == 0);
  CHECK(lxg::load_le16(b.data() + 186) == 150);
  CHECK(lxg::load_le16(b.data() + 188) == 250);
  CHECK(lxg::load_le16(b.data() + 190) == 450);
  CHECK(lxg::load_le32(b.data() + 192) == lxg::crc32(lxg::ByteSpan(b.data(), 192)));
}

TEST_CASE("config blob: round trips default and unusual configs") {
  for (const Config& c : {Config(), unusual()}) {
    Config got;
    got.detect.threshold = 77;  // overwritten by a successful decode
    REQUIRE(decode_reason(blob_of(c), &got) == "ok");
    CHECK(got == c);  // key_file is not in the blob: both keep the default
  }
  // Nothing else is in it either: two configs that differ only in key_file share a blob.
  Config a, b;
  REQUIRE(lxg::set_key_file(&b, "other.key", 9));
  CHECK(blob_of(a) == blob_of(b));
}

TEST_CASE("config blob: encode refuses an invalid config or a small buffer") {
  Config c;
  c.image.width = 0;
  std::vector<std::uint8_t> b(lxg::kConfigBlobBytes);
  auto n = lxg::encode_config_blob(c, lxg::MutableByteSpan(b.data(), b.size()));
  REQUIRE_FALSE(n.is_ok());
  CHECK(std::string(n.status().reason()) == "image.width: must be 1..256");
  auto small = lxg::encode_config_blob(Config(), lxg::MutableByteSpan(b.data(), b.size() - 1));
  REQUIRE_FALSE(small.is_ok());
  CHECK(std::string(small.status().reason()) == "config blob: output buffer too small");
}

TEST_CASE("config blob: every corruption is refused and named") {
  const auto good = blob_of(unusual());
  Config out = unusual();
  out.detect.threshold = 3;
  const Config before = out;

  // Cut at every length, or one byte too many.
  for (std::size_t n = 0; n < good.size(); ++n) {
    std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    REQUIRE(decode_reason(cut, &out) != "ok");
  }
  CHECK(decode_reason(std::vector<std::uint8_t>(good.begin(), good.begin() + 15)) ==
        "config blob: truncated header");
  CHECK(decode_reason(std::vector<std::uint8_t>(good.begin(), good.end() - 1)) ==
        "config blob: length field disagrees with the blob size");
  auto longer = good;
  longer.push_back(0);
  CHECK(decode_reason(longer) == "config blob: length field disagrees with the blob size");

  auto b = good;
  b[0] = 'X';
  CHECK(decode_reason(b) == "config blob: bad magic (not an lxguard config)");
  b = good;
  b[4] = 1;  // version 1 (132 bytes, no background model fields) is no longer read
  CHECK(decode_reason(b) == "config blob: unsupported version");
  b = good;
  b[6] = 1;
  CHECK(decode_reason(b) == "config blob: reserved header bytes not zero");
  b = good;
  b.push_back(0);
  lxg::store_le32(b.data() + 8, static_cast<std::uint32_t>(b.size()));
  CHECK(decode_reason(b) == "config blob: wrong length for its version");

  // Every single-bit flip in the body or CRC is caught.
  b = good;
  for (std::size_t i = 12; i < b.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      b[i] = static_cast<std::uint8_t>(b[i] ^ (1u << bit));
      REQUIRE(decode_reason(b, &out) == "config blob: bad CRC (corrupted)");
      b[i] = good[i];
    }
  }
  CHECK(out == before);  // no failed decode touched the output

  // A correct CRC over bad contents: reserved bytes, then fields validate() refuses by name.
  struct Edit {
    std::size_t offset;
    std::uint8_t value;
    const char* reason;
  };
  const Edit edits[] = {
      {85, 0, "detect.small_points: must be 1..255"},
      {87, 0x20, "detect.small_size_mm: must be 0..5000"},
      {77, 255, "detect.threshold: must be 0..254 (nothing is above 255)"},
      {84, 7, "detect.area_measure: must be contour, pixels or box"},
      {139, 1, "config blob: reserved bytes not zero"},
      {131, 2, "config blob: a flag byte is not 0 or 1"},
      {128, 2, "background.mode: must be golden or learned"},
      {129, 5, "background.tolerance_px: each must be 0..4"},
      {132, 0, "background.calibration_frames: must be 1..16"},
      {138, 0, "background.update_step: must be 1..255"},
      {148, 2, "config blob: a flag byte is not 0 or 1"},
      {149, 0, "background.range_min_sweeps: must be 1..16"},
      {151, 0x20, "background.range_margin_mm: must be 0..5000"},
      {152, 2, "config blob: a flag byte is not 0 or 1"},
      {153, 51, "background.isolated_range_pct: must be 0..50"},
      {155, 0x10, "background.isolated_gap_cdeg: must be 1..1000"},
      {157, 0x30, "background.isolated_range_mm: must be 0..10000"},
      {159, 0x20, "detect.small_depth_mm: must be 0..5000"},
      {161, 6, "detect.persist_sweeps: M (the first) must be 1..N"},
      {162, 9, "detect.persist_sweeps: N (the second) must be 1..8"},
      {163, 1, "config blob: reserved bytes not zero"},
      {169, 0x30, "tracker.manoeuvre_mm: must be 0..10000"},
      {171, 0x30, "tracker.size_change_mm: must be 0..10000"},
      {173, 0x30, "tracker.fragment_slack_mm: must be 0..10000"},
      {175, 0x30, "tracker.size_gate_mm: must be 0..10000"},
      {177, 0x30, "segments.theta_cdeg: must be 1..8900"},
      {180, 0xFF, "segments.max_gap_cdeg: must be 1..200"},
      {184, 0, "segments.min_points: must be 1..255"},
      {185, 1, "config blob: reserved bytes not zero"},
      {186, 0xFF, "segments.occluded_gap_cdeg: must be 0..200"},
      {189, 0x10, "detect.airborne_size_mm: must be 0..2000"},
      {72, 0, "image.width: must be 1..256"},  // with byte 73 also cleared below: width 0
  };
  for (const Edit& e : edits) {
    b = good;
    b[e.offset] = e.value;
    if (e.offset == 72) b[73] = 0;
    fix_crc(b);
    CHECK(decode_reason(b, &out) == e.reason);
  }
  b = good;
  lxg::store_le32(b.data() + 116, 0);
  fix_crc(b);
  CHECK(decode_reason(b, &out) == "node.id: must be 1..4294967295");
  b = good;
  lxg::store_le32(b.data() + 100, 0);  // the tracker's own rules apply to a blob too
  fix_crc(b);
  CHECK(decode_reason(b, &out) == "tracker.alpha_q15: must be 1..32768");
  CHECK(out == before);
}

TEST_CASE("config: settings beyond this build's capacities are refused, naming the field") {
  // The capacities are per build (limits.h: the firmware's are the paper's configuration, the
  // host's larger): the refusal names the field and the build's bound, whichever it is.
  using lxg::kMaxImageWidth;
  Config c;
  c.image.width = static_cast<std::uint16_t>(lxg::kMaxImageWidth + 1);
  CHECK(reason(c) == "image.width: must be 1.." + std::to_string(kMaxImageWidth));
  c = Config{};
  c.image.height = static_cast<std::uint16_t>(lxg::kMaxImageHeight + 1);
  CHECK(reason(c) == "image.height: must be 1.." + std::to_string(lxg::kMaxImageHeight));
  c = Config{};
  c.background.calibration_frames = static_cast<std::uint16_t>(lxg::kMaxCalibrationFrames + 1);
  CHECK(reason(c) == "background.calibration_frames: must be 1.." + std::to_string(lxg::kMaxCalibrationFrames));
  // The paper's configuration fits every build.
  c = Config{};
  CHECK(c.image.width <= kMaxImageWidth);
  CHECK(c.background.calibration_frames <= lxg::kMaxCalibrationFrames);
  CHECK(reason(c) == "ok");
}
