// The emulated board: QEMU 7.2 `-M xilinx-zynq-a9` (BOARDS.md). Bring-up, exit through
// semihosting, and the HAL parts that have no hardware behind them in the emulator.
//
// What QEMU's machine does not model is stated per function below; nothing pretends: the
// watchdog reports kUnavailable. The crossing around the node (the train-approach input, and a
// synthetic lidar unless the command line picks GEM0: eth.cpp) is emulated in crossing.cpp; the
// uplink is the ESP-AT driver on UART1 (boards/common/esp_uplink.cpp, wifi_uart.cpp).
#include <cstdint>
#include <cstring>

#include "boards/common/board.h"
#include "boards/common/gem.h"
#include "boards/common/mmu.h"
#include "boards/common/print.h"
#include "boards/zynq-qemu/zynq.h"
#include "hal/clock.h"
#include "hal/watchdog.h"

extern "C" void lxg_board_early_init() {
  const lxg::arm::MemRegion regions[] = {
      lxg::arm::linked_ram_region(),
      lxg::arm::dma_window_region(),
      {lxg::zynq::kPeripheralBase, lxg::zynq::kPeripheralSize, lxg::arm::MemType::kDevice},
  };
  lxg::arm::mmu_enable(regions);
  lxg::zynq::uart_init();
  lxg::zynq::timer_init();
}

// Semihosting (Arm "Semihosting for AArch32 and AArch64"): SVC 0x123456 in A32 state with
// r0 = operation, r1 = parameter block. SYS_EXIT_EXTENDED (0x20) takes {reason, subcode};
// reason ADP_Stopped_ApplicationExit (0x20026) makes QEMU exit with subcode as its status.
// Only this board makes semihosting calls (the SAMA5D3 build must not: BOARDS.md).
extern "C" [[noreturn]] void lxg_board_exit(int status) {
  static volatile bool exiting = false;
  if (!exiting) {
    exiting = true;  // without -semihosting the SVC below faults back here: do not loop on it
    const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(status)};
    asm volatile(
        "mov r0, #0x20\n"
        "mov r1, %0\n"
        "svc 0x123456\n" ::"r"(block)
        : "r0", "r1", "memory");
  }
  for (;;) asm volatile("wfi");
}

namespace lxg::fw {

const char* board_name() { return "zynq-qemu"; }

gem::GemParams board_gem_params() {
  gem::GemParams p;
  p.regs = &zynq::reg(zynq::kGem0);
  p.bus_clock_hz = zynq::kCpu1xHz;
  p.phy_address = zynq::kGem0PhyAddress;
  p.data_bus_width = 1;         // the Zynq GEM's AXI side is 64 bits wide (UG585 16.1)
  p.rx_length_mask = 0x1FFFu;   // 13 length bits (UG585 table 16-2)
  // QEMU 7.2's statistics registers keep counting instead of clearing on read (its
  // cadence_gem.c marks only ISR read-to-clear); this board is the emulator, not the silicon.
  p.stats_clear_on_read = false;
  return p;
}

const char* board_command_line() {
  // SYS_GET_CMDLINE (0x15): {buffer, size} in, the length written back into the block.
  static char cmdline[512];  // QEMU puts the -kernel path first: room for a long one
  static bool fetched = false;
  if (fetched) return cmdline;
  fetched = true;
  std::uint32_t block[2] = {static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(cmdline)), sizeof cmdline - 1};
  std::uint32_t result;
  asm volatile(
      "mov r0, #0x15\n"
      "mov r1, %1\n"
      "svc 0x123456\n"
      "mov %0, r0\n"
      : "=r"(result)
      : "r"(block)
      : "r0", "r1", "memory");
  if (result != 0) {
    cmdline[0] = '\0';
    return cmdline;
  }
  cmdline[block[1] < sizeof cmdline ? block[1] : sizeof cmdline - 1] = '\0';
  return cmdline;
}

#if defined(LXG_FW_FAULT_INJECTION)
const char* board_test_injection() {
  static char word[64];
  const char* found = std::strstr(board_command_line(), "inject=");
  if (found == nullptr) return "";
  std::size_t n = 0;
  for (const char* p = found + 7; *p != '\0' && *p != ' ' && n + 1 < sizeof word; ++p) word[n++] = *p;
  word[n] = '\0';
  return word;
}
#endif

#if defined(LXG_FW_FAULT_INJECTION)
// "inject=wdt-probe" (test builds only): does QEMU's A9 private watchdog reset the board? Puts it
// in watchdog mode (Cortex-A9 MPCore TRM 4.3: load 0x20, control 0x28 with enable bit 0 and
// watchdog mode bit 3), lets it run out many times over and says what happened. Under QEMU 7.2
// it prints "no reset": the block is modelled as a plain timer (hw/timer/arm_mptimer.c), so a
// hung zynq-qemu node is not reset, and the node reports its watchdog off.
void watchdog_probe() {
  constexpr std::uint32_t kWdog = 0xF8F00620u;
  zynq::reg(kWdog + 0x00) = 1000;                      // load: 1000 ticks (10 us at prescaler 0)
  zynq::reg(kWdog + 0x08) = (1u << 3) | (1u << 0);     // watchdog mode, enabled
  hal::clock_delay_us(200000);                         // 20 000 load periods
  print("wdt-probe: the A9 private watchdog ran out without a reset (watchdog mode not modelled)\n");
}
#endif

void board_self_checks(SelfCheck& checks) {
#if defined(LXG_FW_FAULT_INJECTION)
  if (std::strcmp(board_test_injection(), "wdt-probe") == 0) watchdog_probe();
#endif
  checks.expect(zynq::timer_running(), "zynq: private timer configured at 1 MHz");
  const std::uint32_t before = zynq::reg(zynq::kPrivateTimer + zynq::kTimerCounter);
  hal::clock_delay_us(100);
  const std::uint32_t after = zynq::reg(zynq::kPrivateTimer + zynq::kTimerCounter);
  checks.expect(after != before, "zynq: private timer counting");
}

}  // namespace lxg::fw

namespace hal {

// QEMU 7.2 models neither the Zynq SWDT nor the watchdog mode of the A9 private watchdog.
Status watchdog_start(std::uint32_t) {
  return Status(StatusCode::kUnavailable, "watchdog: not modelled by QEMU's xilinx-zynq-a9");
}

void watchdog_feed() {}

}  // namespace hal
