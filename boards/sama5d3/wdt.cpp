// hal/watchdog.h on the SAMA5D3 Watchdog Timer (datasheet "Watchdog Timer (WDT)").
//
// WDT_MR is write-once after reset (BOARDS.md). AT91Bootstrap, by default, writes WDDIS into it,
// after which nothing can start the watchdog: watchdog_start then says so. A deployment that
// wants the watchdog uses a bootstrap configured to leave the WDT untouched (README, firmware).
#include "boards/sama5d3/sama5d3.h"
#include "hal/watchdog.h"

namespace hal {
namespace {
bool g_started = false;
}  // namespace

Status watchdog_start(std::uint32_t timeout_ms) {
  using namespace lxg::sama5d3;
  if (timeout_ms == 0 || timeout_ms > kWatchdogMaxTimeoutMs)
    return Status(StatusCode::kInvalidArgument, "watchdog: timeout outside 1..kWatchdogMaxTimeoutMs");
  if (g_started) return Status(StatusCode::kFailedPrecondition, "watchdog: already started (WDT_MR is write-once)");
  if (reg(kWdt + kWdtMr) & kWdtMrDisable)
    return Status(StatusCode::kFailedPrecondition, "watchdog: disabled by the bootstrap (WDT_MR is write-once)");
  // The counter runs at 32768 / 128 = 256 Hz. Round up so the reset never comes before the
  // promised timeout. WDD = WDV: feeding is allowed at any time (no early-feed window).
  std::uint32_t wdv = (timeout_ms * 256u + 999u) / 1000u;
  if (wdv > 0xFFFu) wdv = 0xFFFu;
  const std::uint32_t mr = wdv | (wdv << 16) | kWdtMrRstEn | kWdtMrDbgHalt | kWdtMrIdleHalt;
  reg(kWdt + kWdtMr) = mr;
  g_started = true;
  if (reg(kWdt + kWdtMr) != mr)
    return Status(StatusCode::kFailedPrecondition, "watchdog: WDT_MR already written since reset");
  watchdog_feed();
  return Status::ok();
}

void watchdog_feed() { lxg::sama5d3::reg(lxg::sama5d3::kWdt + lxg::sama5d3::kWdtCr) = lxg::sama5d3::kWdtCrRestart; }

}  // namespace hal
