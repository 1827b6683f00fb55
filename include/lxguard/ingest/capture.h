// capture: parsing of recorded lidar traffic held in memory: classic pcap (either byte order,
// micro- or nanosecond timestamps), pcapng (sections of either byte order, several interfaces,
// if_tsresol; EPB, SPB and the obsolete packet block), and raw payload files (fixed-size
// records back to back, like vlp16-go's recording.bin).
//
// Portable core code (no file I/O, no heap) so that the same parser runs in the host tools, the
// unit tests on ARM and the fuzzer; tools/lib/pcap_reader adds files and messages on top.
// Only Ethernet (link type 1) records are returned; records of other link types are skipped and
// counted. A record cut short by the end of the file ends the capture with kDataLoss and is
// counted, never read past; a record captured shorter than it was sent (snap length) is returned
// with `snapped` set (net then counts it as truncated).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/counters.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"

namespace lxg {

enum class CaptureFormat : std::uint8_t { kNone, kPcap, kPcapNg, kRawPayloads };
const char* capture_format_name(CaptureFormat f);

enum class CaptureDrop : std::uint8_t {
  kTruncatedRecord = 0,  // the file ends inside a record or block
  kBadBlock,             // pcapng block with an impossible length, or a record over 256 KiB
  kNotEthernet,          // record of another link type (pcapng interface or classic file)
  kUnknownInterface,     // pcapng packet for an interface not described (or beyond 16)
  kSkippedBlocks,        // pcapng blocks that carry no packet (statistics, names, custom...)
  kCount
};
inline constexpr const char* kCaptureDropNames[static_cast<std::size_t>(CaptureDrop::kCount)] = {
    "truncated_record", "bad_block", "not_ethernet", "unknown_interface", "skipped_blocks"};

struct CaptureRecord {
  ByteSpan data;               // Ethernet frame (kPcap/kPcapNg) or payload (kRawPayloads)
  std::uint32_t original_length = 0;
  bool snapped = false;        // captured fewer bytes than were on the wire
  std::uint64_t timestamp_ns = 0;  // capture time (0 for raw payloads)
};

class CaptureReader {
 public:
  static constexpr std::size_t kMaxInterfaces = 16;
  static constexpr std::uint32_t kMaxRecordBytes = 262144;

  // Recognises pcap or pcapng by the magic number. The bytes must outlive the reader.
  Status open(ByteSpan file);
  // Raw payload file: records of exactly `record_bytes` back to back.
  Status open_raw(ByteSpan file, std::size_t record_bytes);

  // The next record. kNotFound at the clean end; kDataLoss (counted) at a truncated record or a
  // broken block, after which the reader stays at the end.
  Status next(CaptureRecord* out);

  CaptureFormat format() const { return format_; }
  std::uint32_t link_type() const { return link_type_; }  // classic pcap; pcapng: first interface
  std::uint32_t records() const { return records_; }
  const CounterSet<CaptureDrop, static_cast<std::size_t>(CaptureDrop::kCount)>& dropped() const { return dropped_; }

 private:
  struct Interface {
    std::uint16_t link_type;
    std::uint8_t tsresol;  // pcapng if_tsresol byte (6 = microseconds by default)
  };
  Status next_pcap(CaptureRecord* out);
  Status next_pcapng(CaptureRecord* out);
  Status fail(CaptureDrop reason, const char* text);
  std::uint16_t u16(std::size_t at) const;
  std::uint32_t u32(std::size_t at) const;
  bool parse_idb(std::size_t body, std::size_t body_len);

  ByteSpan file_;
  std::size_t pos_ = 0;
  CaptureFormat format_ = CaptureFormat::kNone;
  bool big_endian_ = false;
  bool nano_ = false;
  bool done_ = false;
  std::uint32_t link_type_ = 0;
  std::size_t raw_bytes_ = 0;
  Interface ifaces_[kMaxInterfaces] = {};
  std::size_t n_ifaces_ = 0;
  std::size_t ifaces_seen_ = 0;  // including those beyond kMaxInterfaces
  std::uint32_t records_ = 0;
  CounterSet<CaptureDrop, static_cast<std::size_t>(CaptureDrop::kCount)> dropped_{kCaptureDropNames};
};

// Nanoseconds from a pcapng timestamp in units of if_tsresol (10^-v, or 2^-v when bit 7 is set).
std::uint64_t pcapng_timestamp_ns(std::uint64_t ticks, std::uint8_t tsresol);

}  // namespace lxg
