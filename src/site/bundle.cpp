#include "lxguard/site/bundle.h"

#include <cstring>

#include "lxguard/base/byte_io.h"
#include "lxguard/base/crc32.h"
#include "lxguard/link/message.h"

namespace lxg {
namespace {

constexpr std::size_t kOffLength = 8;
constexpr std::size_t kOffNode = 12;
constexpr std::size_t kOffKeyBytes = 16;
constexpr std::size_t kOffConfigBytes = 20;
constexpr std::size_t kOffCalibrationBytes = 24;
constexpr std::size_t kOffBoard = 28;
constexpr std::size_t kOffImage = 44;
constexpr std::size_t kOffKeyCrc = 76;
constexpr std::size_t kOffConfigCrc = 80;
constexpr std::size_t kOffCalibrationCrc = 84;
constexpr std::size_t kOffKeyId = 18;
constexpr std::size_t kOffNextKeyBytes = 88;
constexpr std::size_t kOffNextKeyId = 90;
constexpr std::size_t kOffNextKeyCrc = 92;
constexpr std::size_t kOffSsid = 96;
constexpr std::size_t kOffPassphrase = kOffSsid + kBundleSsidBytes;
constexpr std::size_t kOffLocalPort = kOffPassphrase + kBundlePassphraseBytes;
constexpr std::size_t kOffTrainPort = kOffLocalPort + 2;
constexpr std::size_t kOffTrainIp = kOffTrainPort + 2;
constexpr std::size_t kOffReserved = kOffTrainIp + 4;
constexpr std::size_t kOffHeaderCrc = 252;
static_assert(kOffHeaderCrc + 4 == kBundleHeaderBytes, "the header CRC ends the header");

// The length of a NUL-terminated text of at most `max` bytes (max + 1: longer, or unterminated).
std::size_t text_length(const char* s, std::size_t max) {
  std::size_t n = 0;
  while (n <= max && s[n] != '\0') ++n;
  return n;
}

Status fail(const char* reason) { return Status(StatusCode::kMalformed, reason); }

bool hex_digit(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); }

// A NUL-padded text field of the header into `out` (size + 1 bytes): false when a byte after the
// first NUL is not zero (a corrupted or foreign field).
bool read_text(const std::uint8_t* field, std::size_t size, char* out) {
  std::size_t n = 0;
  while (n < size && field[n] != 0) ++n;
  for (std::size_t i = n; i < size; ++i)
    if (field[i] != 0) return false;
  std::memcpy(out, field, n);
  out[n] = '\0';
  return true;
}

Status key_length_ok(std::size_t n, const char* reason) {
  return n >= kMinKeyBytes && n <= kMaxBundleKeyBytes ? Status::ok() : Status(StatusCode::kInvalidArgument, reason);
}

}  // namespace

Status validate_wifi(const BundleWifi& w) {
  const auto bad = [](const char* why) { return Status(StatusCode::kInvalidArgument, why); };
  const std::size_t ssid = text_length(w.ssid, kBundleSsidBytes);
  const std::size_t pass = text_length(w.passphrase, kBundlePassphraseBytes);
  if (ssid > kBundleSsidBytes) return bad("bundle: wifi.ssid: longer than 32 bytes");
  if (pass > kBundlePassphraseBytes) return bad("bundle: wifi.passphrase: longer than 64 characters");
  if (ssid == 0) {
    if (pass != 0 || w.local_port != 0 || w.train_ip != 0 || w.train_port != 0)
      return bad("bundle: wifi.ssid: empty, but a passphrase, port or train address is set");
    return Status::ok();  // no Wi-Fi uplink
  }
  for (std::size_t i = 0; i < ssid; ++i)
    if (static_cast<unsigned char>(w.ssid[i]) < 0x20 || w.ssid[i] == 0x7F)
      return bad("bundle: wifi.ssid: control characters are not allowed");
  if (pass == kBundlePassphraseBytes) {
    for (std::size_t i = 0; i < pass; ++i)
      if (!hex_digit(w.passphrase[i])) return bad("bundle: wifi.passphrase: 64 characters must be hex digits (a raw PSK)");
  } else if (pass != 0) {
    if (pass < 8) return bad("bundle: wifi.passphrase: WPA2 needs 8..63 characters (or empty for an open network)");
    for (std::size_t i = 0; i < pass; ++i)
      if (w.passphrase[i] < 0x20 || w.passphrase[i] > 0x7E)
        return bad("bundle: wifi.passphrase: only printable ASCII (WPA2)");
  }
  if (w.local_port == 0) return bad("bundle: wifi.local_port: must be 1..65535");
  if (w.train_ip == 0) return bad("bundle: uplink.dest_ip: must not be 0.0.0.0");
  if (w.train_port == 0) return bad("bundle: uplink.port: must be 1..65535");
  return Status::ok();
}

Result<std::size_t> encode_bundle(const BundleParts& p, MutableByteSpan out) {
  if (p.node_id == 0) return Status(StatusCode::kInvalidArgument, "bundle: node id 0");
  LXG_TRY(key_length_ok(p.key.size(), "bundle: the node key must be 32..64 bytes"));
  if (!p.next_key.empty()) {
    LXG_TRY(key_length_ok(p.next_key.size(), "bundle: the next key must be 32..64 bytes"));
    if (p.next_key_id == p.key_id) return Status(StatusCode::kInvalidArgument, "bundle: the next key needs another key id");
  }
  LXG_TRY(validate_wifi(p.wifi));
  if (p.config_blob.empty()) return Status(StatusCode::kInvalidArgument, "bundle: no config blob");
  const std::size_t board = text_length(p.board, kBundleBoardBytes);
  if (board == 0 || board >= kBundleBoardBytes)
    return Status(StatusCode::kInvalidArgument, "bundle: board name must be 1..15 characters");
  const std::size_t total = bundle_bytes(p.key.size(), p.config_blob.size(), p.calibration.size(), p.next_key.size());
  if (total > kBundleSlotBytes)
    return Status(StatusCode::kInvalidArgument, "bundle: larger than the 1 MiB bundle slot");
  if (out.size() < total) return Status(StatusCode::kResourceExhausted, "bundle: output buffer too small");

  ByteWriter w(out);
  w.bytes(kBundleMagic, sizeof kBundleMagic);
  w.u16(kBundleVersion);
  w.u16(static_cast<std::uint16_t>(kBundleHeaderBytes));
  w.u32(static_cast<std::uint32_t>(total));
  w.u32(p.node_id);
  w.u16(static_cast<std::uint16_t>(p.key.size()));
  w.u16(p.key_id);
  w.u32(static_cast<std::uint32_t>(p.config_blob.size()));
  w.u32(static_cast<std::uint32_t>(p.calibration.size()));
  std::uint8_t name[kBundleBoardBytes] = {};
  std::memcpy(name, p.board, board);
  w.bytes(name, sizeof name);
  w.bytes(p.image_sha256.data(), p.image_sha256.size());
  w.u32(crc32(p.key));
  w.u32(crc32(p.config_blob));
  w.u32(p.calibration.empty() ? 0 : crc32(p.calibration));
  w.u16(static_cast<std::uint16_t>(p.next_key.size()));
  w.u16(p.next_key.empty() ? 0 : p.next_key_id);
  w.u32(p.next_key.empty() ? 0 : crc32(p.next_key));
  std::uint8_t ssid[kBundleSsidBytes] = {}, pass[kBundlePassphraseBytes] = {};
  std::memcpy(ssid, p.wifi.ssid, text_length(p.wifi.ssid, kBundleSsidBytes));
  std::memcpy(pass, p.wifi.passphrase, text_length(p.wifi.passphrase, kBundlePassphraseBytes));
  w.bytes(ssid, sizeof ssid);
  w.bytes(pass, sizeof pass);
  w.u16(p.wifi.local_port);
  w.u16(p.wifi.train_port);
  w.u32(p.wifi.train_ip);
  for (std::size_t i = kOffReserved; i < kOffHeaderCrc; ++i) w.u8(0);
  w.u32(crc32(ByteSpan(out.data(), kOffHeaderCrc)));
  w.bytes(p.key.data(), p.key.size());
  if (!p.next_key.empty()) w.bytes(p.next_key.data(), p.next_key.size());
  w.bytes(p.config_blob.data(), p.config_blob.size());
  if (!p.calibration.empty()) w.bytes(p.calibration.data(), p.calibration.size());
  if (!w.ok() || w.size() != total) return Status(StatusCode::kInternal, "bundle: layout mismatch");
  return total;
}

BundleCheck check_bundle(ByteSpan b, ByteSpan image, const char* board, BundleParts* p) {
  BundleCheck c;
  *p = BundleParts{};
  const auto refuse = [&c](Status s) {
    c.identity = s;
    c.status = s;
    return c;
  };
  if (b.size() < kBundleHeaderBytes) return refuse(fail("bundle: missing (the bundle slot is too small)"));
  if (std::memcmp(b.data(), kBundleMagic, sizeof kBundleMagic) != 0)
    return refuse(Status(StatusCode::kNotFound, "bundle: missing (no bundle magic in the bundle slot)"));
  if (load_le16(b.data() + 4) != kBundleVersion)
    return refuse(Status(StatusCode::kUnsupported, "bundle: unsupported version (make it with this release's lxguard bundle)"));
  if (load_le16(b.data() + 6) != kBundleHeaderBytes) return refuse(fail("bundle: bad header size"));
  if (crc32(b.first(kOffHeaderCrc)) != load_le32(b.data() + kOffHeaderCrc))
    return refuse(Status(StatusCode::kDataLoss, "bundle: bad header CRC (corrupted)"));
  const std::uint32_t total = load_le32(b.data() + kOffLength);
  const std::uint32_t key_bytes = load_le16(b.data() + kOffKeyBytes);
  const std::uint32_t config_bytes = load_le32(b.data() + kOffConfigBytes);
  const std::uint32_t calibration_bytes = load_le32(b.data() + kOffCalibrationBytes);
  const std::uint32_t next_key_bytes = load_le16(b.data() + kOffNextKeyBytes);
  bool reserved_zero = b[kOffBoard + kBundleBoardBytes - 1] == 0;
  for (std::size_t i = kOffReserved; i < kOffHeaderCrc; ++i) reserved_zero = reserved_zero && b[i] == 0;
  if (!reserved_zero) return refuse(fail("bundle: reserved header bytes not zero"));
  // Each length is bounded by the slot before they are added: no overflow.
  if (total > kBundleSlotBytes || config_bytes > kBundleSlotBytes || calibration_bytes > kBundleSlotBytes ||
      total != bundle_bytes(key_bytes, config_bytes, calibration_bytes, next_key_bytes))
    return refuse(fail("bundle: part lengths disagree with the total length"));
  if (total > b.size()) return refuse(fail("bundle: truncated (shorter than its length field)"));
  if (key_bytes < kMinKeyBytes || key_bytes > kMaxBundleKeyBytes)
    return refuse(fail("bundle: the node key must be 32..64 bytes"));
  const std::uint32_t node = load_le32(b.data() + kOffNode);
  if (node == 0) return refuse(fail("bundle: node id 0"));
  const ByteSpan key = b.subspan(kBundleHeaderBytes, key_bytes);
  if (crc32(key) != load_le32(b.data() + kOffKeyCrc))
    return refuse(Status(StatusCode::kDataLoss, "bundle: bad key CRC (corrupted)"));
  const std::uint16_t key_id = load_le16(b.data() + kOffKeyId);
  const std::uint16_t next_key_id = load_le16(b.data() + kOffNextKeyId);
  const ByteSpan next_key = b.subspan(kBundleHeaderBytes + key_bytes, next_key_bytes);
  if (next_key_bytes == 0) {
    if (next_key_id != 0 || load_le32(b.data() + kOffNextKeyCrc) != 0)
      return refuse(fail("bundle: next key id or CRC set without a next key"));
  } else {
    if (next_key_bytes < kMinKeyBytes || next_key_bytes > kMaxBundleKeyBytes)
      return refuse(fail("bundle: the next key must be 32..64 bytes"));
    if (next_key_id == key_id) return refuse(fail("bundle: the next key has the key's id"));
    if (crc32(next_key) != load_le32(b.data() + kOffNextKeyCrc))
      return refuse(Status(StatusCode::kDataLoss, "bundle: bad next key CRC (corrupted)"));
  }
  BundleWifi wifi;
  if (!read_text(b.data() + kOffSsid, kBundleSsidBytes, wifi.ssid))
    return refuse(fail("bundle: wifi.ssid: bytes after its end not zero"));
  if (!read_text(b.data() + kOffPassphrase, kBundlePassphraseBytes, wifi.passphrase))
    return refuse(fail("bundle: wifi.passphrase: bytes after its end not zero"));
  wifi.local_port = load_le16(b.data() + kOffLocalPort);
  wifi.train_port = load_le16(b.data() + kOffTrainPort);
  wifi.train_ip = load_le32(b.data() + kOffTrainIp);
  const Status wifi_ok = validate_wifi(wifi);
  if (!wifi_ok.is_ok()) return refuse(Status(StatusCode::kMalformed, wifi_ok.reason()));

  p->node_id = node;
  p->key_id = key_id;
  p->next_key = next_key;
  p->next_key_id = next_key_id;
  p->wifi = wifi;
  std::memcpy(p->board, b.data() + kOffBoard, kBundleBoardBytes);
  p->board[kBundleBoardBytes] = '\0';
  std::memcpy(p->image_sha256.data(), b.data() + kOffImage, p->image_sha256.size());
  p->key = key;
  c.identity = Status::ok();

  const std::size_t config_at = kBundleHeaderBytes + key_bytes + next_key_bytes;
  const ByteSpan config = b.subspan(config_at, config_bytes);
  const ByteSpan calibration = b.subspan(config_at + config_bytes, calibration_bytes);
  if (config.empty() || crc32(config) != load_le32(b.data() + kOffConfigCrc)) {
    c.status = Status(StatusCode::kDataLoss, "bundle: bad config blob CRC (corrupted)");
    return c;
  }
  const std::uint32_t calibration_crc = calibration.empty() ? 0 : crc32(calibration);
  if (calibration_crc != load_le32(b.data() + kOffCalibrationCrc)) {
    c.status = Status(StatusCode::kDataLoss, "bundle: bad calibration file CRC (corrupted)");
    return c;
  }
  p->config_blob = config;
  p->calibration = calibration;
  if (std::strcmp(p->board, board) != 0) {
    c.status = Status(StatusCode::kFailedPrecondition, "bundle: made for another board");
    return c;
  }
  const Sha256Digest digest = sha256(image);
  if (!constant_time_equal(digest.data(), p->image_sha256.data(), digest.size())) {
    c.status = Status(StatusCode::kFailedPrecondition,
                      "bundle: made for another firmware image (rebuild the bundle for this one)");
    return c;
  }
  c.status = Status::ok();
  return c;
}

Result<ByteSpan> image_bound_part(ByteSpan image) {
  if (image.size() < kImageMagicOffset + 8) return fail("image: shorter than its header");
  if (std::memcmp(image.data() + kImageMagicOffset, kImageMagic, sizeof kImageMagic) != 0)
    return fail("image: no LXGI magic after the vector table (not an lxguard firmware image)");
  const std::uint32_t bound = load_le32(image.data() + kImageMagicOffset + 4);
  if (bound < kImageMagicOffset + 8 || bound > image.size())
    return fail("image: read-only length outside the image");
  return image.first(bound);
}

Result<std::size_t> bundle_card(ByteSpan firmware_bin, ByteSpan bundle, MutableByteSpan out) {
  if (firmware_bin.size() > kBundleSlotOffset)
    return Status(StatusCode::kInvalidArgument, "card: the image reaches into the bundle slot");
  if (bundle.size() > kBundleSlotBytes) return Status(StatusCode::kInvalidArgument, "card: bundle larger than its slot");
  const std::size_t total = kBundleSlotOffset + bundle.size();
  if (out.size() < total) return Status(StatusCode::kResourceExhausted, "card: output buffer too small");
  std::memcpy(out.data(), firmware_bin.data(), firmware_bin.size());
  std::memset(out.data() + firmware_bin.size(), 0, kBundleSlotOffset - firmware_bin.size());
  std::memcpy(out.data() + kBundleSlotOffset, bundle.data(), bundle.size());
  return total;
}

}  // namespace lxg
