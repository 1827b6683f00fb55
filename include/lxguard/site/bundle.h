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
// Format, version 2 (version 1, without key ids, the next key and the Wi-Fi settings, is
// refused as "unsupported version": make it again with this release's `lxguard bundle`).
// Little-endian, no padding, byte offsets:
//
// | offset | size | field                                                              |
// |--------|------|--------------------------------------------------------------------|
// | 0      | 4    | magic "LXGS" (4C 58 47 53)                                         |
// | 4      | 2    | version = 2                                                        |
// | 6      | 2    | header bytes = 256 (offset of the key)                             |
// | 8      | 4    | total length = 256 + K + N + C + M                                 |
// | 12     | 4    | node id, 1.. (the config's node.id must equal it)                  |
// | 16     | 2    | key bytes K, kMinKeyBytes..kMaxBundleKeyBytes                      |
// | 18     | 2    | key id: the id every session frame under this key names (session.h) |
// | 20     | 4    | config blob bytes C (kConfigBlobBytes)                             |
// | 24     | 4    | calibration file bytes M (0: none, the node calibrates on site)    |
// | 28     | 16   | board name, 1..15 characters, NUL-padded ("sama5d3", "zynq-qemu")  |
// | 44     | 32   | SHA-256 of the firmware image's bound part                         |
// | 76     | 4    | CRC-32 (crc32.h) of the key                                        |
// | 80     | 4    | CRC-32 of the config blob                                          |
// | 84     | 4    | CRC-32 of the calibration file (0 when M = 0)                      |
// | 88     | 2    | next key bytes N: 0 (none) or kMinKeyBytes..kMaxBundleKeyBytes     |
// | 90     | 2    | next key id (0 when N = 0; else not the key id)                    |
// | 92     | 4    | CRC-32 of the next key (0 when N = 0)                              |
// | 96     | 32   | wifi.ssid, NUL-padded: 1..32 bytes, no control characters; all     |
// |        |      | zero: the bundle has no Wi-Fi uplink (the node reports uplink_down) |
// | 128    | 64   | wifi.passphrase, NUL-padded: empty (an open network), 8..63        |
// |        |      | printable ASCII (WPA2), or 64 hex digits (a raw PSK)               |
// | 192    | 2    | wifi.local_port: the node's UDP port for the train's datagrams,    |
// |        |      | 1..65535 (0 without an SSID)                                       |
// | 194    | 2    | train port: the config's uplink.port (0 without an SSID)           |
// | 196    | 4    | train IPv4 address: the config's uplink.dest_ip (0 without an SSID)|
// | 200    | 52   | reserved, 0                                                        |
// | 252    | 4    | CRC-32 of bytes 0..251 (the header)                                |
// | 256    | K    | node key                                                           |
// | 256 + K| N    | next key                                                           |
// | ...    | C    | config blob (its own magic, version and CRC)                       |
// | ...    | M    | calibration file (its own magic, version and CRC)                  |
//
// The Wi-Fi credentials live here, beside the key, because they are as secret. The train's
// address and port are the config's uplink.dest_ip and uplink.port (config.h), copied into the
// header by `lxguard bundle` so that a node whose config blob is corrupted can still reach the
// train and say so; the node refuses a bundle where the two disagree (a config fault).
//
// Keys and rotation (session.h): the node holds the key and, when the bundle carries one, the
// next key; it answers a train's challenge under either, so a train that already switched to the
// next key and one that has not both open sessions. Rolling a key out: bundles with
// (key A, next B) on the nodes, then B on the trains, then bundles with (key B) alone, then A
// retired at the trains; the overlap is the time between the first and the last step.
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
inline constexpr std::uint16_t kBundleVersion = 2;
inline constexpr std::size_t kBundleHeaderBytes = 256;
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

inline constexpr std::size_t kBundleSsidBytes = 32;
inline constexpr std::size_t kBundlePassphraseBytes = 64;

constexpr std::size_t bundle_bytes(std::size_t key, std::size_t config, std::size_t calibration,
                                   std::size_t next_key = 0) {
  return kBundleHeaderBytes + key + next_key + config + calibration;
}

// The Wi-Fi uplink's settings of a bundle. NUL-terminated; an empty SSID: no Wi-Fi uplink.
struct BundleWifi {
  char ssid[kBundleSsidBytes + 1] = {};
  char passphrase[kBundlePassphraseBytes + 1] = {};
  std::uint16_t local_port = 0;
  std::uint32_t train_ip = 0;  // host order
  std::uint16_t train_port = 0;
};
// The rules of the header table above; the reason names the field ("bundle: wifi.ssid: ...").
// lxguard bundle and the node (check_bundle) apply the same ones.
Status validate_wifi(const BundleWifi& wifi);

// What a bundle is made of, and what the node reads out of one (spans into the bundle's bytes).
struct BundleParts {
  std::uint32_t node_id = 0;
  char board[kBundleBoardBytes + 1] = {};  // NUL-terminated
  Sha256Digest image_sha256{};
  ByteSpan key;
  std::uint16_t key_id = 1;
  ByteSpan next_key;              // empty: none
  std::uint16_t next_key_id = 0;  // with a next key: not key_id
  BundleWifi wifi;
  ByteSpan config_blob;
  ByteSpan calibration;  // empty: no model, the node calibrates on site
};

// Writes a bundle; returns its size. Refuses node id 0, a key (or a next key) outside
// kMinKeyBytes..kMaxBundleKeyBytes, a next key under the key's id, Wi-Fi settings that break
// validate_wifi, an empty config blob, a board name not 1..15 characters, a
// bundle larger than kBundleSlotBytes, and an `out` too small (bundle_bytes() is enough). The
// parts are not decoded here (the host tool validated them; the node checks them again).
Result<std::size_t> encode_bundle(const BundleParts& parts, MutableByteSpan out);

// The verdict on the bytes of a bundle slot, in two steps:
//   identity  ok when the header (magic, version, lengths, reserved bytes, Wi-Fi settings, CRC)
//             and the keys (lengths, ids, CRCs) are intact: the node can sign heartbeats as
//             `parts.node_id`;
//   status    ok when, besides, the config and calibration parts are intact and the bundle is
//             bound to this image and this board. The reason names the first thing wrong.
// When identity fails, status carries the same reason. `parts` is filled as far as it could be
// trusted (keys, Wi-Fi and node id only with identity ok). Nothing here decodes the config blob or the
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
