// The SAMA5D3 node: bring-up after AT91Bootstrap, halt on exit, board self-checks.
//
// AT91Bootstrap has set up the clocks (PLLA, MCK), the DDR controller and the DBGU, loaded this
// image to 0x20000000 and jumped to it in SVC mode with the MMU and caches off (BOARDS.md). The
// firmware keeps the bootstrap's clock tree and reads MCK back from the PMC.
//
// This board makes no semihosting calls (BOARDS.md): on real hardware an SVC 0x123456 with no
// debugger attached is just an exception. tools/check-firmware-symbols --no-semihosting checks.
#include <cstdint>

#include "boards/common/board.h"
#include "boards/common/gem.h"
#include "boards/common/mmu.h"
#include "boards/common/print.h"
#include "boards/sama5d3/sama5d3.h"
#include "lxguard/app/node.h"

extern "C" void lxg_board_early_init() {
  using namespace lxg::sama5d3;
  const lxg::arm::MemRegion regions[] = {
      lxg::arm::linked_ram_region(),
      lxg::arm::dma_window_region(),
      // Internal SRAM, uncached: the standby core runs there with DDR in self-refresh.
      {kSramBase, lxg::arm::kSectionBytes, lxg::arm::MemType::kNormalUncached},
      {kPeripheralBase, kPeripheralSize, lxg::arm::MemType::kDevice},      lxg::arm::svc_stack_guard_region(),
  };
  lxg::arm::mmu_enable(regions);
  const std::uint32_t mck = mck_hz();
  dbgu_init(mck);
  pit_init(mck);
  power_init();
  // The GMAC's peripheral clock (PMC_PCER1 bit 34 - 32): without it the MAC's registers read 0
  // and eth_init reports it. Its pins (PIOB, peripheral A) are not muxed here yet: that needs
  // the node's schematic, and nothing here has run on a real board.
  reg(kPmc + kPmcPcer1) = 1u << (kIdGmac - 32);
}

extern "C" [[noreturn]] void lxg_board_exit(int status) {
  static volatile bool exiting = false;
  if (!exiting) {
    exiting = true;
    lxg::fw::print("firmware stopped, status ");
    lxg::fw::print_i32(status);
    lxg::fw::print("; halted\n");
    lxg::sama5d3::dbgu_drain();
  }
  // Nothing enabled in the AIC: wfi sleeps until reset (or the watchdog, if it was started).
  for (;;) asm volatile("wfi");
}

namespace lxg::fw {

const char* board_name() { return "sama5d3"; }

// No semihosting on the real board (BOARDS.md): no command line.
const char* board_command_line() { return ""; }

gem::GemParams board_gem_params() {
  using namespace lxg::sama5d3;
  gem::GemParams p;
  p.regs = &reg(kGmac);
  p.bus_clock_hz = mck_hz();  // the GMAC's MDC is divided from MCK
  p.phy_address = kGmacPhyAddress;
  p.write_usrio = true;
  p.usrio = kGmacUsrioRgmii;
  p.data_bus_width = 0;         // 32-bit AHB
  p.rx_length_mask = 0x1FFFu;   // GMAC RX descriptor word 1 LEN, bits 12:0
  p.stats_clear_on_read = true; // "statistics registers ... cleared when read" (GMAC chapter)
  return p;
}

void board_self_checks(SelfCheck& checks) {
  using namespace lxg::sama5d3;
  const std::uint32_t cidr = reg(kDbgu + kDbguCidr);
  const std::uint32_t mck = mck_hz();
  print("sama5d3: chip id ");
  print_hex32(cidr);
  print(", MCK ");
  print_u32(mck);
  print(" Hz\n");
  checks.expect(((cidr >> 20) & 0xFFu) == 0xA5u, "sama5d3: DBGU_CIDR says SAMA5 family");
  // The SAMA5D3's MCK is at most 166 MHz; AT91Bootstrap normally sets 132 MHz.
  checks.expect(mck >= 1'000'000u && mck <= 166'000'000u, "sama5d3: MCK from the PMC in range");
  checks.expect((reg(kPit + kPitMr) & (kPitEnable | kPitPivMax)) == (kPitEnable | kPitPivMax),
                "sama5d3: PIT free-running");
}

}  // namespace lxg::fw

// The node application runs for good on the real node: defaults, and the run is never over.
namespace lxg::fw {

NodeParams board_node_params() { return NodeParams{}; }
bool board_node_run_over(const Node&) { return false; }
std::uint32_t board_node_run_report(const Node&) { return 0; }

}  // namespace lxg::fw
