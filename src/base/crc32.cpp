#include "lxguard/base/crc32.h"

#include <array>

namespace lxg {
namespace {

// One table entry per byte value, built at compile time (1 KiB of .rodata): a byte per lookup
// instead of eight shift-and-xor steps.
constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr std::array<std::uint32_t, 256> kTable = make_table();

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, ByteSpan data) {
  // The pre- and post-inversion are folded into each call, so partial results chain directly.
  std::uint32_t c = ~crc;
  for (std::uint8_t b : data) c = kTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  return ~c;
}

}  // namespace lxg
