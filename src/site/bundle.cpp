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
constexpr std::size_t kOffHeaderCrc = 92;
static_assert(kOffHeaderCrc + 4 == kBundleHeaderBytes, "the header CRC ends the header");

std::size_t board_length(const char* board) {
  std::size_t n = 0;
  while (n <= kBundleBoardBytes && board[n] != '\0') ++n;
  return n;
}

Status fail(const char* reason) { return Status(StatusCode::kMalformed, reason); }

}  // namespace

Result<std::size_t> encode_bundle(const BundleParts& p, MutableByteSpan out) {
  if (p.node_id == 0) return Status(StatusCode::kInvalidArgument, "bundle: node id 0");
  if (p.key.size() < kMinKeyBytes || p.key.size() > kMaxBundleKeyBytes)
    return Status(StatusCode::kInvalidArgument, "bundle: the node key must be 32..64 bytes");
  if (p.config_blob.empty()) return Status(StatusCode::kInvalidArgument, "bundle: no config blob");
  const std::size_t board = board_length(p.board);
  if (board == 0 || board >= kBundleBoardBytes)
    return Status(StatusCode::kInvalidArgument, "bundle: board name must be 1..15 characters");
  const std::size_t total = bundle_bytes(p.key.size(), p.config_blob.size(), p.calibration.size());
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
  w.u16(0);
  w.u32(static_cast<std::uint32_t>(p.config_blob.size()));
  w.u32(static_cast<std::uint32_t>(p.calibration.size()));
  std::uint8_t name[kBundleBoardBytes] = {};
  std::memcpy(name, p.board, board);
  w.bytes(name, sizeof name);
  w.bytes(p.image_sha256.data(), p.image_sha256.size());
  w.u32(crc32(p.key));
  w.u32(crc32(p.config_blob));
  w.u32(p.calibration.empty() ? 0 : crc32(p.calibration));
  w.u32(0);
  w.u32(crc32(ByteSpan(out.data(), kOffHeaderCrc)));
  w.bytes(p.key.data(), p.key.size());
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
  if (load_le16(b.data() + 18) != 0 || load_le32(b.data() + 88) != 0 || b[kOffBoard + kBundleBoardBytes - 1] != 0)
    return refuse(fail("bundle: reserved header bytes not zero"));
  // Each length is bounded by the slot before they are added: no overflow.
  if (total > kBundleSlotBytes || config_bytes > kBundleSlotBytes || calibration_bytes > kBundleSlotBytes ||
      total != bundle_bytes(key_bytes, config_bytes, calibration_bytes))
    return refuse(fail("bundle: part lengths disagree with the total length"));
  if (total > b.size()) return refuse(fail("bundle: truncated (shorter than its length field)"));
  if (key_bytes < kMinKeyBytes || key_bytes > kMaxBundleKeyBytes)
    return refuse(fail("bundle: the node key must be 32..64 bytes"));
  const std::uint32_t node = load_le32(b.data() + kOffNode);
  if (node == 0) return refuse(fail("bundle: node id 0"));
  const ByteSpan key = b.subspan(kBundleHeaderBytes, key_bytes);
  if (crc32(key) != load_le32(b.data() + kOffKeyCrc))
    return refuse(Status(StatusCode::kDataLoss, "bundle: bad key CRC (corrupted)"));

  p->node_id = node;
  std::memcpy(p->board, b.data() + kOffBoard, kBundleBoardBytes);
  p->board[kBundleBoardBytes] = '\0';
  std::memcpy(p->image_sha256.data(), b.data() + kOffImage, p->image_sha256.size());
  p->key = key;
  c.identity = Status::ok();

  const ByteSpan config = b.subspan(kBundleHeaderBytes + key_bytes, config_bytes);
  const ByteSpan calibration = b.subspan(kBundleHeaderBytes + key_bytes + config_bytes, calibration_bytes);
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
