// ByteWriter / ByteReader: little-endian order, and the latching refusal at the end of the buffer.
#include <catch2/catch.hpp>

#include "lxguard/base/byte_io.h"

TEST_CASE("byte_io: little-endian round trip of every width") {
  std::uint8_t buf[19] = {};
  lxg::ByteWriter w(lxg::MutableByteSpan(buf, sizeof(buf)));
  w.u8(0xA1);
  w.u16(0xB2C3);
  w.u32(0xD4E5F607u);
  w.u64(0x0102030405060708ull);
  w.i32(-2);
  REQUIRE(w.ok());
  CHECK(w.size() == 19);
  const std::uint8_t want[19] = {0xA1, 0xC3, 0xB2, 0x07, 0xF6, 0xE5, 0xD4, 0x08, 0x07, 0x06,
                                 0x05, 0x04, 0x03, 0x02, 0x01, 0xFE, 0xFF, 0xFF, 0xFF};
  for (int i = 0; i < 19; ++i) CHECK(buf[i] == want[i]);
  lxg::ByteReader r(lxg::ByteSpan(buf, sizeof(buf)));
  CHECK(r.u8() == 0xA1);
  CHECK(r.u16() == 0xB2C3);
  CHECK(r.u32() == 0xD4E5F607u);
  CHECK(r.u64() == 0x0102030405060708ull);
  CHECK(r.i32() == -2);
  CHECK(r.ok());
  CHECK(r.remaining() == 0);
}

TEST_CASE("byte_io: past the end nothing is written, zeros are read, and the failure latches") {
  std::uint8_t buf[5] = {9, 9, 9, 9, 9};
  lxg::ByteWriter w(lxg::MutableByteSpan(buf, 3));
  w.u16(0x1111);
  w.u16(0x2222);  // needs bytes 2..3 of a 3-byte view: refused
  w.u8(0x33);     // would fit, but the writer already failed
  CHECK_FALSE(w.ok());
  CHECK(w.size() == 2);
  CHECK(buf[2] == 9);
  lxg::ByteReader r(lxg::ByteSpan(buf, 3));
  CHECK(r.u16() == 0x1111);
  CHECK(r.u32() == 0);
  CHECK(r.u8() == 0);
  CHECK_FALSE(r.ok());
  CHECK(r.position() == 2);
}
