// Exception reporting. startup.S routes every exception vector here: the firmware runs with
// IRQ and FIQ masked and polls its peripherals, so any exception is a fault.
#pragma once

#include <cstdint>

namespace lxg::fw {

enum class FaultKind : std::uint32_t {
  kUndefined = 1,      // undefined instruction (a VFP/NEON instruction the core lacks, ...)
  kSvc = 2,            // an SVC the firmware did not expect
  kPrefetchAbort = 3,  // instruction fetch from an unmapped address
  kDataAbort = 4,      // load/store to an unmapped address (a null pointer: page 0 is unmapped)
  kReserved = 5,
  kIrq = 6,            // an interrupt although IRQ is masked (a bug in mask handling)
  kFiq = 7,
};

// Exit status of a firmware stopped by a fault: 128 + kind, so the QEMU boot test tells a
// fault from a failed self-check (whose status is the number of failed checks).
constexpr int fault_exit_status(FaultKind kind) { return 128 + static_cast<int>(kind); }

}  // namespace lxg::fw

extern "C" [[noreturn]] void lxg_fault(std::uint32_t kind, std::uint32_t pc, std::uint32_t spsr);
