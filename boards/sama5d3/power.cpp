// hal/power.h on the SAMA5D3: the lidar's supply switch and the train-approach input on PIO
// lines, and standby (BOARDS.md "Low power") woken by the input's rising edge or an RTC alarm.
//
// Not testable here (QEMU has no SAMA5D3 model); kept to the registers BOARDS.md and the
// datasheet chapters PIO, AIC, RTC and PMC document.
#include <cstring>

#include "boards/common/mmu.h"
#include "boards/sama5d3/sama5d3.h"
#include "hal/clock.h"
#include "hal/power.h"

extern "C" char lxg_standby_sram_begin[], lxg_standby_sram_end[];
extern "C" char lxg_standby_snapshot_sleep[], lxg_standby_snapshot_wake[];

namespace lxg::sama5d3 {
namespace {

// The node's wiring. BOARDS.md fixes no pins for these; PE24/PE25 are this project's choice on
// the carrier board (change them here). The load switch must default to off by its own pull-down:
// PIO lines are inputs until power_init runs.
constexpr Pin kLidarPowerPin{4, 24};     // PE24, output, high = lidar powered
constexpr Pin kTrainApproachPin{4, 25};  // PE25, input from the approach detector, high = train

// Longest single sleep: the RTC alarm matches a time of day, so stay well inside 24 hours.
constexpr std::uint32_t kMaxSleepSeconds = 3600;

bool g_lidar_on = false;

std::uint32_t bcd_to_bin(std::uint32_t bcd) { return (bcd >> 4) * 10u + (bcd & 0xFu); }
std::uint32_t bin_to_bcd(std::uint32_t v) { return ((v / 10u) << 4) | (v % 10u); }

// RTC_TIMR is updated asynchronously to the CPU: read until two reads agree (datasheet RTC).
std::uint32_t rtc_time_of_day_s() {
  std::uint32_t t = reg(kRtc + kRtcTimr);
  for (std::uint32_t again = reg(kRtc + kRtcTimr); again != t; again = reg(kRtc + kRtcTimr)) t = again;
  std::uint32_t hour = bcd_to_bin((t >> 16) & 0x3Fu);
  if (reg(kRtc + kRtcMr) & 1u) hour = hour % 12u + ((t & (1u << 22)) ? 12u : 0u);  // 12-hour mode
  return hour * 3600u + bcd_to_bin((t >> 8) & 0x7Fu) * 60u + bcd_to_bin(t & 0x7Fu);
}

void rtc_arm_alarm(std::uint32_t seconds_from_now) {
  const std::uint32_t at = (rtc_time_of_day_s() + seconds_from_now) % 86400u;
  std::uint32_t hour = at / 3600u;
  std::uint32_t ampm = 0;
  if (reg(kRtc + kRtcMr) & 1u) {
    ampm = hour >= 12u ? (1u << 22) : 0u;
    hour = hour % 12u == 0 ? 12u : hour % 12u;
  }
  const std::uint32_t value = bin_to_bcd(at % 60u) | (bin_to_bcd(at / 60u % 60u) << 8) | (bin_to_bcd(hour) << 16) | ampm;
  reg(kRtc + kRtcTimalr) = 0;  // disable the alarm fields while changing them
  reg(kRtc + kRtcTimalr) = value | (1u << 7) | (1u << 15) | (1u << 23);  // SECEN, MINEN, HOUREN
  reg(kRtc + kRtcSccr) = kRtcAlarm;
  reg(kRtc + kRtcIer) = kRtcAlarm;
}

void aic_source(std::uint32_t id, bool enable) {
  reg(kAic + kAicSsr) = id;
  if (enable) {
    reg(kAic + kAicSmr) = 0;  // internal high level, lowest priority: only wakes wfi
    reg(kAic + kAicIccr) = 1;
    reg(kAic + kAicIecr) = 1;
  } else {
    reg(kAic + kAicIdcr) = 1;
    reg(kAic + kAicIccr) = 1;
  }
}

// Sleeps once until the RTC alarm or the approach edge. Returns the PIT ticks slept at the
// slow rate; sets *alarm and *edge to what ended it.
std::uint32_t sleep_once(std::uint32_t seconds, bool* alarm, bool* edge) {
  const Pin pin = kTrainApproachPin;
  rtc_arm_alarm(seconds);
  [[maybe_unused]] const std::uint32_t stale = reg(pin.base() + kPioIsr);  // ISR clears on read
  reg(pin.base() + kPioIer) = pin.mask();
  aic_source(kIdSys, true);
  aic_source(pin.id(), true);

  dbgu_drain();                 // the DBGU's baud clock is about to stop
  lxg::arm::dcache_clean_all();  // nothing dirty may need DDR while it self-refreshes
  pit_fold(0);                  // the fast ticks so far
  using Routine = void (*)();
  reinterpret_cast<Routine>(static_cast<std::uintptr_t>(kSramBase))();

  const auto offset = [](const char* label) {
    return static_cast<std::uint32_t>(label - lxg_standby_sram_begin);
  };
  const std::uint32_t at_sleep = reg(kSramBase + offset(lxg_standby_snapshot_sleep));
  const std::uint32_t at_wake = reg(kSramBase + offset(lxg_standby_snapshot_wake));
  const std::uint32_t slow_ticks = pit_ticks_since_fold(at_wake) - pit_ticks_since_fold(at_sleep);

  *edge = (reg(pin.base() + kPioIsr) & pin.mask()) != 0;
  *alarm = (reg(kRtc + kRtcSr) & kRtcAlarm) != 0;
  reg(pin.base() + kPioIdr) = pin.mask();
  reg(kRtc + kRtcIdr) = kRtcAlarm;
  reg(kRtc + kRtcSccr) = kRtcAlarm;
  aic_source(kIdSys, false);
  aic_source(pin.id(), false);
  return slow_ticks;
}

}  // namespace

void power_init() {
  const Pin out = kLidarPowerPin;
  const Pin in = kTrainApproachPin;
  reg(kPmc + kPmcPcer0) = (1u << out.id()) | (1u << in.id());  // PIO clocks: inputs need them
  reg(out.base() + kPioCodr) = out.mask();  // off before it becomes an output
  reg(out.base() + kPioOer) = out.mask();
  reg(out.base() + kPioPer) = out.mask();
  reg(in.base() + kPioOdr) = in.mask();
  reg(in.base() + kPioPudr) = in.mask();    // driven by the detector: no pull-up
  reg(in.base() + kPioIdr) = in.mask();
  reg(in.base() + kPioAimer) = in.mask();   // rising edge only (ESR + REHLSR), not any change
  reg(in.base() + kPioEsr) = in.mask();
  reg(in.base() + kPioRehlsr) = in.mask();
  reg(in.base() + kPioPer) = in.mask();
  [[maybe_unused]] const std::uint32_t stale = reg(in.base() + kPioIsr);  // clear (ISR clears on read)
  // The standby core must run from SRAM (it puts DDR into self-refresh): copy it there once.
  std::memcpy(reinterpret_cast<void*>(static_cast<std::uintptr_t>(kSramBase)), lxg_standby_sram_begin,
              static_cast<std::size_t>(lxg_standby_sram_end - lxg_standby_sram_begin));
  asm volatile("dsb\n mcr p15, 0, %0, c7, c5, 0\n isb" ::"r"(0) : "memory");  // ICIALLU
}

}  // namespace lxg::sama5d3

namespace hal {

Status power_lidar(bool on) {
  const lxg::sama5d3::Pin pin = lxg::sama5d3::kLidarPowerPin;
  lxg::sama5d3::reg(pin.base() + (on ? lxg::sama5d3::kPioSodr : lxg::sama5d3::kPioCodr)) = pin.mask();
  lxg::sama5d3::g_lidar_on = on;
  return Status::ok();
}

bool power_lidar_is_on() { return lxg::sama5d3::g_lidar_on; }

bool power_train_approach() {
  const lxg::sama5d3::Pin pin = lxg::sama5d3::kTrainApproachPin;
  return (lxg::sama5d3::reg(pin.base() + lxg::sama5d3::kPioPdsr) & pin.mask()) != 0;
}

Status power_standby_until_wake(std::uint64_t wake_at_us, WakeReason* reason) {
  using namespace lxg::sama5d3;
  if (reason == nullptr) return Status(StatusCode::kInvalidArgument, "power: reason is null");
  if (g_lidar_on) return Status(StatusCode::kFailedPrecondition, "power: lidar still powered, not entering standby");
  for (;;) {
    if (power_train_approach()) {
      *reason = WakeReason::kTrainApproach;
      return Status::ok();
    }
    const std::uint64_t now = clock_now_us();
    if (now >= wake_at_us) {
      *reason = WakeReason::kDeadline;
      return Status::ok();
    }
    // The alarm matches whole seconds and the current second has partly gone: one second more
    // than the remaining time, rounded up, guarantees waking at or after the deadline; it can
    // be up to 2 s late (the round-up, plus the second added).
    const std::uint64_t remaining_us = wake_at_us - now;
    std::uint64_t seconds = (remaining_us + 999'999u) / 1'000'000u + 1u;
    const bool last_chunk = seconds <= kMaxSleepSeconds;
    if (!last_chunk) seconds = kMaxSleepSeconds;
    bool alarm = false;
    bool edge = false;
    pit_fold(sleep_once(static_cast<std::uint32_t>(seconds), &alarm, &edge));
    if (edge) {
      *reason = WakeReason::kTrainApproach;
      return Status::ok();
    }
    if (alarm && last_chunk) {
      *reason = WakeReason::kDeadline;
      return Status::ok();
    }
  }
}

}  // namespace hal
