// capture: pcap / pcapng / raw payload parsing over a byte buffer (see capture.h).
#include "lxguard/ingest/capture.h"

#include "lxguard/base/fixed.h"

namespace lxg {
namespace {

constexpr std::uint32_t kPcapMagicUs = 0xA1B2C3D4;
constexpr std::uint32_t kPcapMagicNs = 0xA1B23C4D;
constexpr std::uint32_t kBlockShb = 0x0A0D0D0A;
constexpr std::uint32_t kBlockIdb = 1;
constexpr std::uint32_t kBlockOpb = 2;  // obsolete packet block
constexpr std::uint32_t kBlockSpb = 3;
constexpr std::uint32_t kBlockEpb = 6;
constexpr std::uint32_t kByteOrderMagic = 0x1A2B3C4D;
constexpr std::uint32_t kLinkEthernet = 1;

constexpr std::size_t pad4(std::size_t n) { return (n + 3) & ~static_cast<std::size_t>(3); }

}  // namespace

const char* capture_format_name(CaptureFormat f) {
  switch (f) {
    case CaptureFormat::kPcap: return "pcap";
    case CaptureFormat::kPcapNg: return "pcapng";
    case CaptureFormat::kRawPayloads: return "raw payloads";
    case CaptureFormat::kNone: break;
  }
  return "none";
}

std::uint64_t pcapng_timestamp_ns(std::uint64_t ticks, std::uint8_t tsresol) {
  const std::uint8_t v = tsresol & 0x7F;
  if (tsresol & 0x80) {  // 2^-v seconds per tick
    if (v == 0) return ticks * 1000000000ull;
    if (v > 63) return 0;
    const std::uint64_t whole = ticks >> v;
    std::uint64_t frac = ticks & ((std::uint64_t{1} << v) - 1);
    int shift = v;
    if (shift > 32) {  // keep frac * 1e9 within 64 bits
      frac >>= (shift - 32);
      shift = 32;
    }
    return whole * 1000000000ull + ((frac * 1000000000ull) >> shift);
  }
  if (v <= 9) {
    std::uint64_t mul = 1;
    for (int i = v; i < 9; ++i) mul *= 10;
    return ticks * mul;
  }
  std::uint64_t div = 1;
  for (int i = 9; i < v && i < 28; ++i) div *= 10;
  return v >= 28 ? 0 : ticks / div;
}

std::uint16_t CaptureReader::u16(std::size_t at) const {
  const std::uint8_t* p = file_.data() + at;
  return big_endian_ ? load_be16(p) : load_le16(p);
}
std::uint32_t CaptureReader::u32(std::size_t at) const {
  const std::uint8_t* p = file_.data() + at;
  return big_endian_ ? load_be32(p) : load_le32(p);
}

Status CaptureReader::fail(CaptureDrop reason, const char* text) {
  dropped_.add(reason);
  done_ = true;
  return Status(StatusCode::kDataLoss, text);
}

Status CaptureReader::open(ByteSpan file) {
  *this = CaptureReader();
  file_ = file;
  if (file.size() < 4) return Status(StatusCode::kMalformed, "capture: file too short for a pcap or pcapng header");
  const std::uint32_t le = load_le32(file.data());
  const std::uint32_t be = load_be32(file.data());
  if (le == kPcapMagicUs || le == kPcapMagicNs || be == kPcapMagicUs || be == kPcapMagicNs) {
    big_endian_ = !(le == kPcapMagicUs || le == kPcapMagicNs);
    nano_ = (big_endian_ ? be : le) == kPcapMagicNs;
    if (file.size() < 24) return Status(StatusCode::kMalformed, "capture: pcap header cut short");
    link_type_ = u32(20) & 0x0FFFFFFF;  // the top bits may carry FCS information
    if (link_type_ != kLinkEthernet)
      return Status(StatusCode::kUnsupported, "capture: pcap link type is not Ethernet (1)");
    format_ = CaptureFormat::kPcap;
    pos_ = 24;
    return Status::ok();
  }
  if (le == kBlockShb) {
    format_ = CaptureFormat::kPcapNg;
    pos_ = 0;
    if (file.size() < 28) return Status(StatusCode::kMalformed, "capture: pcapng section header cut short");
    const std::uint32_t bom_le = load_le32(file.data() + 8);
    if (bom_le != kByteOrderMagic && load_be32(file.data() + 8) != kByteOrderMagic)
      return Status(StatusCode::kMalformed, "capture: pcapng byte-order magic is wrong");
    return Status::ok();
  }
  return Status(StatusCode::kMalformed, "capture: not a pcap or pcapng file (unknown magic number)");
}

Status CaptureReader::open_raw(ByteSpan file, std::size_t record_bytes) {
  *this = CaptureReader();
  if (record_bytes == 0 || record_bytes > kMaxRecordBytes)
    return Status(StatusCode::kInvalidArgument, "capture: raw record size out of range");
  file_ = file;
  raw_bytes_ = record_bytes;
  format_ = CaptureFormat::kRawPayloads;
  return Status::ok();
}

Status CaptureReader::next(CaptureRecord* out) {
  if (done_) return Status(StatusCode::kNotFound, "capture: end of file");
  switch (format_) {
    case CaptureFormat::kPcap: return next_pcap(out);
    case CaptureFormat::kPcapNg: return next_pcapng(out);
    case CaptureFormat::kRawPayloads: {
      const std::size_t left = file_.size() - pos_;
      if (left == 0) {
        done_ = true;
        return Status(StatusCode::kNotFound, "capture: end of file");
      }
      if (left < raw_bytes_) return fail(CaptureDrop::kTruncatedRecord, "capture: raw file ends inside a record");
      out->data = ByteSpan(file_.data() + pos_, raw_bytes_);
      out->original_length = static_cast<std::uint32_t>(raw_bytes_);
      out->snapped = false;
      out->timestamp_ns = 0;
      pos_ += raw_bytes_;
      ++records_;
      return Status::ok();
    }
    case CaptureFormat::kNone: break;
  }
  return Status(StatusCode::kFailedPrecondition, "capture: not open");
}

Status CaptureReader::next_pcap(CaptureRecord* out) {
  const std::size_t left = file_.size() - pos_;
  if (left == 0) {
    done_ = true;
    return Status(StatusCode::kNotFound, "capture: end of file");
  }
  if (left < 16) return fail(CaptureDrop::kTruncatedRecord, "capture: pcap record header cut short");
  const std::uint32_t sec = u32(pos_), frac = u32(pos_ + 4), incl = u32(pos_ + 8), orig = u32(pos_ + 12);
  if (incl > kMaxRecordBytes) return fail(CaptureDrop::kBadBlock, "capture: pcap record longer than 256 KiB");
  if (left - 16 < incl) return fail(CaptureDrop::kTruncatedRecord, "capture: pcap record cut short by the end of the file");
  out->data = ByteSpan(file_.data() + pos_ + 16, incl);
  out->original_length = orig;
  out->snapped = incl < orig;
  out->timestamp_ns = static_cast<std::uint64_t>(sec) * 1000000000ull + (nano_ ? frac : static_cast<std::uint64_t>(frac) * 1000ull);
  pos_ += 16 + incl;
  ++records_;
  return Status::ok();
}

bool CaptureReader::parse_idb(std::size_t body, std::size_t body_len) {
  if (body_len < 8) return false;
  Interface ifc{u16(body), 6};
  std::size_t o = body + 8;
  const std::size_t end = body + body_len;
  while (o + 4 <= end) {  // options: code u16, length u16, value padded to 4
    const std::uint16_t code = u16(o), len = u16(o + 2);
    if (code == 0) break;
    if (o + 4 + len > end) return false;
    if (code == 9 && len >= 1) ifc.tsresol = file_[o + 4];
    o += 4 + pad4(len);
  }
  if (n_ifaces_ < kMaxInterfaces) ifaces_[n_ifaces_++] = ifc;
  if (ifaces_seen_ == 0) link_type_ = ifc.link_type;
  ++ifaces_seen_;
  return true;
}

Status CaptureReader::next_pcapng(CaptureRecord* out) {
  for (;;) {
    const std::size_t left = file_.size() - pos_;
    if (left == 0) {
      done_ = true;
      return Status(StatusCode::kNotFound, "capture: end of file");
    }
    if (left < 12) return fail(CaptureDrop::kTruncatedRecord, "capture: pcapng block header cut short");
    const std::uint32_t type_le = load_le32(file_.data() + pos_);
    if (type_le == kBlockShb) {  // a new section: its own byte order and interfaces
      if (left < 28) return fail(CaptureDrop::kTruncatedRecord, "capture: pcapng section header cut short");
      if (load_le32(file_.data() + pos_ + 8) == kByteOrderMagic) big_endian_ = false;
      else if (load_be32(file_.data() + pos_ + 8) == kByteOrderMagic) big_endian_ = true;
      else return fail(CaptureDrop::kBadBlock, "capture: pcapng byte-order magic is wrong");
      n_ifaces_ = 0;
      ifaces_seen_ = 0;
    }
    const std::uint32_t type = u32(pos_);
    const std::uint32_t total = u32(pos_ + 4);
    if (total < 12 || (total & 3) || total > kMaxRecordBytes + 64)
      return fail(CaptureDrop::kBadBlock, "capture: pcapng block length impossible");
    if (total > left) return fail(CaptureDrop::kTruncatedRecord, "capture: pcapng block cut short by the end of the file");
    if (u32(pos_ + total - 4) != total) return fail(CaptureDrop::kBadBlock, "capture: pcapng block lengths disagree");
    const std::size_t body = pos_ + 8;
    const std::size_t body_len = total - 12;
    pos_ += total;
    switch (type) {
      case kBlockShb:
        continue;
      case kBlockIdb:
        if (!parse_idb(body, body_len)) return fail(CaptureDrop::kBadBlock, "capture: pcapng interface block malformed");
        continue;
      case kBlockEpb:
      case kBlockOpb: {
        if (body_len < 20) return fail(CaptureDrop::kBadBlock, "capture: pcapng packet block too short");
        const std::uint32_t ifc = type == kBlockEpb ? u32(body) : u16(body);
        const std::uint64_t ticks = (static_cast<std::uint64_t>(u32(body + 4)) << 32) | u32(body + 8);
        const std::uint32_t cap = u32(body + 12), orig = u32(body + 16);
        if (cap > body_len - 20) return fail(CaptureDrop::kBadBlock, "capture: pcapng packet longer than its block");
        if (ifc >= ifaces_seen_ || ifc >= n_ifaces_) {
          dropped_.add(CaptureDrop::kUnknownInterface);
          continue;
        }
        if (ifaces_[ifc].link_type != kLinkEthernet) {
          dropped_.add(CaptureDrop::kNotEthernet);
          continue;
        }
        out->data = ByteSpan(file_.data() + body + 20, cap);
        out->original_length = orig;
        out->snapped = cap < orig;
        out->timestamp_ns = pcapng_timestamp_ns(ticks, ifaces_[ifc].tsresol);
        ++records_;
        return Status::ok();
      }
      case kBlockSpb: {
        if (body_len < 4) return fail(CaptureDrop::kBadBlock, "capture: pcapng simple packet block too short");
        if (n_ifaces_ == 0) {
          dropped_.add(CaptureDrop::kUnknownInterface);
          continue;
        }
        if (ifaces_[0].link_type != kLinkEthernet) {
          dropped_.add(CaptureDrop::kNotEthernet);
          continue;
        }
        const std::uint32_t orig = u32(body);
        const std::size_t cap = orig < body_len - 4 ? orig : body_len - 4;
        out->data = ByteSpan(file_.data() + body + 4, cap);
        out->original_length = orig;
        out->snapped = cap < orig;
        out->timestamp_ns = 0;
        ++records_;
        return Status::ok();
      }
      default:
        dropped_.add(CaptureDrop::kSkippedBlocks);
        continue;
    }
  }
}

}  // namespace lxg
