// Alarm: see include/lxguard/track/alarm.h for the contract.
#include "lxguard/track/alarm.h"

#include "lxguard/base/lidar_time.h"

namespace lxg {

const char* alarm_state_name(AlarmState state) {
  switch (state) {
    case AlarmState::kClear: return "clear";
    case AlarmState::kObstacle: return "obstacle";
    case AlarmState::kHolding: return "holding";
    case AlarmState::kVerifying: return "verifying";
    case AlarmState::kFault: return "fault";
  }
  return "unknown";
}

Status Alarm::configure(const AlarmParams& params) {
  // Any count is meaningful (0 acts as 1); a hold-off of days is a configuration choice.
  params_ = params;
  return Status::ok();
}

void Alarm::reset() {
  status_ = AlarmStatus{};
  have_last_t_ = false;
}

const AlarmStatus& Alarm::update(bool frame_ok, std::uint32_t t_us, std::uint32_t detections,
                                 Span<const Track> tracks) {
  const bool time_ok = lidar_time_valid(t_us);
  const std::uint32_t dt = (time_ok && have_last_t_) ? lidar_elapsed_us(last_t_us_, t_us) : 0;
  if (time_ok) {
    last_t_us_ = t_us;
    have_last_t_ = true;
  }

  std::uint32_t coasting = 0;
  status_.longest_dwell_id = 0;
  status_.longest_dwell_us = 0;
  for (const Track& tr : tracks) {
    if (tr.object < 0) ++coasting;
    if (status_.longest_dwell_id == 0 || tr.dwell_us > status_.longest_dwell_us) {
      status_.longest_dwell_id = tr.id;
      status_.longest_dwell_us = tr.dwell_us;
    }
  }
  const std::uint64_t present = std::uint64_t{detections} + coasting;
  status_.present = present > 0xFFFF'FFFFu ? 0xFFFF'FFFFu : static_cast<std::uint32_t>(present);

  const bool was_raised = status_.alarm;
  if (status_.present > 0) status_.alarm = true;
  if (!frame_ok || !time_ok) {
    status_.state = AlarmState::kFault;
    status_.clear_frames = 0;
  } else if (status_.present > 0) {
    status_.state = AlarmState::kObstacle;
    status_.clear_frames = 0;
  } else {
    if (status_.clear_frames < 0xFFFF'FFFFu) ++status_.clear_frames;
    const std::uint32_t needed = params_.hold_off_frames == 0 ? 1 : params_.hold_off_frames;
    if (status_.clear_frames >= needed) {
      status_.state = AlarmState::kClear;
      status_.alarm = false;
    } else {
      status_.state = status_.alarm ? AlarmState::kHolding : AlarmState::kVerifying;
    }
  }

  if (!status_.alarm) {
    status_.raised_us = 0;
  } else if (was_raised) {
    status_.raised_us += dt;  // raised in this frame: starts at 0
  }
  return status_;
}

}  // namespace lxg
