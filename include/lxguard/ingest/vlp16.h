// vlp16: Velodyne VLP-16 / Puck Hi-Res data and position packets (REFERENCE.md section 1).
//
// parse_data_packet() validates one 1206-byte UDP payload and extracts its header fields and the
// 12 block azimuths; for_each_return() then walks its returns (single or dual return mode, with
// dual duplicates merged), giving each the interpolated azimuth and firing time. The walk is a
// header template so the sweep can fuse decoding, Cartesian conversion and the crop into one
// loop with no intermediate buffer.
//
// Which sensor sent a stream is decided by ModelIdentifier from its first packets: product byte
// 0x22 (VLP-16) and 0x24 (Puck Hi-Res) are taken at their word; 0x28 (VLP-32C) and unknown bytes
// are refused at once; 0x21 is the HDL-32E code but real VLP-16s send it too, so for 0x21 the
// packet period decides (VLP-16: 24 firing sequences of 55.296 us = 1327 us, 664 us in dual
// mode; HDL-32E: 12 x 46.08 us = 553 us, 276 us dual), confirmed by the block layout (in a VLP-16
// block, channel c and c+16 are the same laser one firing later and mostly agree in range).
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/base/counters.h"
#include "lxguard/base/fixed.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/base/lidar_time.h"
#include "lxguard/base/status.h"

namespace lxg {

enum class Model : std::uint8_t { kUnknown = 0, kVlp16, kPuckHiRes, kHdl32e, kVlp32c, kOther };
const char* model_name(Model m);

enum class ReturnMode : std::uint8_t { kStrongest = 0x37, kLast = 0x38, kDual = 0x39 };  // byte 1204
const char* return_mode_name(ReturnMode m);

inline constexpr std::uint8_t kProductHdl32eOrVlp16 = 0x21;
inline constexpr std::uint8_t kProductVlp16 = 0x22;
inline constexpr std::uint8_t kProductPuckHiRes = 0x24;
inline constexpr std::uint8_t kProductVlp32c = 0x28;

// The data packet's byte layout (REFERENCE.md section 1; kVlp16PacketBytes long), spelled here once for the decoder, the
// sweep's fast path and every encoder (the simulator, the bench, the firmware self-check):
// kBlocksPerPacket blocks of [flag FF EE, azimuth (le16, cdeg), kChannelsPerBlock records of
// (distance le16 in 2 mm units, reflectivity)], then the timestamp (le32, us past the hour), the
// return mode byte and the product byte.
inline constexpr std::size_t kBlockBytes = 100;
inline constexpr std::size_t kBlockHeaderBytes = 4;
inline constexpr std::size_t kRecordBytes = 3;
inline constexpr std::uint16_t kBlockFlag = 0xEEFF;  // as read little-endian
inline constexpr std::size_t kTimestampOffset = kBlocksPerPacket * kBlockBytes;  // 1200
inline constexpr std::size_t kReturnModeOffset = kTimestampOffset + 4;          // 1204
inline constexpr std::size_t kProductOffset = kReturnModeOffset + 1;            // 1205
static_assert(kProductOffset + 1 == kVlp16PacketBytes);
static_assert(kBlockHeaderBytes + kChannelsPerBlock * kRecordBytes == kBlockBytes);
// Offset of block b's record of channel ch. In dual-return mode the same channel's other return
// is one block further (record_offset(b + 1, ch) = record_offset(b, ch) + kBlockBytes).
constexpr std::size_t record_offset(std::size_t b, std::size_t ch) {
  return b * kBlockBytes + kBlockHeaderBytes + ch * kRecordBytes;
}

// The encoders' side of the layout (the simulator, the bench's synthetic crossing, the firmware
// self-check write packets with these): `packet` holds kVlp16PacketBytes; b < kBlocksPerPacket,
// ch < kChannelsPerBlock; distance 0 means no return.
constexpr void put_block_header(std::uint8_t* packet, std::size_t b, std::uint16_t azimuth_cdeg) {
  store_le16(packet + b * kBlockBytes, kBlockFlag);
  store_le16(packet + b * kBlockBytes + 2, azimuth_cdeg);
}
constexpr void put_record(std::uint8_t* packet, std::size_t b, std::size_t ch, std::uint16_t distance_2mm,
                          std::uint8_t reflectivity) {
  store_le16(packet + record_offset(b, ch), distance_2mm);
  packet[record_offset(b, ch) + 2] = reflectivity;
}
constexpr void put_packet_trailer(std::uint8_t* packet, std::uint32_t timestamp_us, ReturnMode mode,
                                  std::uint8_t product) {
  store_le32(packet + kTimestampOffset, timestamp_us);
  packet[kReturnModeOffset] = static_cast<std::uint8_t>(mode);
  packet[kProductOffset] = product;
}

inline constexpr std::uint16_t kFullTurnCdeg = 36000;
// Largest block-to-block azimuth advance we believe: 1200 rpm gives 80 cdeg per block, so 200
// leaves margin; more means the packet is corrupt (and interpolation would smear points).
inline constexpr std::uint16_t kMaxBlockStepCdeg = 200;
// Firing timing (ns): one laser every 2.304 us, one 16-laser sequence every 55.296 us, two
// sequences per block.
inline constexpr std::uint32_t kFiringNs = 2304;
inline constexpr std::uint32_t kSequenceNs = 55296;
inline constexpr std::uint32_t kBlockNs = 2 * kSequenceNs;

enum class Vlp16Drop : std::uint8_t {
  kBadSize = 0,        // data payload not exactly 1206 bytes
  kBadBlockFlag,       // a block does not start with FF EE
  kBadAzimuth,         // a block azimuth > 36000
  kAzimuthJump,        // block-to-block advance > kMaxBlockStepCdeg
  kDualPairMismatch,   // dual mode: the two blocks of a pair have different azimuths
  kBadReturnMode,      // byte 1204 not 0x37/0x38/0x39
  kBadTimestamp,       // timestamp >= one hour
  kUnsupportedModel,   // a stream identified as another sensor (HDL-32E, VLP-32C, ...)
  kIdentifying,        // dropped while the model was still being identified
  kBadPositionSize,    // position payload not exactly 512 bytes
  kBadPps,             // PPS status byte > 3
  kBadNmea,            // NMEA text not terminated within 128 bytes, or not starting with '$'
  kBadNmeaChecksum,    // no "*HH" at the end, or HH is not the XOR of the text
  kCount
};

inline constexpr const char* kVlp16DropNames[static_cast<std::size_t>(Vlp16Drop::kCount)] = {
    "bad_size",          "bad_block_flag",  "bad_azimuth",     "azimuth_jump",
    "dual_pair_mismatch", "bad_return_mode", "bad_timestamp",   "unsupported_model",
    "identifying",       "bad_position_size", "bad_pps",        "bad_nmea",
    "bad_nmea_checksum"};

struct Vlp16Counters {
  std::uint32_t data_packets = 0;      // accepted and decoded
  std::uint32_t position_packets = 0;  // accepted
  CounterSet<Vlp16Drop, static_cast<std::size_t>(Vlp16Drop::kCount)> dropped{kVlp16DropNames};

  // Calls f(const char* name, std::uint32_t value) for every counter, accepted ones first.
  template <typename F>
  void for_each(F&& f) const {
    f("data_packets", data_packets);
    f("position_packets", position_packets);
    dropped.for_each(f);
  }
};

// A validated data packet: a view of the payload plus the fields every consumer needs.
struct DataPacket {
  const std::uint8_t* bytes = nullptr;  // the 1206 payload bytes (caller-owned)
  std::uint32_t timestamp_us = 0;       // first firing, microseconds past the hour
  ReturnMode mode = ReturnMode::kStrongest;
  std::uint8_t product = 0;
  std::uint16_t azimuth_cdeg[kBlocksPerPacket] = {};  // 0..35999 (36000 already mapped to 0)
  // Azimuth advance over this block's duration (to the next block with a new azimuth; the last
  // block, or pair, repeats the previous advance). Both blocks of a dual pair share it.
  std::uint16_t step_cdeg[kBlocksPerPacket] = {};

  bool dual() const { return mode == ReturnMode::kDual; }
  // Azimuth advance from the first block to the end of the packet (where the next should start).
  std::uint32_t span_cdeg() const;
  // Nominal time between packets (ns): 24 sequences (single) or 12 (dual).
  std::uint32_t period_ns() const { return dual() ? 6 * kBlockNs : 12 * kBlockNs; }
};

// Validates `payload` as a data packet. On failure counts one reason and returns it; `out` is
// untouched. On success does not count (the caller counts a packet once it decodes it).
Status parse_data_packet(ByteSpan payload, DataPacket* out, Vlp16Counters* counters);

// --- Model identification ---------------------------------------------------------------------

enum class IdState : std::uint8_t { kPending, kKnown, kRefused };

class ModelIdentifier {
 public:
  // Packets of a 0x21 stream we look at before refusing an undecidable stream.
  static constexpr std::uint32_t kMaxPendingPackets = 32;

  // Feeds the next data packet of the stream and returns the state after it. A stream whose
  // product byte changes is identified again from scratch.
  IdState observe(const DataPacket& p);
  void reset() { *this = ModelIdentifier(); }

  IdState state() const { return state_; }
  Model model() const { return model_; }
  std::uint8_t product() const { return product_; }
  // Why the stream was refused or is still pending (static text), "ok" once known.
  const char* reason() const { return reason_; }
  // The packet period measured during identification (us), 0 if none was needed.
  std::uint32_t measured_period_us() const { return period_us_; }

 private:
  IdState decide_0x21(const DataPacket& p);

  IdState state_ = IdState::kPending;
  Model model_ = Model::kUnknown;
  std::uint8_t product_ = 0;
  bool have_prev_ = false;
  ReturnMode prev_mode_ = ReturnMode::kStrongest;
  std::uint32_t prev_ts_us_ = 0;
  std::uint32_t pending_ = 0;
  std::uint32_t period_us_ = 0;
  const char* reason_ = "no packet yet";
};

// Layout evidence: pairs (channel c, c+16) of one block with both ranges set, and how many agree
// within 10 %. In a VLP-16 they are the same laser 55 us apart; in an HDL-32E, lasers ~11 deg apart.
void layout_agreement(const DataPacket& p, std::uint32_t* agree, std::uint32_t* pairs);

// --- Walking the returns ----------------------------------------------------------------------

// A block lasts 48 firing slots of 2.304 us (two sequences of 24: 16 firings + 8 idle). Channel
// c fires in slot (c / 16) * 24 + c % 16; its azimuth is interpolated over that fraction of the
// block's advance.
inline constexpr std::uint32_t kSlotsPerBlock = 48;
struct FiringTables {
  std::uint8_t slot[kChannelsPerBlock];
  // Firing time offset from the packet timestamp (us, rounded), per firing sequence and laser.
  std::uint16_t offset_us[2 * kBlocksPerPacket][kLasers];
};
extern const FiringTables kFiringTables;

struct BlockInfo {
  std::uint8_t index;         // first block (dual: the even block of the pair)
  std::uint16_t azimuth_cdeg;
  std::uint16_t step_cdeg;
};

struct Return {
  std::uint16_t raw_distance;  // 2 mm units, never 0 here
  std::uint16_t delta_cdeg;    // interpolated offset from the block azimuth (0..step)
  std::uint16_t azimuth_cdeg;  // block azimuth + delta, mod 36000
  std::uint8_t laser;
  std::uint8_t reflectivity;
  ReturnKind kind;
  std::uint32_t t_us;          // firing time, microseconds past the hour (wrapped)
};

// Interpolated azimuth offset of `channel` within a block advancing `step_cdeg`: the exact
// step * slot / 48, rounded half up (an integer division by a constant: a multiply and a shift).
constexpr std::uint16_t interpolate_delta_slot(std::uint32_t step_cdeg, std::uint32_t slot) {
  return static_cast<std::uint16_t>((step_cdeg * slot + kSlotsPerBlock / 2) / kSlotsPerBlock);
}
inline std::uint16_t interpolate_delta_cdeg(std::uint16_t step_cdeg, std::size_t channel) {
  return interpolate_delta_slot(step_cdeg, kFiringTables.slot[channel]);
}
// The same for every step a valid packet can have (0..kMaxBlockStepCdeg), as a table (6.4 KB of
// flash): the sweep's per-return path reads it (the step often alternates between two values,
// so a table per step seen would be rebuilt several times a packet).
struct AzimuthDeltaTable {
  std::uint8_t cdeg[kMaxBlockStepCdeg + 1][kChannelsPerBlock];  // <= 200 * 39 / 48: fits
};
extern const AzimuthDeltaTable kAzimuthDeltas;

// A per-laser window of raw distances [lo, lo + span] (2 mm units, lo >= 1) outside of which a
// return is skipped before any other work. The open window passes every non-zero distance; geom's
// make_distance_window() narrows it to the distances that can reach the crop box.
struct DistanceWindow {
  std::uint16_t lo[kLasers];
  std::uint16_t span[kLasers];
};
inline constexpr DistanceWindow kOpenWindow = {{1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1},
                                      {65534, 65534, 65534, 65534, 65534, 65534, 65534, 65534,
                                       65534, 65534, 65534, 65534, 65534, 65534, 65534, 65534}};
inline bool in_distance_window(const DistanceWindow& g, std::uint32_t raw, std::size_t laser) {
  return raw - g.lo[laser] <= g.span[laser];  // unsigned: below lo wraps to a huge value
}

// Calls on_return(const Return&) for each return of block `b` (dual mode: of the pair starting at
// even block `b`) that passes the window, in channel order. Single return: one return per channel,
// kind from the mode byte. Dual: the even block holds the last return and the odd block the
// strongest, or the second strongest when the last is also the strongest; a channel whose two
// records are identical is one return (kLastAndStrongest). An odd record that differs is
// kStrongest when its reflectivity exceeds the last one's (or there is no last return), else
// kSecond. Azimuth and time are computed only for returns that pass the window.
template <bool kDual, typename ReturnFn>
__attribute__((always_inline)) inline void for_block_returns_mode(const DataPacket& p, std::size_t b, const DistanceWindow& window,
                                                                  ReturnFn&& on_return) {
  constexpr bool dual = kDual;
  const ReturnKind single_kind = p.mode == ReturnMode::kLast ? ReturnKind::kLast : ReturnKind::kStrongest;
  const std::uint16_t az_block = p.azimuth_cdeg[b];
  const std::uint16_t step = p.step_cdeg[b];
  const std::uint8_t* rec = p.bytes + record_offset(b, 0);
  // Firing-time offsets of this block's two sequences (dual: the pair shares them).
  const std::uint16_t(*offsets)[kLasers] = &kFiringTables.offset_us[dual ? b : 2 * b];
  for (std::size_t ch = 0; ch < kChannelsPerBlock; ++ch, rec += kRecordBytes) {
    const std::size_t laser = ch & 15;
    const std::uint16_t raw = load_le16(rec);
    bool first = in_distance_window(window, raw, laser);
    bool second = false;
    std::uint16_t raw2 = 0;
    std::uint8_t refl2 = 0;
    if constexpr (dual) {
      raw2 = load_le16(rec + kBlockBytes);  // the same channel in the next block
      refl2 = rec[kBlockBytes + 2];
      second = in_distance_window(window, raw2, laser) && (raw2 != raw || refl2 != rec[2]);
    }
    if (!first && !second) continue;
    Return r;
    r.laser = static_cast<std::uint8_t>(laser);
    r.delta_cdeg = interpolate_delta_cdeg(step, ch);
    std::uint32_t az = static_cast<std::uint32_t>(az_block) + r.delta_cdeg;
    if (az >= kFullTurnCdeg) az -= kFullTurnCdeg;
    r.azimuth_cdeg = static_cast<std::uint16_t>(az);
    std::uint32_t t = p.timestamp_us + offsets[ch >> 4][laser];
    if (t >= kLidarHourUs) t -= kLidarHourUs;
    r.t_us = t;
    const std::uint8_t refl = rec[2];
    if (first) {
      r.raw_distance = raw;
      r.reflectivity = refl;
      r.kind = !dual ? single_kind
                     : (raw == raw2 && refl == refl2 ? ReturnKind::kLastAndStrongest : ReturnKind::kLast);
      on_return(r);
    }
    if (second) {
      r.raw_distance = raw2;
      r.reflectivity = refl2;
      r.kind = (raw == 0 || refl2 > refl) ? ReturnKind::kStrongest : ReturnKind::kSecond;
      on_return(r);
    }
  }
}

template <typename ReturnFn>
__attribute__((always_inline)) inline void for_block_returns(const DataPacket& p, std::size_t b, const DistanceWindow& window,
                                                             ReturnFn&& on_return) {
  // Two instantiations: the mode test stays out of the channel loop.
  if (p.dual()) for_block_returns_mode<true>(p, b, window, on_return);
  else for_block_returns_mode<false>(p, b, window, on_return);
}

// Every block (dual: every pair): on_block(const BlockInfo&) -> bool; when true, the block's
// non-zero returns go to on_return as in for_block_returns.
template <typename BlockFn, typename ReturnFn>
inline void for_each_return(const DataPacket& p, BlockFn&& on_block, ReturnFn&& on_return) {
  const std::size_t stride = p.dual() ? 2 : 1;
  for (std::size_t b = 0; b < kBlocksPerPacket; b += stride) {
    const BlockInfo info{static_cast<std::uint8_t>(b), p.azimuth_cdeg[b], p.step_cdeg[b]};
    if (on_block(info)) for_block_returns(p, b, kOpenWindow, on_return);
  }
}

// --- Position packets -------------------------------------------------------------------------

enum class PpsStatus : std::uint8_t { kAbsent = 0, kSynchronizing = 1, kLocked = 2, kError = 3 };
const char* pps_status_name(PpsStatus s);

// Byte offsets in the 512-byte position packet (found in the MRPT capture, matching the VLP-16
// manual): 198 unused bytes, timestamp u32 LE, PPS status, 3 reserved, NMEA text (<= 128 bytes).
inline constexpr std::size_t kPositionTimestampOffset = 198;
inline constexpr std::size_t kPositionPpsOffset = 202;
inline constexpr std::size_t kPositionNmeaOffset = 206;
inline constexpr std::size_t kPositionNmeaMax = 128;

struct PositionPacket {
  std::uint32_t timestamp_us = 0;
  PpsStatus pps = PpsStatus::kAbsent;
  const char* nmea = nullptr;     // into the payload; without "\r\n"; nullptr when empty
  std::uint8_t nmea_length = 0;
  bool gprmc = false;             // the sentence is $GPRMC (or $GNRMC) and parsed below
  bool fix_valid = false;         // RMC status 'A'
  std::uint32_t utc_ms_of_day = 0;  // hhmmss.ss of the RMC sentence, in ms since midnight
  std::uint32_t date_ddmmyy = 0;
};

// Validates a position packet. An empty NMEA field (no GPS connected) is fine; a present sentence
// must be terminated and carry a correct "*HH" checksum.
Status parse_position_packet(ByteSpan payload, PositionPacket* out, Vlp16Counters* counters);

// XOR of the characters between '$' and '*' (the NMEA checksum); false if the text has no
// well-formed "$...*HH" with two hex digits.
bool nmea_checksum_ok(const char* text, std::size_t length);

}  // namespace lxg
