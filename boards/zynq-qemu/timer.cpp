// hal/clock.h on the Cortex-A9 private timer: free-running down-counter at 1 MHz (under
// QEMU), extended to 64 bits in software.
#include "boards/zynq-qemu/zynq.h"
#include "hal/clock.h"

namespace lxg::zynq {
namespace {
std::uint64_t g_elapsed_us = 0;
std::uint32_t g_last_count = 0;
}  // namespace

void timer_init() {
  reg(kPrivateTimer + kTimerControl) = 0;
  reg(kPrivateTimer + kTimerLoad) = 0xFFFFFFFFu;
  reg(kPrivateTimer + kTimerControl) = (kTimerPrescalerFor1MHz << 8) | kTimerAutoReload | kTimerEnable;
  g_last_count = reg(kPrivateTimer + kTimerCounter);
}

bool timer_running() {
  const std::uint32_t control = reg(kPrivateTimer + kTimerControl);
  return control == ((kTimerPrescalerFor1MHz << 8) | kTimerAutoReload | kTimerEnable);
}

}  // namespace lxg::zynq

namespace hal {

std::uint64_t clock_now_us() {
  using namespace lxg::zynq;
  const std::uint32_t now = reg(kPrivateTimer + kTimerCounter);
  // Counting down and reloading at 0xFFFFFFFF: unsigned subtraction handles the wrap, provided
  // the clock is read at least every 2^32 us (71 minutes).
  g_elapsed_us += g_last_count - now;
  g_last_count = now;
  return g_elapsed_us;
}

void clock_delay_us(std::uint32_t us) {
  const std::uint64_t until = clock_now_us() + us;
  while (clock_now_us() < until) {
  }
}

}  // namespace hal
