// vlp16: packet validation, model identification and position packets (see vlp16.h).
#include "lxguard/ingest/vlp16.h"

namespace lxg {
namespace {

// A packet that breaks the format. (Another sensor's stream is the sweep's verdict, counted
// there as kUnsupportedModel: one packet alone cannot tell.)
Status drop(Vlp16Counters* c, Vlp16Drop reason, const char* text) {
  c->dropped.add(reason);
  return Status(StatusCode::kMalformed, text);
}

constexpr FiringTables make_firing_tables() {
  FiringTables t{};
  for (std::size_t ch = 0; ch < kChannelsPerBlock; ++ch)
    t.slot[ch] = static_cast<std::uint8_t>((ch >> 4) * (kSequenceNs / kFiringNs) + (ch & 15));
  for (std::size_t seq = 0; seq < 2 * kBlocksPerPacket; ++seq)
    for (std::size_t laser = 0; laser < kLasers; ++laser)
      t.offset_us[seq][laser] = static_cast<std::uint16_t>((seq * kSequenceNs + laser * kFiringNs + 500) / 1000);
  return t;
}

constexpr AzimuthDeltaTable make_azimuth_deltas(const FiringTables& f) {
  AzimuthDeltaTable t{};
  for (std::uint32_t step = 0; step <= kMaxBlockStepCdeg; ++step)
    for (std::size_t ch = 0; ch < kChannelsPerBlock; ++ch)
      t.cdeg[step][ch] = static_cast<std::uint8_t>(interpolate_delta_slot(step, f.slot[ch]));
  return t;
}

// |a - b| <= tol for microsecond periods.
constexpr bool near(std::uint32_t a, std::uint32_t b, std::uint32_t tol) {
  return a > b ? a - b <= tol : b - a <= tol;
}

}  // namespace

constexpr FiringTables kFiringTablesValue = make_firing_tables();
const FiringTables kFiringTables = kFiringTablesValue;
constexpr AzimuthDeltaTable kAzimuthDeltasValue = make_azimuth_deltas(kFiringTablesValue);
const AzimuthDeltaTable kAzimuthDeltas = kAzimuthDeltasValue;
static_assert(interpolate_delta_slot(kMaxBlockStepCdeg, 39) <= 255, "the deltas fit a byte");
static_assert(kSequenceNs == 24 * kFiringNs && kBlockNs == kSlotsPerBlock * kFiringNs);
static_assert(kFiringTablesValue.slot[31] == 39, "channel 31 fires in slot 24 + 15 of 48");
static_assert(kFiringTablesValue.offset_us[23][15] == 1306, "last firing 1306 us after the first");

const char* model_name(Model m) {
  switch (m) {
    case Model::kVlp16: return "VLP-16";
    case Model::kPuckHiRes: return "Puck Hi-Res";
    case Model::kHdl32e: return "HDL-32E";
    case Model::kVlp32c: return "VLP-32C";
    case Model::kOther: return "other";
    case Model::kUnknown: break;
  }
  return "unknown";
}

const char* return_mode_name(ReturnMode m) {
  switch (m) {
    case ReturnMode::kStrongest: return "strongest";
    case ReturnMode::kLast: return "last";
    case ReturnMode::kDual: return "dual";
  }
  return "?";
}

const char* pps_status_name(PpsStatus s) {
  switch (s) {
    case PpsStatus::kAbsent: return "absent";
    case PpsStatus::kSynchronizing: return "synchronizing";
    case PpsStatus::kLocked: return "locked";
    case PpsStatus::kError: return "error";
  }
  return "?";
}

std::uint32_t DataPacket::span_cdeg() const {
  std::uint32_t last = kBlocksPerPacket - 1;
  const std::uint32_t step_last = step_cdeg[last];
  std::int32_t d = static_cast<std::int32_t>(azimuth_cdeg[last]) - azimuth_cdeg[0];
  if (d < 0) d += kFullTurnCdeg;
  return static_cast<std::uint32_t>(d) + step_last;
}

Status parse_data_packet(ByteSpan payload, DataPacket* out, Vlp16Counters* counters) {
  if (payload.size() != kVlp16PacketBytes)
    return drop(counters, Vlp16Drop::kBadSize, "vlp16: data packet is not 1206 bytes");
  const std::uint8_t* b = payload.data();
  DataPacket p;
  p.bytes = b;
  for (std::size_t i = 0; i < kBlocksPerPacket; ++i) {
    const std::uint8_t* blk = b + i * kBlockBytes;
    if (load_le16(blk) != kBlockFlag) return drop(counters, Vlp16Drop::kBadBlockFlag, "vlp16: block flag is not FF EE");
    std::uint16_t az = load_le16(blk + 2);
    if (az > kFullTurnCdeg) return drop(counters, Vlp16Drop::kBadAzimuth, "vlp16: block azimuth above 36000");
    if (az == kFullTurnCdeg) az = 0;  // seen in real captures: the same direction as 0
    p.azimuth_cdeg[i] = az;
  }
  const std::uint8_t mode = b[kReturnModeOffset];
  if (mode != 0x37 && mode != 0x38 && mode != 0x39)
    return drop(counters, Vlp16Drop::kBadReturnMode, "vlp16: unknown return mode byte");
  p.mode = static_cast<ReturnMode>(mode);
  p.product = b[kProductOffset];
  p.timestamp_us = load_le32(b + kTimestampOffset);
  if (p.timestamp_us >= kLidarHourUs)
    return drop(counters, Vlp16Drop::kBadTimestamp, "vlp16: timestamp beyond one hour");
  // Block advances; dual pairs must repeat their azimuth.
  const std::size_t stride = p.dual() ? 2 : 1;
  if (p.dual())
    for (std::size_t i = 0; i < kBlocksPerPacket; i += 2)
      if (p.azimuth_cdeg[i] != p.azimuth_cdeg[i + 1])
        return drop(counters, Vlp16Drop::kDualPairMismatch, "vlp16: dual-return pair with two azimuths");
  std::uint16_t step = 0;
  for (std::size_t i = 0; i + stride < kBlocksPerPacket; i += stride) {
    std::int32_t d = static_cast<std::int32_t>(p.azimuth_cdeg[i + stride]) - p.azimuth_cdeg[i];
    if (d < 0) d += kFullTurnCdeg;
    if (d > kMaxBlockStepCdeg) return drop(counters, Vlp16Drop::kAzimuthJump, "vlp16: azimuth jumps inside the packet");
    step = static_cast<std::uint16_t>(d);
    p.step_cdeg[i] = step;
    if (stride == 2) p.step_cdeg[i + 1] = step;
  }
  for (std::size_t i = kBlocksPerPacket - stride; i < kBlocksPerPacket; ++i) p.step_cdeg[i] = step;
  *out = p;
  return Status::ok();
}

void layout_agreement(const DataPacket& p, std::uint32_t* agree, std::uint32_t* pairs) {
  std::uint32_t a = 0, n = 0;
  for (std::size_t blk = 0; blk < kBlocksPerPacket; ++blk) {
    const std::uint8_t* rec = p.bytes + record_offset(blk, 0);
    for (std::size_t c = 0; c < 16; ++c) {
      const std::uint32_t d1 = load_le16(rec + 3 * c);
      const std::uint32_t d2 = load_le16(rec + 3 * (c + 16));
      if (!d1 || !d2) continue;
      ++n;
      const std::uint32_t hi = d1 > d2 ? d1 : d2;
      const std::uint32_t diff = d1 > d2 ? d1 - d2 : d2 - d1;
      if (diff * 10 <= hi) ++a;
    }
  }
  *agree = a;
  *pairs = n;
}

IdState ModelIdentifier::observe(const DataPacket& p) {
  if (state_ != IdState::kPending || pending_ > 0 || have_prev_) {
    if (p.product != product_) reset();  // another sensor (or a reconfigured one): start again
  }
  if (state_ != IdState::kPending) return state_;
  product_ = p.product;
  switch (p.product) {
    case kProductVlp16:
      model_ = Model::kVlp16;
      state_ = IdState::kKnown;
      reason_ = "ok";
      return state_;
    case kProductPuckHiRes:
      model_ = Model::kPuckHiRes;
      state_ = IdState::kKnown;
      reason_ = "ok";
      return state_;
    case kProductVlp32c:
      model_ = Model::kVlp32c;
      state_ = IdState::kRefused;
      reason_ = "VLP-32C data (product id 0x28): only the VLP-16 and Puck Hi-Res are supported";
      return state_;
    case kProductHdl32eOrVlp16:
      return decide_0x21(p);
    default:
      model_ = Model::kOther;
      state_ = IdState::kRefused;
      reason_ = "unknown product id (byte 1205): not a VLP-16 or Puck Hi-Res";
      return state_;
  }
}

IdState ModelIdentifier::decide_0x21(const DataPacket& p) {
  ++pending_;
  // Packet periods (us) of each candidate in this packet's return mode.
  const bool dual = p.dual();
  const std::uint32_t vlp_us = dual ? 664 : 1327;
  const std::uint32_t hdl_us = dual ? 276 : 553;
  if (have_prev_ && prev_mode_ == p.mode) {
    std::int64_t dt = static_cast<std::int64_t>(p.timestamp_us) - prev_ts_us_;
    if (dt < 0) dt += kLidarHourUs;
    const auto period = static_cast<std::uint32_t>(dt);
    period_us_ = period;
    if (near(period, hdl_us, 3)) {
      model_ = Model::kHdl32e;
      state_ = IdState::kRefused;
      reason_ = dual ? "HDL-32E data: product id 0x21 and a 276 us packet period (a dual-return VLP-16 sends every 664 us)"
                     : "HDL-32E data: product id 0x21 and a 553 us packet period (a VLP-16 sends every 1327 us)";
      return state_;
    }
    if (near(period, vlp_us, 4)) {
      std::uint32_t agree = 0, pairs = 0;
      layout_agreement(p, &agree, &pairs);
      // Too few pairs (an empty scene) leaves the period alone to decide.
      if (pairs < 16 || agree * 2 >= pairs) {
        model_ = Model::kVlp16;
        state_ = IdState::kKnown;
        reason_ = "ok";
        return state_;
      }
      reason_ = "product id 0x21 with a VLP-16 packet period but an HDL-32E block layout";
    } else {
      reason_ = "product id 0x21 and a packet period that matches neither a VLP-16 nor an HDL-32E";
    }
  } else {
    reason_ = "product id 0x21 (HDL-32E or VLP-16): waiting for a second packet to measure the period";
  }
  have_prev_ = true;
  prev_mode_ = p.mode;
  prev_ts_us_ = p.timestamp_us;
  if (pending_ >= kMaxPendingPackets) {
    model_ = Model::kUnknown;
    state_ = IdState::kRefused;
    reason_ = "cannot identify the sensor: product id 0x21 but neither the VLP-16 nor the HDL-32E timing";
  }
  return state_;
}

bool nmea_checksum_ok(const char* text, std::size_t length) {
  if (length < 4 || text[0] != '$') return false;
  std::uint8_t x = 0;
  std::size_t i = 1;
  for (; i < length && text[i] != '*'; ++i) x = static_cast<std::uint8_t>(x ^ static_cast<std::uint8_t>(text[i]));
  if (i + 3 != length) return false;  // exactly two hex digits after '*', nothing else
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  const int h = hex(text[i + 1]), l = hex(text[i + 2]);
  return h >= 0 && l >= 0 && ((h << 4) | l) == x;
}

namespace {

// Reads `n` decimal digits at s; -1 if any is not a digit.
std::int32_t digits(const char* s, std::size_t n) {
  std::int32_t v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (s[i] < '0' || s[i] > '9') return -1;
    v = v * 10 + (s[i] - '0');
  }
  return v;
}

// Fields of "$GPRMC,hhmmss.ss,A,lat,N,lon,E,speed,course,ddmmyy,...": time (1), status (2), date (9).
void parse_rmc(const char* s, std::size_t n, PositionPacket* out) {
  if (n < 7 || s[3] != 'R' || s[4] != 'M' || s[5] != 'C' || s[6] != ',') return;
  const char* field[10] = {};
  std::size_t len[10] = {};
  std::size_t f = 0;
  std::size_t start = 7;
  for (std::size_t i = 7; i <= n && f < 10; ++i) {
    if (i == n || s[i] == ',' || s[i] == '*') {
      field[f] = s + start;
      len[f] = i - start;
      ++f;
      start = i + 1;
      if (i < n && s[i] == '*') break;
    }
  }
  if (f < 10) return;
  out->gprmc = true;
  out->fix_valid = len[1] == 1 && field[1][0] == 'A';
  if (len[0] >= 6) {
    const std::int32_t hh = digits(field[0], 2), mm = digits(field[0] + 2, 2), ss = digits(field[0] + 4, 2);
    std::int32_t frac_ms = 0;
    if (len[0] >= 8 && field[0][6] == '.') {
      const std::size_t nd = len[0] - 7 < 3 ? len[0] - 7 : 3;
      const std::int32_t v = digits(field[0] + 7, nd);
      frac_ms = v < 0 ? -1 : v * (nd == 1 ? 100 : nd == 2 ? 10 : 1);
    }
    if (hh >= 0 && hh < 24 && mm >= 0 && mm < 60 && ss >= 0 && ss < 61 && frac_ms >= 0)
      out->utc_ms_of_day = static_cast<std::uint32_t>(((hh * 60 + mm) * 60 + ss) * 1000 + frac_ms);
  }
  if (len[8] == 6) {
    const std::int32_t d = digits(field[8], 6);
    if (d >= 0) out->date_ddmmyy = static_cast<std::uint32_t>(d);
  }
}

}  // namespace

Status parse_position_packet(ByteSpan payload, PositionPacket* out, Vlp16Counters* counters) {
  if (payload.size() != kVlp16PositionBytes)
    return drop(counters, Vlp16Drop::kBadPositionSize, "vlp16: position packet is not 512 bytes");
  const std::uint8_t* b = payload.data();
  PositionPacket p;
  p.timestamp_us = load_le32(b + kPositionTimestampOffset);
  if (p.timestamp_us >= kLidarHourUs)
    return drop(counters, Vlp16Drop::kBadTimestamp, "vlp16: position timestamp beyond one hour");
  if (b[kPositionPpsOffset] > 3) return drop(counters, Vlp16Drop::kBadPps, "vlp16: PPS status byte above 3");
  p.pps = static_cast<PpsStatus>(b[kPositionPpsOffset]);
  const char* text = reinterpret_cast<const char*>(b + kPositionNmeaOffset);
  if (text[0] != '\0') {
    std::size_t n = 0;
    while (n < kPositionNmeaMax && text[n] != '\0' && text[n] != '\r' && text[n] != '\n') ++n;
    if (n == kPositionNmeaMax || text[0] != '$')
      return drop(counters, Vlp16Drop::kBadNmea, "vlp16: NMEA sentence not terminated or not starting with '$'");
    if (!nmea_checksum_ok(text, n))
      return drop(counters, Vlp16Drop::kBadNmeaChecksum, "vlp16: NMEA checksum does not match");
    p.nmea = text;
    p.nmea_length = static_cast<std::uint8_t>(n);
    parse_rmc(text, n, &p);
  }
  ++counters->position_packets;
  *out = p;
  return Status::ok();
}

}  // namespace lxg
