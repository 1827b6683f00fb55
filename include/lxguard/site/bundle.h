// The site bundle: everything a node needs to watch one crossing, in one file bound to the
// firmware image it goes with: the config blob (config.h), the calibration file (calib_file.h,
// optional: without one the node learns the model on site) and the node key (message.h:
// HMAC-SHA256, kMinKeyBytes..kMaxBundleKeyBytes). `lxguard bundle` writes it on the host; the
// firmware finds it at a fixed place (hal/image.h: the bundle slot, image base + 4 MiB on both
// boards) and refuses to monitor with a bad or missing one, saying why on the console and, when
// the bundle's identity (header and key) is intact, in its heartbeat (FaultCode::kBundle).
//
// Bound to the image: the bundle carries the SHA-256 of the image's read-only part (code and
// constants, image_bound_part()) and the board's name; a bundle for another build or another
// board is refused, naming which. So a config made for one firmware version can never be read
// by another that lays out its settings differently, and a rebuilt image needs a new bundle.
//
// Format, version 1. Little-endian, no padding, byte offsets:
//
// | offset | size | field                                                              |
// |--------|------|--------------------------------------------------------------------|
// | 0      | 4    | magic "LXGS" (4C 58 47 53)                                         |
// | 4      | 2    | version = 1                                                        |
// | 6      | 2    | header bytes = 96 (offset of the key)                              |
// | 8      | 4    | total length = 96 + K + C + M                                      |
// | 12     | 4    | node id, 1.. (the config's node.id must equal it)                  |
// | 16     | 2    | key bytes K, kMinKeyBytes..kMaxBundleKeyBytes                      |
// | 18     | 2    | reserved, 0                                                        |
// | 20     | 4    | config blob bytes C (kConfigBlobBytes)                             |
// | 24     | 4    | calibration file bytes M (0: none, the node calibrates on site)    |
// | 28     | 16   | board name, 1..15 characters, NUL-padded ("sama5d3", "zynq-qemu")  |
// | 44     | 32   | SHA-256 of the firmware image's bound part                         |
// | 76     | 4    | CRC-32 (crc32.h) of the key                                        |
// | 80     | 4    | CRC-32 of the config blob                                          |
// | 84     | 4    | CRC-32 of the calibration file (0 when M = 0)                      |
// | 88     | 4    | reserved, 0                                                        |
// | 92     | 4    | CRC-32 of bytes 0..91 (the header)                                 |
// | 96     | K    | node key                                                           |
// | 96 + K | C    | config blob (its own magic, version and CRC)                       |
// | ...    | M    | calibration file (its own magic, version and CRC)                  |
//
// Each part has its own CRC so that a corrupted calibration still leaves the node able to say
// so under its own key: the header and the key alone make its identity. The CRCs guard against
// storage corruption, not against an attacker: whoever can write the card can also replace the
// firmware.
//
// The firmware image's identity (image_bound_part): every image starts with its vector table
// (32 bytes), then the magic "LXGI" and a u32 with the length of its read-only part from the
// image's first byte (linker/armv7a-sections.ld: text, rodata, unwind tables, init_array); .data
// is left out because the firmware changes it before it checks the bundle.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/link/crypto.h"

namespace lxg {

inline constexpr std::uint8_t kBundleMagic[4] = {'L', 'X', 'G', 'S'};
inline constexpr std::uint16_t kBundleVersion = 1;
inline constexpr std::size_t kBundleHeaderBytes = 96;
inline constexpr std::size_t kMaxBundleKeyBytes = 64;
inline constexpr std::size_t kBundleBoardBytes = 16;

// The fixed place of the bundle on both boards: image base + 4 MiB, at most 1 MiB (the largest
// calibration file, 256 x 256 with a range gate, is 254 KB). On the SAMA5D3 the card file holds
// the image padded to this offset, then the bundle (bundle_card_bytes); under QEMU the bundle is
// loaded there with `-device loader`.
inline constexpr std::uint32_t kBundleSlotOffset = 4u << 20;
inline constexpr std::uint32_t kBundleSlotBytes = 1u << 20;

// Where the image's identity sits (see the header comment).
inline constexpr std::uint8_t kImageMagic[4] = {'L', 'X', 'G', 'I'};
inline constexpr std::size_t kImageMagicOffset = 32;

constexpr std::size_t bundle_bytes(std::size_t key, std::size_t config, std::size_t calibration) {
  return kBundleHeaderBytes + key + config + calibration;
}

// What a bundle is made of, and what the node reads out of one (spans into the bundle's bytes).
struct BundleParts {
  std::uint32_t node_id = 0;
  char board[kBundleBoardBytes + 1] = {};  // NUL-terminated
  Sha256Digest image_sha256{};
  ByteSpan key;
  ByteSpan config_blob;
  ByteSpan calibration;  // empty: no model, the node calibrates on site
};

// Writes a bundle; returns its size. Refuses node id 0, a key outside
// kMinKeyBytes..kMaxBundleKeyBytes, an empty config blob, a board name not 1..15 characters, a
// bundle larger than kBundleSlotBytes, and an `out` too small (bundle_bytes() is enough). The
// parts are not decoded here (the host tool validated them; the node checks them again).
Result<std::size_t> encode_bundle(const BundleParts& parts, MutableByteSpan out);

// The verdict on the bytes of a bundle slot, in two steps:
//   identity  ok when the header (magic, version, lengths, reserved bytes, CRC) and the key
//             (length, CRC) are intact: the node can sign heartbeats as `parts.node_id`;
//   status    ok when, besides, the config and calibration parts are intact and the bundle is
//             bound to this image and this board. The reason names the first thing wrong.
// When identity fails, status carries the same reason. `parts` is filled as far as it could be
// trusted (key and node id only with identity ok). Nothing here decodes the config blob or the
// calibration file: their own decoders do (the node, then the Pipeline).
struct BundleCheck {
  Status identity;
  Status status;
};
BundleCheck check_bundle(ByteSpan bytes, ByteSpan image_bound_part, const char* board, BundleParts* parts);

// The bound part of a firmware image (its first bytes as loaded: firmware.bin, or the image in
// memory): the magic at kImageMagicOffset and the length after it, which must lie within the
// bytes given. kMalformed names what is wrong.
Result<ByteSpan> image_bound_part(ByteSpan image);

// The SAMA5D3's card file: the firmware image, zeros up to kBundleSlotOffset, then the bundle.
// Returns its size; kInvalidArgument when the image does not end before the slot or the bundle
// does not fit it, kResourceExhausted when `out` is smaller than kBundleSlotOffset + bundle.
Result<std::size_t> bundle_card(ByteSpan firmware_bin, ByteSpan bundle, MutableByteSpan out);

}  // namespace lxg
