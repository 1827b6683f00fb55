#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>

#include "lxguard/base/fixed.h"

using namespace lxg;

TEST_CASE("fixed: round_shift rounds half up, like OpenCV's (v + 32768) >> 16") {
  CHECK(round_shift(std::int32_t{32767}, 16) == 0);
  CHECK(round_shift(std::int32_t{32768}, 16) == 1);
  CHECK(round_shift(std::int32_t{98303}, 16) == 1);
  CHECK(round_shift(std::int32_t{98304}, 16) == 2);
  CHECK(round_shift(std::int32_t{-3}, 1) == -1);  // -1.5 -> -1 (half up)
  CHECK(round_shift(std::int32_t{5}, 0) == 5);
  CHECK(round_shift_u(0xFFFFFFFFu, 16) == 65536u);  // no overflow in the addition
  for (std::int32_t v = -100000; v <= 100000; v += 7) {
    CHECK(round_shift(v, 8) == static_cast<std::int32_t>(std::floor(v / 256.0 + 0.5)));
  }
}

TEST_CASE("fixed: round_shift_symmetric treats x and -x alike") {
  for (std::int64_t v = 0; v < 5000; v += 3) {
    CHECK(round_shift_symmetric(-v, 6) == -round_shift_symmetric(v, 6));
  }
  CHECK(round_shift_symmetric(32, 6) == 1);
  CHECK(round_shift_symmetric(-32, 6) == -1);
}

TEST_CASE("fixed: saturation") {
  CHECK(saturate_cast<std::uint8_t>(300) == 255);
  CHECK(saturate_cast<std::uint8_t>(-5) == 0);
  CHECK(saturate_cast<std::uint8_t>(77) == 77);
  CHECK(saturate_cast<std::int16_t>(40000) == 32767);
  CHECK(saturate_cast<std::int16_t>(-40000) == -32768);
  CHECK(saturate_cast<std::int32_t>(std::int64_t{1} << 40) == INT32_MAX);
  CHECK(sat_add_u8(200, 100) == 255);
  CHECK(sat_add_u8(34, 34) == 68);
  CHECK(mul_q15(-32768, -32768) == 32767);  // the single overflow case saturates
  CHECK(mul_q15(16384, 16384) == 8192);      // 0.5 x 0.5 = 0.25
}

TEST_CASE("fixed: little- and big-endian loads and stores round-trip") {
  std::uint8_t b[4] = {0x9b, 0x6b, 0xea, 0x9e};
  CHECK(load_le32(b) == 0x9eea6b9bu);
  CHECK(load_le16(b) == 0x6b9b);
  CHECK(load_be16(b) == 0x9b6b);
  CHECK(load_be32(b) == 0x9b6bea9eu);
  std::uint8_t o[4] = {};
  store_le32(o, 0x01020304u);
  CHECK(o[0] == 4);
  CHECK(o[3] == 1);
  store_be32(o, 0x01020304u);
  CHECK(o[0] == 1);
  CHECK(load_be32(o) == 0x01020304u);
  store_le16(o, 0xBEEF);
  CHECK(load_le16(o) == 0xBEEF);
  store_be16(o, 0xBEEF);
  CHECK(load_be16(o) == 0xBEEF);
  // Bytes above 127 must not sign-extend (char is unsigned on ARM, signed on x86).
  const std::uint8_t hi[2] = {0xFF, 0x80};
  CHECK(load_le16(hi) == 0x80FF);
}
