// The boot epoch: a number kept where it survives resets, one higher at every boot, so that
// message sequence numbers ((epoch << 32) | counter, message.h) never repeat across resets and
// the receiver, which rejects anything not above the last number it accepted, never takes an old
// message for a new one. The node application advances it once at boot, before anything is sent;
// the secure session (issue 19) reads it with boot_epoch().
//
// Where it is kept (README, "Boot epoch"):
//   sama5d3    the SYSC general-purpose backup registers GPBR0 (epoch) and GPBR1 (its
//              complement, the check word) at 0xFFFFFE60: in the backup power domain (VDDBU),
//              they keep their value through resets, the watchdog and the core's power going
//              off, as long as the backup supply holds. U-Boot's bootcount uses GPBR3; nothing
//              here touches GPBR2..3.
//   zynq-qemu  the Zynq's static memory controller NOR flash at 0xE2000000 (QEMU's
//              xilinx-zynq-a9 models it as an AMD-command-set CFI flash, 64 MiB, 128 KiB
//              sectors; `-drive if=pflash,format=raw,file=F` backs it with a file): a log of
//              epoch records in the flash's last two sectors, one 8-byte record programmed per
//              boot, the older sector erased only when the newer one is full.
//   host       the simulated HAL's store (hal/host/sim_hal.h), which survives sim::reboot().
//
// If the store is lost (the backup supply went flat, the flash was erased) the epoch starts
// again at 1 and `restarted` says so: the receivers that knew the node then reject its messages
// as old until they are reset, which the train treats as silence, i.e. as an alarm. Fail-safe,
// and the boot line on the console names it.
//
// Threading: main loop only.
#pragma once

#include "hal/types.h"

namespace hal {

struct BootEpoch {
  std::uint32_t value = 0;  // this boot's epoch, 1..2^32-1
  bool restarted = false;   // the store held no valid epoch: numbering began again at 1
  const char* store = "";   // where it is kept, one line for the console
};

// Reads the last epoch, stores last + 1 where it survives a reset (verified by reading it back),
// and returns it in *out. Call once per boot, before the first message of the boot.
// Returns:
//   kOk                  *out holds this boot's epoch
//   kFailedPrecondition  already called in this boot (*out: this boot's epoch again)
//   kDataLoss            the new value did not read back from the store: nothing may be sent
//                        under it (a later boot could reuse it); *out->value = 0
//   kResourceExhausted   the epoch reached 2^32 - 1 and cannot grow: *out->value = 0
//   kInvalidArgument     out is null
Status boot_epoch_advance(BootEpoch* out);

// This boot's epoch once boot_epoch_advance succeeded, else 0.
std::uint32_t boot_epoch();

}  // namespace hal
