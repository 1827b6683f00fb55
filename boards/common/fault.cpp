#include "boards/common/fault.h"

#include "boards/common/board.h"
#include "boards/common/print.h"
#include "boards/common/stacks.h"

namespace {

const char* fault_name(std::uint32_t kind) {
  switch (kind) {
    case 1: return "undefined instruction";
    case 2: return "unexpected SVC";
    case 3: return "prefetch abort";
    case 4: return "data abort";
    case 5: return "reserved vector";
    case 6: return "unexpected IRQ";
    case 7: return "unexpected FIQ";
  }
  return "unknown exception";
}

}  // namespace

extern "C" [[noreturn]] void lxg_fault(std::uint32_t kind, std::uint32_t pc, std::uint32_t spsr) {
  using namespace lxg::fw;
  print("\nfault: ");
  print(fault_name(kind));
  print(" at pc ");
  print_hex32(pc);
  print(", spsr ");
  print_hex32(spsr);
  // DFSR/DFAR and IFSR/IFAR say what was accessed and why (ARM ARM B4.1.52, B4.1.96).
  std::uint32_t status = 0;
  std::uint32_t address = 0;
  if (kind == static_cast<std::uint32_t>(FaultKind::kDataAbort)) {
    asm volatile("mrc p15, 0, %0, c5, c0, 0" : "=r"(status));
    asm volatile("mrc p15, 0, %0, c6, c0, 0" : "=r"(address));
    print(", dfsr ");
  } else if (kind == static_cast<std::uint32_t>(FaultKind::kPrefetchAbort)) {
    asm volatile("mrc p15, 0, %0, c5, c0, 1" : "=r"(status));
    asm volatile("mrc p15, 0, %0, c6, c0, 2" : "=r"(address));
    print(", ifsr ");
  }
  if (status != 0 || address != 0) {
    print_hex32(status);
    print(", far ");
    print_hex32(address);
  }
  print("\n");
  // The fault report's own depth on its mode's stack (the boot test's injected faults measure
  // what the fault stacks need: linker/armv7a-sections.ld).
  print_mode_stacks();
  lxg_board_exit(fault_exit_status(static_cast<FaultKind>(kind)));
}
