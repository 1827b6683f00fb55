// sweep: frame assembly (see sweep.h for the contract and the azimuth bookkeeping).
#include "lxguard/ingest/sweep.h"

#include <cstring>

namespace lxg {
namespace {

constexpr std::int32_t kTurn = kFullTurnCdeg;
constexpr std::uint64_t kMaxPacketGapUs = 1000000;

std::uint16_t rpm_of(std::uint64_t daz_cdeg, std::uint64_t dt_us) {
  if (dt_us == 0) return 0;
  // turns per minute = (daz / 36000) / (dt / 60e6) = daz * 5000 / (3 dt), rounded.
  const std::uint64_t rpm = (daz_cdeg * 10000 + 3 * dt_us) / (6 * dt_us);
  return static_cast<std::uint16_t>(rpm > 65535 ? 65535 : rpm);
}

// Packets missing in a gap of `gap` where one packet takes `per_packet` (0: unknown):
// round(gap / per_packet) - 1, at least 0. Nearly every gap is one packet, which needs no division
// (none in hardware on the Cortex-A5).
std::uint32_t missing_packets(std::uint32_t gap, std::uint32_t per_packet) {
  if (per_packet == 0) return 0;
  const std::uint32_t rounded = gap + per_packet / 2;
  if (rounded < 2 * per_packet) return 0;
  return rounded / per_packet - 1;
}

}  // namespace

Status Sweep::configure(const SweepConfig& config, Span<Point> buffer) {
  if (!config.fov.valid()) return Status(StatusCode::kInvalidArgument, "sweep: fov_cdeg values must be 0..35999");
  if (!config.crop.valid()) return Status(StatusCode::kInvalidArgument, "sweep: cr_mm has a min above its max");
  if (buffer.empty()) return Status(StatusCode::kInvalidArgument, "sweep: empty frame buffer");
  if (!LXG_WIDE_POINTS && !config.crop.within(kMaxPointCoordMm))
    return Status(StatusCode::kInvalidArgument,
                  "sweep: cr_mm (with the range gate's guard band) beyond the points' +-" LXG_STRINGIFY(
                      LXG_POINT_COORD_LIMIT_MM) " mm (16-bit coordinates; LXG_WIDE_POINTS=1 for more)");
  config_ = config;
  width_cdeg_ = static_cast<std::int32_t>(config.fov.width_cdeg());
  buffer_ = buffer;
  counters_ = Vlp16Counters{};
  events_.clear();
  reset();
  return Status::ok();
}

void Sweep::reset() {
  buffer_count_ = 0;
  spill_count_ = 0;
  emitted_this_call_ = false;
  out_ = Frame{};
  id_.reset();
  geometry_model_ = Model::kUnknown;
  have_held_ = false;
  have_prev_ = false;
  rotation_ = 0;
  stream_daz_cdeg_ = 0;
  stream_dt_us_ = 0;
  state_ = FrameState::kIdle;
  cur_ = FrameStats{};
  frames_completed_ = 0;
}

Status Sweep::model_status() const {
  if (id_.state() == IdState::kRefused) return Status(StatusCode::kUnsupported, id_.reason());
  return Status::ok();
}

std::uint16_t Sweep::stream_rpm() const { return rpm_of(stream_daz_cdeg_, stream_dt_us_); }

// The frame returned by the previous call is released: the points decoded after it (spill) move
// to the front of the buffer.
void Sweep::begin_call() {
  if (!emitted_this_call_) return;
  emitted_this_call_ = false;
  out_ = Frame{};
  const std::size_t n = spill_count_ < buffer_.size() ? spill_count_ : buffer_.size();
  std::memcpy(static_cast<void*>(buffer_.data()), spill_, n * sizeof(Point));
  if (spill_count_ > n) {
    cur_.points_dropped += static_cast<std::uint32_t>(spill_count_ - n);
    cur_.points -= static_cast<std::uint32_t>(spill_count_ - n);
  }
  buffer_count_ = n;
  spill_count_ = 0;
}

void Sweep::complete_frame(bool discontinuity) {
  cur_.index = frames_completed_++;
  cur_.ended_by_discontinuity = discontinuity;
  cur_.rpm = rpm_of(frame_daz_cdeg_, frame_dt_us_);
  if (cur_.covered_cdeg > static_cast<std::uint32_t>(width_cdeg_)) cur_.covered_cdeg = static_cast<std::uint32_t>(width_cdeg_);
  cur_.coverage_pct = static_cast<std::uint16_t>(cur_.covered_cdeg * 100u / static_cast<std::uint32_t>(width_cdeg_));
  if (!emitted_this_call_) {
    out_.points = Span<const Point>(buffer_.data(), buffer_count_);
    out_.stats = cur_;
    emitted_this_call_ = true;
    events_.add(SweepEvent::kFrames);
  } else {
    // A second frame within one call: its points are the spill; it cannot be returned.
    events_.add(SweepEvent::kFramesDropped);
    spill_count_ = 0;
  }
  state_ = FrameState::kDone;
  cur_ = FrameStats{};
}

void Sweep::open_frame(const DataPacket& p) {
  state_ = FrameState::kCollecting;
  cur_ = FrameStats{};
  cur_.t_us = p.timestamp_us;
  cur_.rotation = rotation_;
  cur_.model = id_.model();
  cur_.mode = p.mode;
  cur_.packets = 1;
  cur_.lost_packets = packet_lost_;  // a gap just before the window counts against it
  packet_lost_ = 0;
  packet_counted_ = true;
  covered_until_ = packet_continued_ ? 0 : -1;
  frame_daz_cdeg_ = 0;
  frame_dt_us_ = 0;
}

void Sweep::advance_rotation() {
  if (state_ == FrameState::kCollecting) complete_frame(false);
  state_ = FrameState::kIdle;
  ++rotation_;
}

// Window azimuth seen, [lo, hi) in window offsets. Gaps up to one block step (+2 cdeg) are the
// sensor's azimuth jitter between packets, not missing data; a lost packet leaves 12 steps.
// (Inlined into its one caller: called per block.)
__attribute__((always_inline)) inline void Sweep::account_coverage(std::int32_t lo, std::int32_t hi, std::int32_t step) {
  if (lo < 0) lo = 0;
  if (hi > width_cdeg_) hi = width_cdeg_;
  if (hi <= lo) return;
  if (covered_until_ < 0) covered_until_ = lo;  // a stream starting inside the window: no tolerance
  if (lo > covered_until_ && lo - covered_until_ <= step + 2) lo = covered_until_;
  if (lo < covered_until_) lo = covered_until_;
  if (cur_.covered_cdeg == 0) cur_.first_azimuth_cdeg = static_cast<std::uint16_t>((config_.fov.start_cdeg + lo) % kTurn);
  if (hi > lo) cur_.covered_cdeg += static_cast<std::uint32_t>(hi - lo);
  if (hi > covered_until_) {
    covered_until_ = hi;
    cur_.last_azimuth_cdeg = static_cast<std::uint16_t>((config_.fov.start_cdeg + hi - 1) % kTurn);
  }
}

// The one place a decoded return becomes a Point (every decode path stores through it).
static __attribute__((always_inline)) inline void store_point(Point* pt, std::int32_t x, std::int32_t y, std::int32_t z,
                                                       std::uint32_t raw, std::uint32_t az, std::uint32_t laser,
                                                       std::uint8_t refl, ReturnKind kind) {
#if LXG_WIDE_POINTS
  pt->x_mm = static_cast<PointCoord>(x);  // inside the crop, which fits PointCoord (configure)
  pt->y_mm = static_cast<PointCoord>(y);
  pt->z_mm = static_cast<PointCoord>(z);
  pt->distance_mm = 2u * raw;
  pt->azimuth_cdeg = static_cast<std::uint16_t>(az);
  pt->laser = static_cast<std::uint8_t>(laser);
  pt->reflectivity = refl;
  pt->return_kind = kind;
#else
  // One store of the packed word (point.h). raw <= 65535 and laser <= 15: the masks change nothing.
  const CompactPointWords w{static_cast<PointCoord>(x), static_cast<PointCoord>(y), static_cast<PointCoord>(z),
                            static_cast<std::uint16_t>(az),
                            compact_point_word((2u * raw) & 0x3FFFFu, laser & 15u, kind, refl)};
  std::memcpy(static_cast<void*>(pt), &w, sizeof w);
#endif
}

// Decodes one block (pair) into the current frame. kFilter: keep only returns whose window
// offset d_lo + delta is in [lo_limit, hi_limit) (blocks on a window edge). kPose: apply the pose.
// The window skips, before any arithmetic, the distances that cannot reach the crop box.
template <bool kFilter, bool kPose>
static inline void decode_block(const DataPacket& p, std::size_t b, std::int32_t d_lo, std::int32_t lo_limit,
                                std::int32_t hi_limit, const LaserGeometry& g, const DistanceWindow& window,
                                const SweepConfig& cfg, Point* base,
                                std::size_t* count, std::size_t cap, FrameStats* st) {
  std::size_t n = *count;
  std::uint32_t returns = 0, dropped = 0;
  const CropBox crop = cfg.crop;
  // always_inline: the per-return body must be part of the channel loop (GCC, especially at -Os,
  // otherwise calls it per return and goes through memory for every field).
  for_block_returns(p, b, window, [&](const Return& r) __attribute__((always_inline)) {
    if (kFilter) {
      const std::int32_t d = d_lo + r.delta_cdeg;
      if (d < lo_limit || d >= hi_limit) return;
    }
    ++returns;
    std::int32_t x, y, z;
    if (kPose) {
      apply_pose(cfg.pose, spherical_to_q8(g, r.raw_distance, r.laser, r.azimuth_cdeg), &x, &y, &z);
    } else {
      spherical_to_mm(g, r.raw_distance, r.laser, r.azimuth_cdeg, &x, &y, &z);
    }
    if (!crop.contains(x, y, z)) return;
    if (n == cap) {
      ++dropped;
      return;
    }
    store_point(&base[n++], x, y, z, r.raw_distance, r.azimuth_cdeg, r.laser, r.reflectivity, r.kind);
  });
  st->points += static_cast<std::uint32_t>(n - *count);
  st->returns += returns;
  st->points_dropped += dropped;
  *count = n;
}

// Smallest raw distance in 1..65535 for which `holds` (false below it, true from it on); 65536
// when none.
template <typename Pred>
static std::uint32_t first_raw(Pred&& holds) {
  std::uint32_t lo = 1, hi = 65536;  // the answer is in [lo, hi]
  while (lo < hi) {
    const std::uint32_t mid = (lo + hi) / 2;
    if (holds(mid)) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

// The no-pose records: the geometry, and the window intersected with the raw distances whose z is
// in [z_min, z_max]. z_mm_of is monotonic in raw for a fixed laser (the sign of sin2 is fixed),
// so those distances are one interval, found by bisection on the very formula the decode uses.
static void fill_laser_terms(const LaserGeometry& g, const DistanceWindow& window, const CropBox& crop,
                             LaserTerms terms[kLasers]) {
  for (std::size_t l = 0; l < kLasers; ++l) {
    LaserTerms& t = terms[l];
    t.cos2_hi = static_cast<std::uint32_t>(g.cos2_q24[l]) >> 16;
    t.cos2_lo = static_cast<std::uint32_t>(g.cos2_q24[l]) & 0xFFFFu;
    t.sin2_q24 = g.sin2_q24[l];
    t.z_bias_q24 = g.z_bias_q24[l];
    const auto z = [&](std::uint32_t raw) { return z_mm_of(raw, t.sin2_q24, t.z_bias_q24); };
    std::uint32_t a, b_end;  // z inside for raw in [a, b_end)
    if (t.sin2_q24 >= 0) {
      a = first_raw([&](std::uint32_t r) { return z(r) >= crop.z_min_mm; });
      b_end = first_raw([&](std::uint32_t r) { return z(r) > crop.z_max_mm; });
    } else {
      a = first_raw([&](std::uint32_t r) { return z(r) <= crop.z_max_mm; });
      b_end = first_raw([&](std::uint32_t r) { return z(r) < crop.z_min_mm; });
    }
    const std::uint32_t lo = a > window.lo[l] ? a : window.lo[l];
    const std::uint32_t window_end = static_cast<std::uint32_t>(window.lo[l]) + window.span[l] + 1;
    const std::uint32_t end = b_end < window_end ? b_end : window_end;
    if (lo < end) {
      t.window_lo = lo;
      t.window_span = end - 1 - lo;
    } else {
      t.window_lo = 0x10000;  // above every raw distance: nothing passes
      t.window_span = 0;
    }
  }
}

// decode_block<false, false> written out for the common case (no pose, the block inside the
// window, no azimuth or clock wrap inside it), where nearly every return of a dense scene goes:
// the same returns, points and order (test_sweep compares them with geom's formulas), but one
// per-laser record with the z test folded into the window, the block step's azimuth offsets from
// a table, x and y tested as soon as they are known (a point carries no time of its own). A
// channel (dual: both of its records) outside the window costs its loads and compares, nothing
// more: most of the returns of a scene larger than the CR end there. Through the generic lambda
// GCC spills most of the per-return state (about 100 instructions per return on the Cortex-A5
// build).
template <bool kDual>
static void decode_block_plain(const DataPacket& p, std::size_t b, const LaserTerms* terms,
                               const std::uint8_t* delta, const CropBox& crop, Point* base,
                               std::size_t* count, FrameStats* st) {
  const std::uint8_t* rec = p.bytes + record_offset(b, 0);
  const std::uint32_t az_block = p.azimuth_cdeg[b];
  const std::uint32_t x_lo = static_cast<std::uint32_t>(crop.x_min_mm);
  const std::uint32_t x_span = static_cast<std::uint32_t>(crop.x_max_mm) - x_lo;
  const std::uint32_t y_lo = static_cast<std::uint32_t>(crop.y_min_mm);
  const std::uint32_t y_span = static_cast<std::uint32_t>(crop.y_max_mm) - y_lo;
  Point* const first = base + *count;
  Point* o = first;  // the caller made room for every return of the block
  // Returns = kept + cut by x or y: counted on the rejecting side, which is rare in a dense scene.
  std::uint32_t cut = 0;
  // x_mm_of and y_mm_of with a base of their own for the cosines (one load each, no offset).
  const std::int32_t* const sin_q30 = kSinQ30;
  const std::int32_t* const cos_q30 = kSinQ30 + 9000;
  const auto emit = [&](std::uint32_t raw, const LaserTerms& l, std::uint32_t laser, std::uint32_t az,
                        std::uint8_t refl, ReturnKind kind) __attribute__((always_inline)) {
    const std::int32_t rxy = rxy_q8_split(raw, l.cos2_hi, l.cos2_lo);
    const std::int32_t x = round_shift_38(static_cast<std::int64_t>(rxy) * sin_q30[az]);
    if (static_cast<std::uint32_t>(x) - x_lo > x_span) {
      ++cut;
      return;
    }
    const std::int32_t y = round_shift_38(static_cast<std::int64_t>(rxy) * cos_q30[az]);
    if (static_cast<std::uint32_t>(y) - y_lo > y_span) {
      ++cut;
      return;
    }
    // z is inside: the window holds only those distances.
    store_point(o++, x, y, z_mm_of(raw, l.sin2_q24, l.z_bias_q24), raw, az, laser, refl, kind);
  };
  // Channel ch = seq + laser (two firing sequences of 16 lasers): the laser's record is a pointer
  // that steps with the channel.
  if constexpr (!kDual) {
    const ReturnKind kind = p.mode == ReturnMode::kLast ? ReturnKind::kLast : ReturnKind::kStrongest;
    for (std::size_t seq = 0; seq < kChannelsPerBlock; seq += kLasers) {
      const LaserTerms* l = terms;
      const std::uint8_t* d = delta + seq;
      // Unrolled: a channel outside the window is then its load and compare.
#pragma GCC unroll 16
      for (std::uint32_t laser = 0; laser < kLasers; ++laser, ++l, rec += kRecordBytes) {
        const std::uint32_t raw = load_le16(rec);
        if (raw - l->window_lo <= l->window_span)  // unsigned: below the window wraps high
          emit(raw, *l, laser, az_block + d[laser], rec[2], kind);  // < 36000: the caller checked the block
      }
    }
  } else {
    // As for_block_returns_mode<true>: the even block holds the last return, the odd one the
    // strongest (or the second strongest); identical records are one return. Unrolled too: a
    // channel outside the window is then its two loads and compares.
    for (std::size_t seq = 0; seq < kChannelsPerBlock; seq += kLasers) {
      const LaserTerms* l = terms;
      const std::uint8_t* d = delta + seq;
#pragma GCC unroll 16
      for (std::uint32_t laser = 0; laser < kLasers; ++laser, ++l, rec += kRecordBytes) {
        const std::uint32_t raw = load_le16(rec), raw2 = load_le16(rec + kBlockBytes);  // next block
        const std::uint32_t lo = l->window_lo, span = l->window_span;
        const bool in = raw - lo <= span, in2 = raw2 - lo <= span;
        if (!in && !in2) continue;
        const std::uint8_t refl = rec[2], refl2 = rec[kBlockBytes + 2];
        const std::uint32_t az = az_block + d[laser];
        if (raw == raw2 && refl == refl2) {  // one return (then in == in2): the common case, on its own path
          emit(raw, *l, laser, az, refl, ReturnKind::kLastAndStrongest);
          continue;
        }
        if (in) emit(raw, *l, laser, az, refl, ReturnKind::kLast);
        if (in2) emit(raw2, *l, laser, az, refl2, (raw == 0 || refl2 > refl) ? ReturnKind::kStrongest : ReturnKind::kSecond);
      }
    }
  }
  const auto kept = static_cast<std::uint32_t>(o - first);
  st->points += kept;
  st->returns += kept + cut;
  *count += kept;
}

// Packet-to-packet accounting: whether p continues the stream (else a discontinuity closes the
// frame), and since the previous packet the window offset, azimuth, time and lost packets.
// (Inlined: once per packet, and out of line it costs 0.4 % of the decode on the ARM build.)
__attribute__((always_inline)) inline Sweep::Continuity Sweep::follow_stream(const DataPacket& p) {
  Continuity c;
  if (!have_prev_) return c;
  std::int32_t fwd = static_cast<std::int32_t>(p.azimuth_cdeg[0]) - prev_last_az_;
  if (fwd < 0) fwd += kTurn;
  if (fwd >= kTurn / 2) {
    events_.add(SweepEvent::kDiscontinuities);
    if (state_ == FrameState::kCollecting) complete_frame(true);
    state_ = FrameState::kIdle;
    have_prev_ = false;
    return c;
  }
  c.continued = true;
  c.d0 = prev_last_d_ + fwd;
  std::int64_t t = static_cast<std::int64_t>(p.timestamp_us) - prev_ts_us_;
  if (t < 0) t += kLidarHourUs;
  c.dt = static_cast<std::uint64_t>(t);
  std::int32_t a = static_cast<std::int32_t>(p.azimuth_cdeg[0]) - prev_az0_;
  if (a < 0) a += kTurn;
  c.daz = static_cast<std::uint64_t>(a);
  // Less than half a turn of azimuth cannot take more than a second even at 300 rpm: a
  // longer gap is the clock being set (PPS lock acquired), so the azimuth alone counts.
  if (c.dt > kMaxPacketGapUs) {
    events_.add(SweepEvent::kClockJumps);
    c.dt = 0;
    c.daz = 0;
  }
  // c.dt <= 1 s here, so the gap in ns fits 32 bits; the azimuth gap (even across a clock jump)
  // is below a turn.
  const std::uint32_t lost_t = missing_packets(static_cast<std::uint32_t>(c.dt) * 1000u, p.period_ns());
  const std::uint32_t lost_a = missing_packets(static_cast<std::uint32_t>(a), prev_span_cdeg_);
  std::uint32_t lost = lost_t > lost_a ? lost_t : lost_a;
  if (lost > 0xFFFFFF) lost = 0xFFFFFF;
  packet_lost_ = lost;
  events_.add(SweepEvent::kLostPackets, packet_lost_);
  stream_daz_cdeg_ += c.daz;
  stream_dt_us_ += c.dt;
  return c;
}

// Block b's returns inside the window ([lo, hi) its azimuth span as window offsets), into the
// frame buffer (or the spill, once this call emitted a frame), by the cheapest path that is exact.
// (Out of line: inlined, the per-return paths get fewer registers: +1.5 % ARM instructions.)
void Sweep::decode_in_window(const DataPacket& p, std::size_t b, std::int32_t lo, std::int32_t hi) {
  if (!emitted_this_call_ && buffer_.size() - buffer_count_ < kMaxBlockReturns) make_room();
  const std::int32_t width = width_cdeg_;
  const bool edge = lo < 0 || hi > width;
  Point* base = emitted_this_call_ ? spill_ : buffer_.data();
  std::size_t* count = emitted_this_call_ ? &spill_count_ : &buffer_count_;
  const std::size_t cap = emitted_this_call_ ? kSpillPoints : buffer_.size();
  const bool pose = !config_.pose.identity;
  if (edge) {
    if (pose) decode_block<true, true>(p, b, lo, 0, width, geometry_, window_, config_, base, count, cap, &cur_);
    else decode_block<true, false>(p, b, lo, 0, width, geometry_, window_, config_, base, count, cap, &cur_);
    return;
  }
  if (pose) {
    decode_block<false, true>(p, b, lo, 0, width, geometry_, window_, config_, base, count, cap, &cur_);
    return;
  }
  const std::uint8_t* delta = kAzimuthDeltas.cdeg[p.step_cdeg[b]];  // step <= 200: checked
  // The fast path needs room for every return of the block (it has no drop test) and no wrap
  // inside it: the last channel has the block's largest azimuth offset and firing time.
  // Otherwise (a frame buffer nearly full, a block at 0 deg or at the hour) the generic path.
  const std::size_t most = (p.dual() ? 2 : 1) * kChannelsPerBlock;
  const std::uint32_t last_t_us = p.timestamp_us + kFiringTables.offset_us[p.dual() ? b + 1 : 2 * b + 1][kLasers - 1];
  const bool slow = cap - *count < most || p.azimuth_cdeg[b] + delta[kChannelsPerBlock - 1] >= kFullTurnCdeg ||
                    last_t_us >= kLidarHourUs;
  if (slow)
    decode_block<false, false>(p, b, lo, 0, width, geometry_, window_, config_, base, count, cap, &cur_);
  else if (p.dual())
    decode_block_plain<true>(p, b, terms_, delta, config_.crop, base, count, &cur_);
  else
    decode_block_plain<false>(p, b, terms_, delta, config_.crop, base, count, &cur_);
}

// A frame that fills the buffer: the owner packs it (set_room_maker), once per block at most.
// (Out of line: rare, and off the per-block path.)
__attribute__((noinline)) void Sweep::make_room() {
  if (room_maker_ == nullptr) return;
  const std::size_t n = room_maker_(room_context_, buffer_count_);
  if (n <= buffer_count_) buffer_count_ = n;
}

// The packet's blocks in order: rotation advances, frames opened and closed, coverage, decode.
// Returns the window offset of the last block (d0: the first block's).
std::int32_t Sweep::walk_blocks(const DataPacket& p, std::int32_t d0) {
  const std::size_t stride = p.dual() ? 2 : 1;
  const std::int32_t az0 = p.azimuth_cdeg[0];
  const std::int32_t width = width_cdeg_;
  std::int32_t lo = 0;
  for (std::size_t b = 0; b < kBlocksPerPacket; b += stride) {
    std::int32_t off = static_cast<std::int32_t>(p.azimuth_cdeg[b]) - az0;
    if (off < 0) off += kTurn;
    lo = d0 + off;
    std::int32_t hi = lo + p.step_cdeg[b];
    if (lo >= kTurn) {  // passed the window start: a new rotation
      advance_rotation();
      d0 -= kTurn;
      lo -= kTurn;
      hi -= kTurn;
    }
    for (int part = 0; part < 2; ++part) {
      // Part 0: the block in the current rotation; part 1: the block's tail past the window
      // start, after the rotation advanced in the middle of it (whole-circle windows mostly).
      if (part == 1) {
        if (hi <= kTurn) break;
        advance_rotation();
        d0 -= kTurn;
        lo -= kTurn;
        hi -= kTurn;
      }
      if (lo < width && (lo >= 0 || hi > 0) && state_ != FrameState::kDone) {
        if (state_ == FrameState::kIdle) {
          open_frame(p);
        } else if (!packet_counted_) {
          ++cur_.packets;
          packet_counted_ = true;
        }
        account_coverage(lo, hi, p.step_cdeg[b]);
        decode_in_window(p, b, lo, hi);
      }
      if (state_ == FrameState::kCollecting && hi >= width) complete_frame(false);  // left the window
    }
  }
  return lo;
}

void Sweep::process_packet(const DataPacket& p) {
  ++counters_.data_packets;
  last_mode_ = p.mode;
  packet_lost_ = 0;
  const Continuity c = follow_stream(p);
  std::int32_t d0 = c.d0;
  packet_continued_ = c.continued;
  if (!c.continued) {
    d0 = static_cast<std::int32_t>(config_.fov.offset_cdeg(p.azimuth_cdeg[0]));
    state_ = FrameState::kIdle;
  }
  if (state_ == FrameState::kCollecting && c.continued) {
    cur_.lost_packets += packet_lost_;
    packet_lost_ = 0;
    frame_daz_cdeg_ += c.daz;
    frame_dt_us_ += c.dt;
  }
  packet_counted_ = false;

  const std::size_t stride = p.dual() ? 2 : 1;
  const std::int32_t az0 = p.azimuth_cdeg[0];
  // A packet wholly between the window's end and the next rotation (most packets of a narrow
  // window), with no frame open, changes nothing but the stream state: walk_blocks would find no
  // block to decode, no frame to close and no rotation to advance.
  const std::size_t last = kBlocksPerPacket - stride;
  std::int32_t off_last = static_cast<std::int32_t>(p.azimuth_cdeg[last]) - az0;
  if (off_last < 0) off_last += kTurn;
  const std::int32_t lo_last = d0 + off_last;
  const bool passes_by = state_ != FrameState::kCollecting && d0 >= width_cdeg_ && lo_last < kTurn &&
                         lo_last + p.step_cdeg[last] <= kTurn;
  const std::int32_t lo = passes_by ? lo_last : walk_blocks(p, d0);
  have_prev_ = true;
  prev_last_d_ = lo;
  prev_last_az_ = p.azimuth_cdeg[kBlocksPerPacket - 1];
  prev_az0_ = p.azimuth_cdeg[0];
  prev_ts_us_ = p.timestamp_us;
  prev_span_cdeg_ = p.span_cdeg();
}

void Sweep::decode_known(const DataPacket& p) {
  if (geometry_model_ != id_.model()) {
    const LaserGeometry* g = laser_geometry(id_.model());
    if (!g) return;  // unreachable: kKnown implies a decodable model
    geometry_ = with_vertical_offsets(*g, config_.vertical_offset_mm);
    window_ = make_distance_window(geometry_, config_.crop, config_.pose);
    fill_laser_terms(geometry_, window_, config_.crop, terms_);
    geometry_model_ = id_.model();
  }
  process_packet(p);
}

void Sweep::set_crop(const CropBox& crop) {
  if (crop == config_.crop) return;
  config_.crop = crop;
  if (geometry_model_ != Model::kUnknown) {  // else decode_known derives them with the geometry
    window_ = make_distance_window(geometry_, config_.crop, config_.pose);
    fill_laser_terms(geometry_, window_, config_.crop, terms_);
  }
  if (state_ == FrameState::kCollecting) cur_.crop_changed = true;
}

FeedResult Sweep::feed(ByteSpan payload) {
  begin_call();
  FeedResult res;
  DataPacket p;
  res.status = parse_data_packet(payload, &p, &counters_);
  if (!res.status) return res;
  if (p.product != id_.product() && (id_.state() != IdState::kPending || have_held_)) {
    // Another sensor, or one reconfigured: close what we have and identify it again.
    if (id_.state() != IdState::kPending) events_.add(SweepEvent::kModelChanges);
    if (have_held_) counters_.dropped.add(Vlp16Drop::kIdentifying);
    have_held_ = false;
    if (state_ == FrameState::kCollecting) complete_frame(true);
    state_ = FrameState::kIdle;
    have_prev_ = false;
  }
  const IdState st = id_.observe(p);
  if (st == IdState::kRefused) {
    counters_.dropped.add(Vlp16Drop::kUnsupportedModel, have_held_ ? 2 : 1);
    have_held_ = false;
    res.status = Status(StatusCode::kUnsupported, id_.reason());
  } else if (st == IdState::kPending) {
    if (have_held_) counters_.dropped.add(Vlp16Drop::kIdentifying);  // the older one
    std::memcpy(held_, payload.data(), kVlp16PacketBytes);
    have_held_ = true;
  } else {
    if (have_held_) {
      have_held_ = false;
      DataPacket h;
      if (parse_data_packet(ByteSpan(held_, kVlp16PacketBytes), &h, &counters_)) decode_known(h);
    }
    decode_known(p);
  }
  res.frame = emitted_this_call_ ? &out_ : nullptr;
  return res;
}

Status Sweep::feed_position(ByteSpan payload, PositionPacket* out) {
  return parse_position_packet(payload, out, &counters_);
}

const Frame* Sweep::flush() {
  begin_call();
  if (have_held_) {
    counters_.dropped.add(Vlp16Drop::kIdentifying);
    have_held_ = false;
  }
  if (state_ == FrameState::kCollecting) complete_frame(true);
  state_ = FrameState::kIdle;
  have_prev_ = false;
  return emitted_this_call_ ? &out_ : nullptr;
}

}  // namespace lxg
