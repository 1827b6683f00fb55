// CRC-32 as in IEEE 802.3, zlib and PNG ("CRC-32/ISO-HDLC"): polynomial 0x04C11DB7 processed
// reflected (0xEDB88320), initial value 0xFFFFFFFF, final XOR 0xFFFFFFFF. check("123456789") =
// 0xCBF43926. Guards the firmware config blob against storage corruption; it is not a MAC.
#pragma once

#include <cstdint>

#include "lxguard/base/span.h"

namespace lxg {

inline constexpr std::uint32_t kCrc32Initial = 0;

// Streaming: crc = crc32_update(crc, part) over the parts, starting from kCrc32Initial; the
// result after the last part is the CRC of their concatenation (no separate finalisation).
std::uint32_t crc32_update(std::uint32_t crc, ByteSpan data);
inline std::uint32_t crc32(ByteSpan data) { return crc32_update(kCrc32Initial, data); }

}  // namespace lxg
