// Master clock (MCK) as configured by AT91Bootstrap, read back from the PMC (datasheet "Power
// Management Controller (PMC)": CKGR_MCFR, CKGR_PLLAR, PMC_MCKR). The firmware keeps the
// bootstrap's clock tree; it only needs to know MCK for the PIT, the DBGU and standby.
#include "boards/sama5d3/sama5d3.h"

namespace lxg::sama5d3 {
namespace {

// The main crystal of SAMA5D3 boards (Xplained, EK, the Cookie node's carrier): 12 MHz.
constexpr std::uint32_t kMainCrystalHz = 12'000'000;
constexpr std::uint32_t kUpllHz = 480'000'000;  // UTMI PLL: fixed x40 of the 12 MHz crystal

// CKGR_MCFR.MAINF counts main clock cycles in 16 slow clock periods. The crystal value is
// trusted unless the measurement says otherwise by more than 1% (another crystal fitted).
std::uint32_t main_clock_hz() {
  std::uint32_t mcfr = 0;
  for (int tries = 0; tries < 100000; ++tries) {
    mcfr = reg(kPmc + kPmcMcfr);
    if (mcfr & (1u << 16)) break;  // MAINFRDY
  }
  if ((mcfr & (1u << 16)) == 0) return kMainCrystalHz;
  const std::uint32_t measured = (mcfr & 0xFFFFu) * (kSlowClockHz / 16u);
  const std::uint32_t tolerance = kMainCrystalHz / 100u;
  const bool near = measured + tolerance >= kMainCrystalHz && measured <= kMainCrystalHz + tolerance;
  return near ? kMainCrystalHz : measured;
}

// MCK for a given MCKR value: source (CSS), processor prescaler 2^PRES, then MDIV.
std::uint32_t mck_for(std::uint32_t mckr) {
  std::uint64_t source_hz = 0;
  switch (mckr & 3u) {
    case 0: source_hz = kSlowClockHz; break;
    case 1: source_hz = main_clock_hz(); break;
    case 2: {
      // PLLA = main x (MULA + 1) / DIVA; MULA = 0 or DIVA = 0 means the PLL is off.
      const std::uint32_t pllar = reg(kPmc + kPmcPllar);
      const std::uint32_t mula = (pllar >> 18) & 0x7Fu;
      const std::uint32_t diva = pllar & 0xFFu;
      if (mula != 0 && diva != 0) source_hz = std::uint64_t{main_clock_hz()} * (mula + 1u) / diva;
      if (mckr & (1u << 12)) source_hz /= 2;  // PLLADIV2
      break;
    }
    default: source_hz = kUpllHz; break;
  }
  const std::uint32_t pres = (mckr >> 4) & 7u;
  static constexpr std::uint32_t kMdivDivisor[4] = {1, 2, 4, 3};
  const std::uint32_t mdiv = kMdivDivisor[(mckr >> 8) & 3u];
  return static_cast<std::uint32_t>((source_hz >> pres) / mdiv);
}

}  // namespace

std::uint32_t mck_hz() { return mck_for(reg(kPmc + kPmcMckr)); }

// Standby switches CSS to the slow clock and keeps PRES and MDIV (boards/sama5d3/standby.S).
std::uint32_t mck_hz_on_slow_clock() { return mck_for(reg(kPmc + kPmcMckr) & ~3u); }

}  // namespace lxg::sama5d3
