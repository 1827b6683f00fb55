// Monotonic time for the node: timeouts, heartbeat rate, watchdog policy, fault detection
// ("no lidar data for 500 ms").
//
// Not wall-clock time: the lidar's own timestamps (microseconds past the hour) date the data.
//
// Threading: not ISR-safe (the boards fold a hardware counter into 64 bits in software).
#pragma once

#include <cstdint>

namespace hal {

// Microseconds since boot; monotonic, never wraps in practice (64 bits), keeps counting across
// standby. Resolution is board-specific (SAMA5D3: MCK/16, ~0.12 us; zynq-qemu: 1 us).
// The SAMA5D3 counter must be read at least every ~8 minutes to stay exact; the main loop
// reads it every frame.
std::uint64_t clock_now_us();

// Busy-waits for at least `us` microseconds (PHY resets, UART drains). The host simulation
// advances its simulated clock by `us` instead of waiting.
void clock_delay_us(std::uint32_t us);

}  // namespace hal
