// sweep: frame assembly from VLP-16 data packets for one field-of-view window.
//
// Feed every data-port UDP payload to Sweep::feed(). It validates the packet (vlp16), identifies
// the sensor model from the first packets (ModelIdentifier; a 0x21 stream's first packet is held
// back until the second one has measured the packet period, then both are decoded), converts each
// return to Cartesian mm (geom: pose, then the CR crop) and collects the kept points of the
// current rotation's window into the caller's buffer. A frame is returned as soon as the azimuth
// leaves the window (not at the end of the rotation); with the full circle (FovWindow::full()),
// frames are whole rotations split exactly where the (interpolated) azimuth passes the window
// start, which is what `lxguard decode` prints.
//
// Azimuth bookkeeping: d = azimuth measured from the window start, unwrapped within a rotation.
// A block covers [d, d + step); a return at d + delta belongs to the window when 0 <= d < width.
// A forward jump of half a turn or more between packets is a discontinuity (a restarted or
// reordered stream): the open frame is closed and the rotation restarts. The 0/36000 wrap and the
// lidar's hour wrap are modular throughout.
//
// Lost packets between two consecutive packets: max(round(dt / period) - 1, round(dazimuth /
// packet span) - 1), so a gap shows up in either the clock or the azimuth; a clock step of more
// than 1 s (the sensor's clock being set by PPS) is counted as a clock jump and only the azimuth
// counts there. RPM: azimuth advance over clock time, first packet to last packet of the frame.
//
// Memory: the caller's frame buffer plus a spill of 2 packets' points (returns decoded in the same
// call after a frame was completed, kept for the next frame) and one held packet.
// Contract: the Frame returned by feed()/flush() and its points stay valid until the next call of
// feed(), flush(), configure() or reset(). At most one frame completes per call; in the rare case
// (a hostile or restarted stream) that a second completes in the same call, it is dropped and
// counted (frames_dropped), never returned half-overwritten.
#pragma once

#include <cstddef>
#include <cstdint>

#include "lxguard/ingest/geom.h"
#include "lxguard/base/limits.h"
#include "lxguard/base/point.h"
#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/ingest/vlp16.h"

namespace lxg {

struct SweepConfig {
  FovWindow fov;                                  // config "fov_cdeg"
  CropBox crop;                                   // config "cr_mm"
  Pose pose;                                      // config "pose" (make_pose)
  std::int16_t vertical_offset_mm[kLasers] = {};  // per-laser calibration, default 0
};

struct FrameStats {
  std::uint32_t index = 0;           // frames completed since reset (dropped ones included)
  std::uint32_t rotation = 0;        // rotations seen since reset (the frame's rotation)
  std::uint32_t t_us = 0;            // lidar timestamp of the frame's first packet
  std::uint32_t packets = 0;         // packets with at least one block in the window
  std::uint32_t returns = 0;         // non-zero returns in the window, before the crop
  std::uint32_t points = 0;          // returns kept by the crop (== points.size() unless the owner packed them: set_room_maker)
  std::uint32_t points_dropped = 0;  // kept returns that did not fit the frame buffer
  std::uint32_t covered_cdeg = 0;    // azimuth of the window actually seen
  std::uint16_t coverage_pct = 0;    // floor(100 * covered / width): 100 only when all was seen
  std::uint32_t lost_packets = 0;    // estimated packets missing inside the frame
  std::uint16_t rpm = 0;             // rounded; 0 when the frame has a single packet
  std::uint16_t first_azimuth_cdeg = 0;  // first and last azimuth of the window actually covered
  std::uint16_t last_azimuth_cdeg = 0;
  Model model = Model::kUnknown;
  ReturnMode mode = ReturnMode::kStrongest;
  bool ended_by_discontinuity = false;  // closed by a jump, product change or flush()
  bool crop_changed = false;  // set_crop() was called while this frame was being collected
};

struct Frame {
  Span<const Point> points;
  FrameStats stats;
};

struct FeedResult {
  Status status;                // ok, or why this packet was dropped (counted in counters())
  const Frame* frame = nullptr; // a frame completed by this packet, or nullptr
};

enum class SweepEvent : std::uint8_t {
  kFrames = 0,       // frames returned
  kFramesDropped,    // a second frame completed within one call (see the contract above)
  kDiscontinuities,  // azimuth jumped back or by half a turn or more between packets
  kLostPackets,      // estimated from clock and azimuth gaps, whole stream
  kModelChanges,     // the product byte changed mid-stream
  kClockJumps,       // the lidar clock moved by more than 1 s between packets (set by PPS/GPS)
  kCount
};
inline constexpr const char* kSweepEventNames[static_cast<std::size_t>(SweepEvent::kCount)] = {
    "frames", "frames_dropped", "discontinuities", "lost_packets", "model_changes", "clock_jumps"};
using SweepCounters = CounterSet<SweepEvent, static_cast<std::size_t>(SweepEvent::kCount)>;

// Per-laser constants of the decode without a pose (sweep.cpp), one 32-byte record per laser so
// that the per-return path needs one base register for the window and the geometry. The window here
// is the DistanceWindow narrowed to the distances whose z (a function of the distance alone) is inside
// the crop: exact, so the z test of the crop needs no code per return. Empty: window_lo = 65536.
struct LaserTerms {
  std::uint32_t window_lo = 0x10000, window_span = 0;
  std::uint32_t cos2_hi = 0, cos2_lo = 0;  // LaserGeometry's cos2_q24 split (geom.h rxy_q8_split)
  std::int64_t z_bias_q24 = 0;             // and its z terms
  std::int32_t sin2_q24 = 0;
  std::uint32_t unused = 0;
};
static_assert(sizeof(LaserTerms) == 32, "a shift indexes the records");

class Sweep {
 public:
  static constexpr std::size_t kSpillPoints = 2 * kPointsPerPacket;
  static constexpr std::size_t kMaxBlockReturns = 2 * kChannelsPerBlock;  // a dual-return block pair

  Sweep() = default;
  Sweep(const Sweep&) = delete;
  Sweep& operator=(const Sweep&) = delete;

  // Sets the window, crop and pose and the caller's frame buffer (static; not owned), clears the
  // counters and resets.
  Status configure(const SweepConfig& config, Span<Point> buffer);
  // Forgets the stream (model, rotation, open frame); keeps configuration and counters.
  void reset();
  // Changes the crop for the blocks decoded from now on (the pipeline narrows it to the CR once
  // the range gate has learned, widens it again to recalibrate). The frame being collected keeps
  // the points it has: its FrameStats::crop_changed says that they are of two crops.
  void set_crop(const CropBox& crop);

  // The owner's packing of a frame that fills the buffer (the Pipeline's frame area): called,
  // while a frame is collected, when the buffer cannot take another block's returns
  // (kMaxBlockReturns) with the count of points the buffer holds, all of that frame; returns how
  // many slots the buffer holds after packing them (at most `count`), and the sweep goes on
  // writing after those. Null (the default): none, and what does not fit is dropped and counted
  // (FrameStats::points_dropped). Kept across configure().
  using RoomMaker = std::size_t (*)(void* context, std::size_t count);
  void set_room_maker(RoomMaker maker, void* context) {
    room_maker_ = maker;
    room_context_ = context;
  }

  // One UDP payload from the data port.
  FeedResult feed(ByteSpan payload);
  // One UDP payload from the position port (validated and counted with the same counters).
  Status feed_position(ByteSpan payload, PositionPacket* out);
  // End of the input: returns the frame being collected, if any (marked ended_by_discontinuity).
  const Frame* flush();

  const ModelIdentifier& identifier() const { return id_; }
  // Ok while the stream is a supported sensor or still being identified; the refusal otherwise.
  Status model_status() const;
  const Vlp16Counters& counters() const { return counters_; }
  const SweepCounters& events() const { return events_; }
  // Whole-stream rotation speed from every consecutive packet pair (0 until two packets).
  std::uint16_t stream_rpm() const;
  ReturnMode last_mode() const { return last_mode_; }
  const SweepConfig& config() const { return config_; }

 private:
  enum class FrameState : std::uint8_t { kIdle, kCollecting, kDone };

  void begin_call();
  struct Continuity {
    bool continued = false;   // p follows the previous packet of the stream
    std::int32_t d0 = 0;      // window offset of p's first block (when continued)
    std::uint64_t daz = 0;    // azimuth (cdeg) and time (us) since the previous packet
    std::uint64_t dt = 0;
  };
  void process_packet(const DataPacket& p);
  std::int32_t walk_blocks(const DataPacket& p, std::int32_t d0);
  Continuity follow_stream(const DataPacket& p);
  void decode_in_window(const DataPacket& p, std::size_t b, std::int32_t lo, std::int32_t hi);
  void advance_rotation();
  void complete_frame(bool discontinuity);
  void open_frame(const DataPacket& p);
  void account_coverage(std::int32_t lo, std::int32_t hi, std::int32_t step);
  void decode_known(const DataPacket& p);
  void make_room();

  SweepConfig config_;
  std::int32_t width_cdeg_ = kFullTurnCdeg;
  Span<Point> buffer_;
  std::size_t buffer_count_ = 0;
  RoomMaker room_maker_ = nullptr;
  void* room_context_ = nullptr;
  Point spill_[kSpillPoints];
  std::size_t spill_count_ = 0;
  bool emitted_this_call_ = false;
  Frame out_;

  ModelIdentifier id_;
  LaserGeometry geometry_{};
  Model geometry_model_ = Model::kUnknown;
  DistanceWindow window_ = kOpenWindow;               // make_distance_window(geometry_, crop, pose)
  LaserTerms terms_[kLasers];              // geometry_, window_ and the crop's z, per laser
  std::uint8_t held_[kVlp16PacketBytes] = {};
  bool have_held_ = false;

  // Stream continuity.
  bool have_prev_ = false;
  std::uint16_t prev_az0_ = 0;
  std::uint16_t prev_last_az_ = 0;
  std::int32_t prev_last_d_ = 0;   // d of the previous packet's last block, current rotation
  std::uint32_t prev_ts_us_ = 0;
  std::uint32_t prev_span_cdeg_ = 0;
  std::uint32_t rotation_ = 0;
  std::uint64_t stream_daz_cdeg_ = 0;
  std::uint64_t stream_dt_us_ = 0;
  ReturnMode last_mode_ = ReturnMode::kStrongest;

  // The frame being collected.
  FrameState state_ = FrameState::kIdle;
  FrameStats cur_;
  std::int32_t covered_until_ = 0;
  std::uint64_t frame_daz_cdeg_ = 0;
  std::uint64_t frame_dt_us_ = 0;
  std::uint32_t packet_lost_ = 0;      // lost packets before the packet being processed
  bool packet_counted_ = false;        // the packet being processed was counted in cur_.packets
  bool packet_continued_ = false;      // the packet being processed follows its predecessor
  std::uint32_t frames_completed_ = 0;

  Vlp16Counters counters_;
  SweepCounters events_{kSweepEventNames};
};

}  // namespace lxg
