// The calibration file (calib_file.h): layout at the documented offsets, round trip, every
// corruption refused, and a file made for another image, CR, FoV or pose refused by name.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "lxguard/base/byte_io.h"
#include "lxguard/site/calib_file.h"
#include "lxguard/base/crc32.h"

using namespace lxg;

namespace {

Background g_bg, g_out;

CalibrationFileInfo info_for(const Config& c) {
  CalibrationFileInfo info;
  info.geometry = calibration_geometry(c);
  info.mode = BackgroundMode::kLearned;
  info.sweeps = 5;
  info.tolerance_x_px = 1;
  info.tolerance_z_px = 0;
  info.spread_gain_pct = 150;
  info.threshold = 9;
  info.first_frame = 7;
  info.first_t_us = 123456789;
  info.worst_excess = -3;
  return info;
}

// A learned-looking model of w x h: reference, tolerances, all distinct patterns.
void fill(Background* bg, std::uint16_t w, std::uint16_t h, unsigned seed) {
  std::mt19937 rng(seed);
  bg->width = w;
  bg->height = h;
  for (std::size_t i = 0; i < static_cast<std::size_t>(w) * h; ++i) {
    bg->smoothed[i] = static_cast<std::uint8_t>(rng());
    bg->tolerance_up[i] = static_cast<std::uint8_t>(rng() % 60);
    bg->tolerance_down[i] = static_cast<std::uint8_t>(rng() % 60);
  }
  background_changed(bg);
}

std::vector<std::uint8_t> encode(const Background& bg, const CalibrationFileInfo& info) {
  std::vector<std::uint8_t> b(calibration_file_bytes(bg.width, bg.height));
  auto n = encode_calibration_file(bg, info, MutableByteSpan(b.data(), b.size()));
  REQUIRE(n.is_ok());
  REQUIRE(*n == b.size());
  return b;
}

std::string decode(const std::vector<std::uint8_t>& b, const Config& c, CalibrationFileInfo* info = nullptr) {
  return decode_calibration_file(ByteSpan(b.data(), b.size()), calibration_geometry(c), &g_out, info).reason();
}

// A byte set to a value with the CRC fixed, and the refusal it must give.
struct Edit {
  std::size_t offset;
  std::uint8_t value;
  const char* reason;
};

void fix_crc(std::vector<std::uint8_t>& b) {
  store_le32(b.data() + b.size() - 4, crc32(ByteSpan(b.data(), b.size() - 4)));
}

Config odd_config() {
  Config c;
  c.image.width = 37;
  c.image.height = 23;
  c.image.point_colour = 40;
  c.cr.x = {-500, 3000};
  c.cr.y = {-3000, 8000};
  c.fov = {0, 36000};
  c.pose.translation_mm[2] = 1850;
  c.pose.rotation_cdeg[1] = -150;
  return c;
}

}  // namespace

TEST_CASE("calibration file: layout at the documented offsets") {
  const Config c = odd_config();
  fill(&g_bg, 37, 23, 1);
  const auto b = encode(g_bg, info_for(c));
  CHECK(b.size() == 104 + 3 * 37 * 23);
  CHECK(std::memcmp(b.data(), "LXGB", 4) == 0);
  CHECK(load_le16(b.data() + 4) == 3);
  CHECK(load_le16(b.data() + 6) == 100);
  CHECK(load_le32(b.data() + 8) == b.size());
  CHECK(load_le16(b.data() + 12) == 37);
  CHECK(load_le16(b.data() + 14) == 23);
  CHECK(b[16] == 40);
  CHECK(b[17] == 1);
  CHECK(load_le16(b.data() + 18) == 5);
  CHECK(load_le32(b.data() + 28) == 1850);
  CHECK(static_cast<std::int32_t>(load_le32(b.data() + 36)) == -150);
  CHECK(load_le16(b.data() + 44) == 0);
  CHECK(load_le16(b.data() + 46) == 36000);
  CHECK(static_cast<std::int32_t>(load_le32(b.data() + 48)) == -500);
  CHECK(static_cast<std::int32_t>(load_le32(b.data() + 56)) == -3000);
  CHECK(static_cast<std::int32_t>(load_le32(b.data() + 68)) == 2300);
  CHECK(b[72] == 1);
  CHECK(b[73] == 0);
  CHECK(load_le16(b.data() + 74) == 150);
  CHECK(b[76] == 9);
  CHECK(b[77] == 1);
  CHECK(load_le16(b.data() + 78) == 0);
  CHECK(load_le32(b.data() + 80) == 7);
  CHECK(load_le32(b.data() + 84) == 123456789);
  CHECK(static_cast<std::int16_t>(load_le16(b.data() + 88)) == -3);
  CHECK(load_le16(b.data() + 90) == 0);
  for (std::size_t i = 92; i < 100; ++i) CHECK(b[i] == 0);  // no range gate
  CHECK(std::memcmp(b.data() + 100, g_bg.smoothed, 37 * 23) == 0);
  CHECK(std::memcmp(b.data() + 100 + 37 * 23, g_bg.tolerance_up, 37 * 23) == 0);
  CHECK(std::memcmp(b.data() + 100 + 2 * 37 * 23, g_bg.tolerance_down, 37 * 23) == 0);
  CHECK(load_le32(b.data() + b.size() - 4) == crc32(ByteSpan(b.data(), b.size() - 4)));
}

TEST_CASE("calibration file: round trips a learned and a golden model") {
  for (bool learned : {true, false}) {
    const Config c = learned ? odd_config() : Config();
    fill(&g_bg, c.image.width, c.image.height, learned ? 2 : 3);
    if (!learned) {
      std::memset(g_bg.tolerance_up, 0, kMaxImagePixels);
      std::memset(g_bg.tolerance_down, 0, kMaxImagePixels);
      background_changed(&g_bg);
    }
    const auto b = encode(g_bg, info_for(c));
    CalibrationFileInfo info;
    g_out.above_threshold = 9;
    REQUIRE(decode(b, c, &info) == "ok");
    CHECK(g_out.width == c.image.width);
    CHECK(g_out.height == c.image.height);
    CHECK(g_out.learned == learned);
    CHECK(g_out.above_threshold == -1);  // the band is made for the threshold in use
    const std::size_t n = static_cast<std::size_t>(c.image.width) * c.image.height;
    CHECK(std::memcmp(g_out.smoothed, g_bg.smoothed, n) == 0);
    CHECK(std::memcmp(g_out.tolerance_up, g_bg.tolerance_up, n) == 0);
    CHECK(std::memcmp(g_out.tolerance_down, g_bg.tolerance_down, n) == 0);
    CHECK(info.geometry == calibration_geometry(c));
    CHECK(info.mode == BackgroundMode::kLearned);
    CHECK(info.sweeps == 5);
    CHECK(info.learned == learned);
    CHECK(info.first_t_us == 123456789);
    CHECK(info.worst_excess == -3);
    CHECK(is_calibration_file(ByteSpan(b.data(), b.size())));
  }
}

TEST_CASE("calibration file: a file made for another geometry is refused, naming the field") {
  const Config c = odd_config();
  fill(&g_bg, 37, 23, 4);
  const auto b = encode(g_bg, info_for(c));
  struct Case {
    void (*edit)(Config&);
    const char* reason;
  };
  const Case cases[] = {
      {[](Config& x) { x.image.width = 38; }, "calibration file: made for another image.width"},
      {[](Config& x) { x.image.height = 160; }, "calibration file: made for another image.height"},
      {[](Config& x) { x.image.point_colour = 34; }, "calibration file: made for another image.point_colour"},
      {[](Config& x) { x.cr.x.max_mm = 3001; }, "calibration file: made for another cr_mm.x"},
      {[](Config& x) { x.cr.y.min_mm = 0; }, "calibration file: made for another cr_mm.y"},
      {[](Config& x) { x.cr.z.min_mm = -1500; }, "calibration file: made for another cr_mm.z"},
      {[](Config& x) { x.fov = {27000, 9000}; }, "calibration file: made for another fov_cdeg"},
      {[](Config& x) { x.pose.translation_mm[2] = 0; }, "calibration file: made for another pose.translation_mm"},
      {[](Config& x) { x.pose.rotation_cdeg[1] = 0; }, "calibration file: made for another pose.rotation_deg"},
  };
  for (const Case& k : cases) {
    Config other = c;
    k.edit(other);
    g_out.width = 0;
    CHECK(decode(b, other) == k.reason);
    CHECK_FALSE(g_out.valid());  // nothing loaded
  }
  // Detection settings and the lidar's address are not part of it.
  Config same = c;
  same.detect.threshold = 12;
  same.lidar.source_ip = 0;
  CHECK(decode(b, same) == "ok");
}

TEST_CASE("calibration file: every corruption is refused and named") {
  const Config c = odd_config();
  fill(&g_bg, 37, 23, 5);
  const auto good = encode(g_bg, info_for(c));
  for (std::size_t n = 0; n < good.size(); ++n) {
    std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    REQUIRE(decode(cut, c) != "ok");
  }
  CHECK(decode(std::vector<std::uint8_t>(good.begin(), good.begin() + 103), c) == "calibration file: truncated header");
  auto b = good;
  b[3] = 'C';  // a config blob is not a calibration
  CHECK(decode(b, c) == "calibration file: bad magic (not an lxguard calibration)");
  CHECK_FALSE(is_calibration_file(ByteSpan(b.data(), b.size())));
  b = good;
  b[4] = 4;
  CHECK(decode(b, c) == "calibration file: unsupported version");
  b[4] = 1;  // before the range gate: refused with what to do
  CHECK(decode(b, c) == "calibration file: version 1 (before the range gate) is no longer read: run lxguard calibrate again");
  b = good;
  b[6] = 92;
  CHECK(decode(b, c) == "calibration file: wrong header size for version 2 or 3");
  b = good;
  b.push_back(0);
  CHECK(decode(b, c) == "calibration file: length field disagrees with the file size");
  // Every single-bit flip after the header's first fields is caught by the CRC.
  b = good;
  for (std::size_t i = 12; i < b.size(); i += 7) {
    b[i] = static_cast<std::uint8_t>(b[i] ^ (1u << (i % 8)));
    REQUIRE(decode(b, c) == "calibration file: bad CRC (corrupted)");
    b[i] = good[i];
  }
  // A correct CRC over bad contents.
  const Edit edits[] = {
      {78, 1, "calibration file: reserved bytes not zero"},
      {90, 1, "calibration file: reserved bytes not zero"},
      {77, 3, "calibration file: reserved bytes not zero"},
      {77, 0, "calibration file: learned flag disagrees with the tolerances"},
      {17, 2, "calibration file: unknown mode"},
      {12, 0, "calibration file: image size outside 1..256 x 1..256"},
      {12, 36, "calibration file: length does not match the image size"},
      {97, 1, "calibration file: reserved bytes not zero"},
      {92, 1, "calibration file: range gate is not 16 lasers x 1800 bins"},
      {94, 1, "calibration file: range gate fields set without a range gate"},
      {96, 1, "calibration file: range gate fields set without a range gate"},
      {98, 1, "calibration file: range gate fields set without a range gate"},
  };
  for (const Edit& e : edits) {
    b = good;
    b[e.offset] = e.value;
    fix_crc(b);
    CHECK(decode(b, c) == e.reason);
  }
}

TEST_CASE("calibration file: encode refuses an unset model, a size mismatch, a small buffer") {
  const Config c = odd_config();
  std::vector<std::uint8_t> b(calibration_file_bytes(37, 23));
  static Background unset;
  CHECK(encode_calibration_file(unset, info_for(c), MutableByteSpan(b.data(), b.size())).status().code() ==
        StatusCode::kInvalidArgument);
  fill(&g_bg, 36, 23, 6);
  CHECK(encode_calibration_file(g_bg, info_for(c), MutableByteSpan(b.data(), b.size())).status().code() ==
        StatusCode::kInvalidArgument);
  fill(&g_bg, 37, 23, 6);
  CHECK(encode_calibration_file(g_bg, info_for(c), MutableByteSpan(b.data(), b.size() - 1)).status().code() ==
        StatusCode::kResourceExhausted);
}

namespace {

// A gate table with a pattern: cells with and without a static range.
void fill_gate(RangeGate* gate, std::uint16_t margin_mm, unsigned seed) {
  static std::uint16_t table[kRangeGateCells];
  std::mt19937 rng(seed);
  for (auto& v : table) v = rng() % 3 == 0 ? 0 : static_cast<std::uint16_t>(250 + rng() % 40000);
  REQUIRE(gate->set(Span<const std::uint16_t>(table, kRangeGateCells), margin_mm).is_ok());
  static std::uint8_t unsteady[kRangeGateCells];
  for (auto& v : unsteady) v = rng() % 5 == 0 ? static_cast<std::uint8_t>(1 + rng() % 255) : 0;
  REQUIRE(gate->set_unsteady(ByteSpan(unsteady, kRangeGateCells)).is_ok());
}

RangeGate g_gate, g_gate_out;

}  // namespace

TEST_CASE("calibration file: carries the range gate, its margin and sweeps, under the CRC") {
  const Config c = odd_config();
  fill(&g_bg, 37, 23, 8);
  fill_gate(&g_gate, 350, 9);
  CalibrationFileInfo info = info_for(c);
  info.range_min_sweeps = 2;
  info.range_gate_sweeps = 5;
  info.range_margin_mm = 999;  // the gate's own margin is written
  std::vector<std::uint8_t> b(calibration_file_bytes(37, 23, true));
  REQUIRE(b.size() == 104 + 3 * 37 * 23 + 3 * 28800);
  auto n = encode_calibration_file(g_bg, info, MutableByteSpan(b.data(), b.size()), &g_gate);
  REQUIRE(n.is_ok());
  REQUIRE(*n == b.size());
  CHECK(load_le16(b.data() + 92) == 28800);
  CHECK(load_le16(b.data() + 94) == 350);
  CHECK(b[96] == 2);
  CHECK(b[97] == 0);
  CHECK(load_le16(b.data() + 98) == 5);
  const std::size_t table_at = 100 + 3 * 37 * 23;
  for (std::size_t i = 0; i < kRangeGateCells; i += 997) CHECK(load_le16(b.data() + table_at + 2 * i) == g_gate.table()[i]);

  CalibrationFileInfo got;
  REQUIRE(decode_calibration_file(ByteSpan(b.data(), b.size()), calibration_geometry(c), &g_out, &got, &g_gate_out)
              .reason() == std::string("ok"));
  CHECK(got.range_gate);
  CHECK(got.range_margin_mm == 350);
  CHECK(got.range_min_sweeps == 2);
  CHECK(got.range_gate_sweeps == 5);
  CHECK(got.range_static_cells == g_gate.static_cells());
  REQUIRE(g_gate_out.valid());
  CHECK(g_gate_out.margin_mm() == 350);
  CHECK(std::memcmp(g_gate_out.table().data(), g_gate.table().data(), 2 * kRangeGateCells) == 0);
  REQUIRE(g_gate.unsteady_cells() > 0);
  CHECK(g_gate_out.unsteady_cells() == g_gate.unsteady_cells());
  CHECK(std::memcmp(g_gate_out.unsteady().data(), g_gate.unsteady().data(), kRangeGateCells) == 0);
  CHECK(std::memcmp(b.data() + table_at + 2 * kRangeGateCells, g_gate.unsteady().data(), kRangeGateCells) == 0);
  // Version 2 (no unsteady table) is still read: the same gate, every cell steady.
  {
    std::vector<std::uint8_t> v2(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(table_at + 2 * kRangeGateCells));
    v2.resize(v2.size() + 4);
    v2[4] = 2;
    store_le32(v2.data() + 8, static_cast<std::uint32_t>(v2.size()));
    fix_crc(v2);
    REQUIRE(decode_calibration_file(ByteSpan(v2.data(), v2.size()), calibration_geometry(c), &g_out, &got, &g_gate_out)
                .reason() == std::string("ok"));
    CHECK(std::memcmp(g_gate_out.table().data(), g_gate.table().data(), 2 * kRangeGateCells) == 0);
    CHECK(g_gate_out.unsteady_cells() == 0);
  }
  // A reader that takes no gate refuses a file that has one (the band was learned behind it).
  CHECK(decode(b, c) == "calibration file: holds a range gate and the reader takes none");
  // A file without a gate clears the reader's gate.
  fill(&g_bg, 37, 23, 8);
  const auto plain = encode(g_bg, info_for(c));
  REQUIRE(decode_calibration_file(ByteSpan(plain.data(), plain.size()), calibration_geometry(c), &g_out, &got,
                                  &g_gate_out).is_ok());
  CHECK_FALSE(g_gate_out.valid());
  CHECK_FALSE(got.range_gate);

  // The table is under the CRC; bad gate fields are refused by name.
  auto e = b;
  e[table_at + 11] ^= 0x10;
  CHECK(decode_calibration_file(ByteSpan(e.data(), e.size()), calibration_geometry(c), &g_out, &got, &g_gate_out)
            .reason() == std::string("calibration file: bad CRC (corrupted)"));
  const Edit edits[] = {
      {96, 0, "calibration file: range gate margin or sweeps out of range"},
      {96, 6, "calibration file: range gate margin or sweeps out of range"},  // min_sweeps > sweeps
      {95, 0x20, "calibration file: range gate margin or sweeps out of range"},  // margin 8542 mm
      {17, 0, "calibration file: a range gate with a golden background"},
  };
  for (const Edit& ed : edits) {
    e = b;
    e[ed.offset] = ed.value;
    fix_crc(e);
    CHECK(decode_calibration_file(ByteSpan(e.data(), e.size()), calibration_geometry(c), &g_out, &got, &g_gate_out)
              .reason() == std::string(ed.reason));
  }
}
