// CRC-32 against published check values and zlib's results, and against a bit-at-a-time
// reference written here from the definition.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>

#include "lxguard/base/crc32.h"

namespace {
lxg::ByteSpan bytes(const std::string& s) {
  return lxg::ByteSpan(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}
// The definition, one bit at a time, MSB-first polynomial 0x04C11DB7 on bit-reversed bytes, so
// it shares no shortcut with the table version.
std::uint32_t reflect(std::uint32_t v, int bits) {
  std::uint32_t r = 0;
  for (int i = 0; i < bits; ++i) r |= ((v >> i) & 1u) << (bits - 1 - i);
  return r;
}
std::uint32_t crc_reference(const std::uint8_t* p, std::size_t n) {
  std::uint32_t reg = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    reg ^= reflect(p[i], 8) << 24;
    for (int k = 0; k < 8; ++k) reg = (reg & 0x80000000u) ? (reg << 1) ^ 0x04C11DB7u : reg << 1;
  }
  return reflect(reg, 32) ^ 0xFFFFFFFFu;
}
}  // namespace

TEST_CASE("crc32: check values (CRC-32/ISO-HDLC, the same numbers zlib gives)") {
  CHECK(lxg::crc32(bytes("")) == 0x00000000u);
  CHECK(lxg::crc32(bytes("a")) == 0xE8B7BE43u);
  CHECK(lxg::crc32(bytes("123456789")) == 0xCBF43926u);
  CHECK(lxg::crc32(bytes("The quick brown fox jumps over the lazy dog")) == 0x414FA339u);
  std::uint8_t all[256];
  for (int i = 0; i < 256; ++i) all[i] = static_cast<std::uint8_t>(i);
  CHECK(lxg::crc32(lxg::ByteSpan(all, 256)) == 0x29058C73u);
  std::uint8_t zeros[32] = {}, ones[32];
  std::memset(ones, 0xFF, sizeof(ones));
  CHECK(lxg::crc32(lxg::ByteSpan(zeros, 32)) == 0x190A55ADu);
  CHECK(lxg::crc32(lxg::ByteSpan(ones, 32)) == 0xFF6CAB0Bu);
}

TEST_CASE("crc32: equals the bitwise reference and chains across pieces") {
  std::uint8_t buf[300];
  std::uint32_t x = 12345;
  for (auto& b : buf) {
    x = x * 1103515245u + 12345u;
    b = static_cast<std::uint8_t>(x >> 16);
  }
  for (std::size_t n = 0; n <= sizeof(buf); n += 3) {
    const std::uint32_t want = crc_reference(buf, n);
    REQUIRE(lxg::crc32(lxg::ByteSpan(buf, n)) == want);
    const std::size_t cut = n / 3;
    const std::uint32_t part = lxg::crc32_update(lxg::kCrc32Initial, lxg::ByteSpan(buf, cut));
    REQUIRE(lxg::crc32_update(part, lxg::ByteSpan(buf + cut, n - cut)) == want);
  }
}

TEST_CASE("crc32: every single-bit error in a blob-sized buffer changes the CRC") {
  std::uint8_t buf[128];
  for (std::size_t i = 0; i < sizeof(buf); ++i) buf[i] = static_cast<std::uint8_t>(i * 31 + 7);
  const std::uint32_t good = lxg::crc32(lxg::ByteSpan(buf, sizeof(buf)));
  for (std::size_t i = 0; i < sizeof(buf); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      buf[i] = static_cast<std::uint8_t>(buf[i] ^ (1u << bit));
      REQUIRE(lxg::crc32(lxg::ByteSpan(buf, sizeof(buf))) != good);
      buf[i] = static_cast<std::uint8_t>(buf[i] ^ (1u << bit));
    }
  }
}
