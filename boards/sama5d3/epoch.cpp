// hal/epoch.h on the SAMA5D3: the boot epoch in the general-purpose backup registers of the
// system controller (GPBR, 4 x 32 bits at 0xFFFFFE60: Atmel's SAMA5D3 software package,
// instance_gpbr.h / component_gpbr.h; datasheet "General Purpose Backup Registers"). They sit in
// the backup power domain (VDDBU) with the RTC and the slow clock: a reset, the watchdog, a
// shutdown or the core supply going away leave them as they were; only losing VDDBU clears them.
//
// Three of the four registers (U-Boot keeps its bootcount in GPBR3; this firmware leaves it):
//   GPBR0 the epoch, GPBR1 its complement (the check word), GPBR2 a copy written first.
// An update writes GPBR2, GPBR0, GPBR1 in that order, so a reset in the middle never makes an
// epoch that was used look unused: with the pair valid, GPBR0 is the last epoch (a GPBR2 one
// higher is an epoch whose boot never finished, so never sent under, and may be issued again);
// with the pair broken but GPBR0 == GPBR2, the update stopped after GPBR0 and that is the last
// epoch; anything else is a lost store (VDDBU went away): restart at 1, and say so.
//
// Not testable here (QEMU has no SAMA5D3): the logic is the host-tested one's in kind, the
// register facts are cited above.
#include "boards/sama5d3/sama5d3.h"
#include "boards/common/board.h"

namespace lxg::fw {
namespace {

constexpr std::uint32_t kGpbr = 0xFFFFFE60u;
constexpr const char* kStore = "SAMA5D3 GPBR0..2 (SYSC backup registers, 0xFFFFFE60; kept while VDDBU holds)";

std::uint32_t gpbr(std::uint32_t i) { return lxg::sama5d3::reg(kGpbr + 4u * i); }
void set_gpbr(std::uint32_t i, std::uint32_t v) { lxg::sama5d3::reg(kGpbr + 4u * i) = v; }

}  // namespace

const char* board_epoch_store_name() { return kStore; }

std::uint32_t board_epoch_last() {
  const std::uint32_t g0 = gpbr(0), g1 = gpbr(1), g2 = gpbr(2);
  if (g1 == ~g0 && g0 != 0) return g0;
  if (g0 == g2 && g0 != 0 && g0 != 0xFFFFFFFFu) return g0;
  return 0;  // a lost store
}

Status board_epoch_store(std::uint32_t next) {
  set_gpbr(2, next);
  set_gpbr(0, next);
  set_gpbr(1, ~next);
  if (gpbr(0) != next || gpbr(1) != ~next || gpbr(2) != next)
    return Status(StatusCode::kDataLoss, "epoch: the GPBR did not read back");
  return Status::ok();
}

}  // namespace lxg::fw
