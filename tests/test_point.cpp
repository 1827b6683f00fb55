// point: the firmware's packed point (CompactPoint) holds every value a VLP-16 return inside a
// 16-bit crop can take, field by field, as the host's wide point does; make_compact_point (the
// sweep's one store) equals the fields set one by one.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "lxguard/base/point.h"
#include "lxguard/ingest/sweep.h"
#include "tests/support/lidar_test_data.h"

namespace {

lxg::CompactPoint packed(std::int16_t x, std::int16_t y, std::int16_t z, std::uint16_t az, std::uint32_t raw,
                         std::uint32_t laser, std::uint8_t refl, lxg::ReturnKind kind) {
  lxg::CompactPoint p;  // written as sweep.cpp store_point writes it
  p.x_mm = x;
  p.y_mm = y;
  p.z_mm = z;
  p.distance_mm = (2u * raw) & 0x3FFFFu;
  p.azimuth_cdeg = az;
  p.laser = static_cast<std::uint8_t>(laser & 15u);
  p.reflectivity = refl;
  p.return_kind = kind;
  // The sweep stores through make_compact_point: the same point, byte for byte.
  const lxg::CompactPoint made = lxg::make_compact_point(x, y, z, az, (2u * raw) & 0x3FFFFu, laser & 15u, kind, refl);
  if (std::memcmp(&made, &p, sizeof p) != 0) FAIL("make_compact_point differs from the fields set one by one");
  return p;
}

}  // namespace

TEST_CASE("point: the packed point is 12 bytes and holds every field's range") {
  STATIC_REQUIRE(sizeof(lxg::CompactPoint) == 12);
  CHECK(lxg::kCompactPointMaxDistanceMm >= 2u * 65535u);  // the VLP-16's farthest return
  const lxg::ReturnKind kinds[] = {lxg::ReturnKind::kStrongest, lxg::ReturnKind::kLast, lxg::ReturnKind::kSecond,
                                   lxg::ReturnKind::kLastAndStrongest};
  const std::uint32_t raws[] = {0u, 1u, 250u, 32767u, 32768u, 65534u, 65535u};
  const std::int16_t coords[] = {-32767, -1, 0, 1, 32767};
  for (std::uint32_t laser = 0; laser < 16; ++laser)
    for (const lxg::ReturnKind kind : kinds)
      for (const std::uint32_t raw : raws)
        for (const std::int16_t c : coords) {
          const auto refl = static_cast<std::uint8_t>(laser * 17u);
          const auto az = static_cast<std::uint16_t>(raw % 36000u);
          const lxg::CompactPoint p = packed(c, static_cast<std::int16_t>(-c), c, az, raw, laser, refl, kind);
          INFO("laser " << laser << " raw " << raw << " coord " << c);
          CHECK(p.x_mm == c);
          CHECK(p.y_mm == -c);
          CHECK(p.z_mm == c);
          CHECK(p.azimuth_cdeg == az);
          CHECK(p.distance_mm == 2u * raw);
          CHECK(p.laser == laser);
          CHECK(p.reflectivity == refl);
          CHECK(p.return_kind == kind);
        }
}

TEST_CASE("point: packed fields do not disturb their neighbours in the word") {
  // Every field at its maximum, then each set to 0 in turn: the others keep their values.
  const lxg::CompactPoint all = packed(32767, 32767, 32767, 35999, 65535, 15, 255, lxg::ReturnKind::kLastAndStrongest);
  lxg::CompactPoint p = all;
  p.distance_mm = 0;
  CHECK(p.laser == 15u);
  CHECK(p.return_kind == lxg::ReturnKind::kLastAndStrongest);
  CHECK(p.reflectivity == 255);
  CHECK(p.azimuth_cdeg == 35999);
  p = all;
  p.laser = 0;
  CHECK(p.distance_mm == 131070u);
  CHECK(p.return_kind == lxg::ReturnKind::kLastAndStrongest);
  p = all;
  p.return_kind = lxg::ReturnKind::kStrongest;
  CHECK(p.distance_mm == 131070u);
  CHECK(p.laser == 15u);
  CHECK(p.reflectivity == 255);
  // No padding: two points built alike compare equal bytewise (the sweep tests compare frames so).
  const lxg::CompactPoint q = packed(32767, 32767, 32767, 35999, 65535, 15, 255, lxg::ReturnKind::kLastAndStrongest);
  CHECK(std::memcmp(&all, &q, sizeof q) == 0);
}

TEST_CASE("point: every return of the real captures inside a 16-bit crop survives packing") {
  // The host's sweep (wide points) over the whole turn, cropped to what 16-bit coordinates hold
  // (the firmware refuses a larger CR): each point packed as the firmware's sweep stores it reads
  // back field for field.
  struct Storage {
    lxg::Sweep sweep;
    lxg::Point buffer[lxg::kMaxFramePoints];
  };
  auto st = std::make_unique<Storage>();
  lxg::SweepConfig cfg;
  cfg.fov = lxg::FovWindow::full();
  const std::int32_t m = 32767;
  cfg.crop = lxg::CropBox{-m, m, -m, m, -m, m};
  for (const std::string& path : {lxgtest::kVeloview, lxgtest::kNebula, lxgtest::kGoPcap, lxgtest::kMrpt}) {
    REQUIRE(st->sweep.configure(cfg, lxg::Span<lxg::Point>(st->buffer, lxg::kMaxFramePoints)));
    std::size_t points = 0;
    bool dual_seen = false;
    const auto check = [&](const lxg::Frame* f) {
      if (f == nullptr) return;
      for (const lxg::Point& w : f->points) {
        const lxg::CompactPoint p = packed(static_cast<std::int16_t>(w.x_mm), static_cast<std::int16_t>(w.y_mm),
                                           static_cast<std::int16_t>(w.z_mm), w.azimuth_cdeg, w.distance_mm / 2u,
                                           w.laser, w.reflectivity, w.return_kind);
        const bool same = p.x_mm == w.x_mm && p.y_mm == w.y_mm && p.z_mm == w.z_mm && p.azimuth_cdeg == w.azimuth_cdeg &&
                          p.distance_mm == w.distance_mm && p.laser == w.laser && p.reflectivity == w.reflectivity &&
                          p.return_kind == w.return_kind;
        if (!same) FAIL(path << ": point " << points << " does not survive packing");
        if (w.return_kind != lxg::ReturnKind::kStrongest) dual_seen = true;
        ++points;
      }
    };
    for (const auto& d : lxgtest::datagrams(path))
      if (d.kind == lxg::PayloadKind::kData) check(st->sweep.feed(lxg::ByteSpan(d.payload.data(), d.payload.size())).frame);
    check(st->sweep.flush());
    INFO(path);
    CHECK(points > 10000);
    if (path == lxgtest::kNebula) CHECK(dual_seen);  // dual return: the kinds past 0 too
  }
}
