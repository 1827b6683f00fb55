// hal/clock.h on the Periodic Interval Timer (datasheet "Periodic Interval Timer (PIT)").
//
// The PIT runs free with the largest period (PIV = 2^20 - 1) at MCK/16; reading PIT_PIVR
// returns the position in the period (CPIV) and the periods completed since the last read
// (PICNT, 12 bits), so folding it into a 64-bit microsecond count every call is exact as long as
// calls are less than 4095 periods apart (~8.7 minutes at MCK = 132 MHz). In standby MCK runs
// from the slow clock and so does the PIT: standby tells pit_fold how many of the ticks were
// slow ones, and each rate keeps its own division remainder, so the clock stays monotonic and
// exact across standby.
#include "boards/sama5d3/sama5d3.h"
#include "hal/clock.h"

namespace lxg::sama5d3 {
namespace {

std::uint32_t g_fast_hz = 1;  // PIT ticks per second at the normal MCK
std::uint32_t g_slow_hz = 1;  // ... with MCK on the slow clock
std::uint64_t g_us = 0;
std::uint64_t g_fast_remainder = 0;
std::uint64_t g_slow_remainder = 0;
std::uint32_t g_last_cpiv = 0;

void add_ticks(std::uint64_t ticks, std::uint32_t hz, std::uint64_t& remainder) {
  const std::uint64_t scaled = ticks * 1'000'000u + remainder;  // ticks < 2^32: no overflow
  g_us += scaled / hz;
  remainder = scaled % hz;
}

}  // namespace

void pit_init(std::uint32_t mck) {
  g_fast_hz = mck / 16u > 0 ? mck / 16u : 1u;
  const std::uint32_t slow = mck_hz_on_slow_clock() / 16u;
  g_slow_hz = slow > 0 ? slow : 1u;
  reg(kPit + kPitMr) = kPitPivMax | kPitEnable;  // PITIEN off: the firmware polls
  g_last_cpiv = reg(kPit + kPitPivr) & kPitPivMax;  // the read also clears PICNT
}

std::uint32_t pit_ticks_since_fold(std::uint32_t piir) {
  const std::uint64_t periods = piir >> 20;
  const std::uint64_t ticks = periods * (kPitPivMax + 1u) + (piir & kPitPivMax) - g_last_cpiv;
  return static_cast<std::uint32_t>(ticks);
}

void pit_fold(std::uint32_t ticks_at_slow_rate) {
  const std::uint32_t pivr = reg(kPit + kPitPivr);
  const std::uint32_t ticks = pit_ticks_since_fold(pivr);
  const std::uint32_t slow = ticks_at_slow_rate <= ticks ? ticks_at_slow_rate : ticks;
  add_ticks(ticks - slow, g_fast_hz, g_fast_remainder);
  add_ticks(slow, g_slow_hz, g_slow_remainder);
  g_last_cpiv = pivr & kPitPivMax;
}

}  // namespace lxg::sama5d3

namespace hal {

std::uint64_t clock_now_us() {
  lxg::sama5d3::pit_fold(0);
  return lxg::sama5d3::g_us;
}

void clock_delay_us(std::uint32_t us) {
  const std::uint64_t until = clock_now_us() + us;
  while (clock_now_us() < until) {
  }
}

}  // namespace hal
