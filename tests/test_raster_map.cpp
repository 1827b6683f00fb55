#include <catch2/catch.hpp>

#include <cmath>

#include "lxguard/image/raster_map.h"

using namespace lxg;

TEST_CASE("raster_map: corners, edges and outside points") {
  RasterMap m;  // the paper's CR: x -12.5..12.5 m, z -1.7..2.3 m, 160 x 160
  Pixel p{};
  REQUIRE(map_point(m, -12500, 2300, &p));
  CHECK(p.col == 0);
  CHECK(p.row == 0);  // highest z is row 0
  REQUIRE(map_point(m, 12500, -1700, &p));
  CHECK(p.col == 159);  // x == x_max stays inside
  CHECK(p.row == 159);
  REQUIRE(map_point(m, 0, 300, &p));
  CHECK(p.col == 80);
  CHECK(p.row == 80);
  CHECK_FALSE(map_point(m, 12501, 0, &p));
  CHECK_FALSE(map_point(m, 0, -1701, &p));
  RasterMap bad = m;
  bad.width = 0;
  CHECK_FALSE(map_point(bad, 0, 0, &p));
}

TEST_CASE("raster_map: agrees with floor of the real-valued mapping everywhere") {
  RasterMap m{-12500, 12500, -1700, 2300, 173, 151};
  Pixel p{};
  for (int x = -12500; x <= 12500; x += 37) {
    for (int z = -1700; z <= 2300; z += 53) {
      REQUIRE(map_point(m, x, z, &p));
      double c = std::floor((x + 12500.0) * 173 / 25000.0);
      double r = std::floor((2300.0 - z) * 151 / 4000.0);
      CHECK(p.col == static_cast<int>(std::min(c, 172.0)));
      CHECK(p.row == static_cast<int>(std::min(r, 150.0)));
    }
  }
}
