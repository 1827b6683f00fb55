// Hardware watchdog: resets the node when the main loop stops making progress.
//
// Policy (ARCHITECTURE.md): feed only from the main loop after a frame has been processed (or
// a standby wake handled), never from an interrupt or a timer, so that a stuck pipeline or a
// dead lidar stream ends in a reset rather than a node that looks alive.
//
// SAMA5D3 (BOARDS.md): the WDT mode register can be written once after reset, and
// AT91Bootstrap disables the watchdog by default; a deployment that wants it must use a
// bootstrap built to leave the WDT alone. The watchdog pauses while the core sleeps in standby.
#pragma once

#include "hal/types.h"

namespace hal {

// Longest timeout any board accepts: the SAMA5D3 WDT counts 12 bits at 32768/128 = 256 Hz.
inline constexpr std::uint32_t kWatchdogMaxTimeoutMs = 4095u * 1000u / 256u;  // 15996 ms

// Starts the watchdog with the given timeout; it cannot be stopped or changed afterwards.
// Returns:
//   kOk                  running; feed it within timeout_ms from now on
//   kInvalidArgument     timeout_ms is 0 or above kWatchdogMaxTimeoutMs
//   kFailedPrecondition  already started, or disabled for good since reset (SAMA5D3: the
//                        bootstrap wrote WDDIS into the write-once mode register)
//   kUnavailable         the board has no usable watchdog (zynq-qemu: QEMU models none)
Status watchdog_start(std::uint32_t timeout_ms);

// Restarts the watchdog countdown. Harmless before watchdog_start. ISR-safe in the narrow
// sense (one register write) but, by the policy above, call it from the main loop only.
void watchdog_feed();

}  // namespace hal
