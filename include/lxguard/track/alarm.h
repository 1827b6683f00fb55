// Alarm: the obstacle decision of one node, frame by frame.
//
// "Present" in a frame: any object detected in it (including objects dropped over capacity and
// objects the tracker could not track) or any live track, seen or coasting. A coasting track
// counts although its object was not seen: it may be occluded, and the tracker drops it after
// max_disappeared frames anyway (being conservative costs a few frames of alarm after an
// object leaves). Objects come from CR points and the CR image, so present means inside the CR.
//
// States (one per frame):
//   kObstacle   the frame was fully seen and something is present.
//   kHolding    fully seen, nothing present, but the alarm raised by an earlier obstacle is
//               held until hold_off_frames consecutive clear frames have been seen.
//   kVerifying  fully seen, nothing present, no alarm raised, but fewer than hold_off_frames
//               consecutive clear frames since the start or the last fault.
//   kClear      the last hold_off_frames frames (at least one: this one) were all fully seen
//               and empty. The only state that means "clear".
//   kFault      the frame was not fully seen (frame_ok false: lidar fault, low coverage) or its
//               time stamp is invalid. Never counts as clear and breaks any run of clear
//               frames. Objects seen in it still raise the alarm.
// The obstacle flag (`alarm`) is raised by anything present, in any frame, and stays raised
// (through kHolding and kFault) until kClear. So the train gets: alarm true = obstacle known;
// state kFault = this frame not seen; only kClear (alarm false) = seen to be clear.
// A hold_off_frames of 0 behaves as 1: a frame must be seen empty before it can be clear.
//
// Dwell: each track's dwell (time since first seen, tracker.h) is reported by the tracker; the
// alarm adds the longest dwell among live tracks and how long the alarm has been raised, both
// sums of frame intervals (lidar_time.h), so durations beyond an hour stay right.
#pragma once

#include <cstdint>

#include "lxguard/base/span.h"
#include "lxguard/base/status.h"
#include "lxguard/track/tracker.h"

namespace lxg {

struct AlarmParams {
  std::uint32_t hold_off_frames = 3;  // consecutive clear frames needed to clear the alarm
};

enum class AlarmState : std::uint8_t { kClear = 0, kObstacle, kHolding, kVerifying, kFault };

// "clear", "obstacle", "holding", "verifying", "fault".
const char* alarm_state_name(AlarmState state);

struct AlarmStatus {
  AlarmState state = AlarmState::kVerifying;
  bool alarm = false;                  // obstacle flag, see above
  std::uint32_t present = 0;           // detections + coasting tracks in this frame
  std::uint32_t clear_frames = 0;      // consecutive fully-seen empty frames up to this one
  std::uint64_t raised_us = 0;         // time since the alarm was raised (0 when not raised)
  std::uint32_t longest_dwell_id = 0;  // live track with the longest dwell, 0 if none
  std::uint64_t longest_dwell_us = 0;
};

class Alarm {
 public:
  Status configure(const AlarmParams& params);
  const AlarmParams& params() const { return params_; }

  // One frame: whether it was fully seen, its lidar time, the number of objects detected in it
  // (all of them: kept, dropped over capacity, untracked) and the tracker's live tracks.
  const AlarmStatus& update(bool frame_ok, std::uint32_t t_us, std::uint32_t detections,
                            Span<const Track> tracks);
  const AlarmStatus& status() const { return status_; }

  // Back to the start: not clear until hold_off_frames clear frames are seen.
  void reset();

 private:
  AlarmParams params_{};
  AlarmStatus status_{};
  std::uint32_t last_t_us_ = 0;
  bool have_last_t_ = false;
};

}  // namespace lxg
