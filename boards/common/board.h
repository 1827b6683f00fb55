// What the shared firmware (boards/common) needs from each board, and what it offers them.
//
// Each board implements the hal/*.h functions it supports plus the three hooks below; the
// startup (startup.S) calls lxg_board_early_init before the static constructors and
// lxg_board_exit with main's status.
#pragma once

#include <cstdint>

#include "lxguard/base/status.h"

namespace lxg {
class Node;
struct NodeParams;
}

namespace lxg::fw {
class SelfCheck;
}

extern "C" {
// Brings up what everything else needs: MMU and caches (lxg::arm::mmu_enable with the board's
// memory map), the console, the clock. Runs before static constructors: use no objects that
// need one.
void lxg_board_early_init();
// Never returns. zynq-qemu: exits QEMU with `status` through semihosting. sama5d3: prints the
// status and halts (there is nobody to return to; the watchdog, if started, resets the board).
[[noreturn]] void lxg_board_exit(int status);
}

namespace lxg::fw {

// The board's name as printed in the banner ("sama5d3", "zynq-qemu").
const char* board_name();
// Board-specific lines after the banner and board-specific self-checks (clock rate, chip id).
void board_self_checks(SelfCheck& checks);

// The image's command line: zynq-qemu, QEMU's -append text read through semihosting
// (SYS_GET_CMDLINE); sama5d3, "" (no semihosting on the real board). On zynq-qemu "lidar=gem"
// in it feeds the node from GEM0 instead of the emulated crossing (boards/zynq-qemu/replayed.h).
const char* board_command_line();
// The node application (boards/common/node_main.cpp) on this board: its parameters, whether the
// run is over (sama5d3: never; zynq-qemu: once its emulated crossing's script has played out),
// and, when it is, the board's verdict on what the node did: the number of failed checks.
NodeParams board_node_params();
bool board_node_run_over(const Node& node);
std::uint32_t board_node_run_report(const Node& node);

#if defined(LXG_FW_FAULT_INJECTION)
// Test builds only (FW_EXTRA_DEFS=-DLXG_FW_FAULT_INJECTION=1, zynq-qemu): the word after
// "inject=" in the firmware's command line (QEMU -append, read through semihosting), or "".
// tests/firmware/test-qemu-boot-test uses it to make the firmware fail in each way the boot
// test must catch.
const char* board_test_injection();
#endif

// The board's boot-epoch store (boards/<board>/epoch.cpp); hal/epoch.h's contract over it is
// written once, in boards/common/epoch.cpp. The store's one-line description, the last epoch it
// holds (0: none, a lost store), and storing `next` so that it survives a reset, read back
// (a failure is kDataLoss with the store's reason).
const char* board_epoch_store_name();
std::uint32_t board_epoch_last();
lxg::Status board_epoch_store(std::uint32_t next);

}  // namespace lxg::fw
