// Power control: the lidar's supply switch, the train-approach input that wakes the node, and
// standby.
//
// The node sleeps with the lidar off while no train is near (ARCHITECTURE.md, STANDBY), and
// wakes on the train-approach input (an edge on a PIO pin wired to the track-side approach
// detector) or at a deadline, so that it still sends its heartbeat at a fixed rate.
//
// Threading: not ISR-safe; call from the main loop only.
#pragma once

#include "hal/types.h"

namespace hal {

enum class WakeReason : std::uint8_t {
  kTrainApproach,  // the approach input is (or became) asserted
  kDeadline,       // the requested wake time was reached
};

// Switches the lidar's supply. The VLP-16 then needs several seconds to spin up and stream
// (the node's WARMUP state waits for a complete sweep; nothing here waits).
// Returns kOk; boards without a switch (zynq-qemu) record the state and return kOk too.
Status power_lidar(bool on);

// The state last set by power_lidar (off after reset).
bool power_lidar_is_on();

// The current level of the train-approach input: true = a train is approaching.
bool power_train_approach();

// Enters the board's low-power standby until the train-approach input is asserted or the
// clock reaches `wake_at_us` (hal::clock_now_us time), then restores the clocks and returns.
// The clock stays monotonic across standby. Wake resolution is board-specific: the SAMA5D3
// wakes on its RTC alarm, which matches whole seconds: rounding the wait up to whole seconds and
// adding one for the part of the current second already gone makes it wake up to 2 s after the
// deadline (never before); the host simulation wakes exactly. Returns immediately (without sleeping) when the input is already
// asserted or the deadline has passed. `reason` must not be null.
// Returns:
//   kOk                  woke up; *reason says why (kTrainApproach wins when both hold)
//   kFailedPrecondition  the lidar is still powered: standing by with it spinning would burn the
//                        power budget the standby exists to save (switch it off first)
//   kInvalidArgument     reason is null
Status power_standby_until_wake(std::uint64_t wake_at_us, WakeReason* reason);

}  // namespace hal
