// SAMA5D3 registers used by this board. Base addresses and peripheral IDs from BOARDS.md (checked
// against Linux's sama5d3.dtsi); register offsets and bits from the SAMA5D3 Series datasheet
// (DS60001609), chapter named per block below.
//
// None of this can run in this repository's tests (QEMU has no SAMA5D3 model): it is kept to
// the documented registers, and each use says which.
#pragma once

#include <cstdint>

namespace lxg::sama5d3 {

inline volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(static_cast<std::uintptr_t>(address));
}

// Peripheral IDs (AIC source numbers, PMC clock bits): BOARDS.md and sama5d3.dtsi.
inline constexpr std::uint32_t kIdSys = 1;  // system controller interrupt: RTC (dtsi rtc@fffffeb0)
inline constexpr std::uint32_t kIdDbgu = 2;
inline constexpr std::uint32_t kIdPit = 3;
inline constexpr std::uint32_t kIdPioA = 6;  // PIOA..PIOE = 6..10

// Slow clock (32.768 kHz crystal or RC): the RTC, WDT and, in standby, MCK run from it.
inline constexpr std::uint32_t kSlowClockHz = 32768;

// --- DBGU, 0xFFFFEE00 (datasheet "Debug Unit (DBGU)") -----------------------------------------
inline constexpr std::uint32_t kDbgu = 0xFFFFEE00u;
inline constexpr std::uint32_t kDbguCr = 0x00;    // RXEN bit 4, TXEN bit 6
inline constexpr std::uint32_t kDbguMr = 0x04;    // PAR bits 11:9 (4 = none)
inline constexpr std::uint32_t kDbguSr = 0x14;    // TXRDY bit 1, TXEMPTY bit 9
inline constexpr std::uint32_t kDbguThr = 0x1C;
inline constexpr std::uint32_t kDbguBrgr = 0x20;  // CD bits 15:0: baud = MCK / (16 x CD)
inline constexpr std::uint32_t kDbguCidr = 0x40;  // chip ID: ARCH bits 27:20 = 0xA5 for SAMA5
inline constexpr std::uint32_t kDbguCrRxEn = 1u << 4;
inline constexpr std::uint32_t kDbguCrTxEn = 1u << 6;
inline constexpr std::uint32_t kDbguMrNoParity = 4u << 9;
inline constexpr std::uint32_t kDbguSrTxRdy = 1u << 1;
inline constexpr std::uint32_t kDbguSrTxEmpty = 1u << 9;

// --- AIC, 0xFFFFF000 (datasheet "Advanced Interrupt Controller (AIC)") ------------------------
// Source-select style: write the source number to SSR, then SMR/IECR/IDCR/ICCR act on it.
inline constexpr std::uint32_t kAic = 0xFFFFF000u;
inline constexpr std::uint32_t kAicSsr = 0x00;
inline constexpr std::uint32_t kAicSmr = 0x04;   // SRCTYPE bits 6:5 (0 = internal high level), PRIOR 2:0
inline constexpr std::uint32_t kAicIecr = 0x40;
inline constexpr std::uint32_t kAicIdcr = 0x44;
inline constexpr std::uint32_t kAicIccr = 0x48;

// --- PIO controllers, PIOA 0xFFFFF200 + 0x200 x n (datasheet "Parallel Input/Output (PIO)") ---
inline constexpr std::uint32_t kPioA = 0xFFFFF200u;
inline constexpr std::uint32_t kPioStride = 0x200;
inline constexpr std::uint32_t kPioPer = 0x00;     // PIO (not peripheral) controls the pin
inline constexpr std::uint32_t kPioOer = 0x10;     // output enable
inline constexpr std::uint32_t kPioOdr = 0x14;     // output disable (input)
inline constexpr std::uint32_t kPioSodr = 0x30;    // set output
inline constexpr std::uint32_t kPioCodr = 0x34;    // clear output
inline constexpr std::uint32_t kPioPdsr = 0x3C;    // pin level
inline constexpr std::uint32_t kPioIer = 0x40;     // input change interrupt enable
inline constexpr std::uint32_t kPioIdr = 0x44;
inline constexpr std::uint32_t kPioIsr = 0x4C;     // cleared on read
inline constexpr std::uint32_t kPioPudr = 0x60;    // pull-up disable
inline constexpr std::uint32_t kPioAimer = 0xB0;   // additional interrupt modes (edge/level select)
inline constexpr std::uint32_t kPioEsr = 0xC0;     // edge (not level) detection
inline constexpr std::uint32_t kPioRehlsr = 0xD4;  // rising edge / high level

// --- PMC, 0xFFFFFC00 (BOARDS.md offsets; datasheet "Power Management Controller (PMC)") --------
inline constexpr std::uint32_t kPmc = 0xFFFFFC00u;
inline constexpr std::uint32_t kPmcScdr = 0x04;      // bit 0 PCK: processor clock disable (until an interrupt)
inline constexpr std::uint32_t kPmcPcer0 = 0x10;     // peripheral clock enable, IDs 0..31
inline constexpr std::uint32_t kPmcMcfr = 0x24;      // CKGR_MCFR: MAINF bits 15:0, MAINFRDY bit 16
inline constexpr std::uint32_t kPmcPllar = 0x28;     // CKGR_PLLAR: DIVA 7:0, MULA 24:18, bit 29 always 1
inline constexpr std::uint32_t kPmcMckr = 0x30;      // CSS 1:0, PRES 6:4, MDIV 9:8, PLLADIV2 bit 12
inline constexpr std::uint32_t kPmcSr = 0x68;        // MOSCS bit 0, LOCKA bit 1, MCKRDY bit 3

// --- PIT, 0xFFFFFE30 (datasheet "Periodic Interval Timer (PIT)"): 20-bit counter at MCK/16 ------
inline constexpr std::uint32_t kPit = 0xFFFFFE30u;
inline constexpr std::uint32_t kPitMr = 0x00;    // PIV bits 19:0, PITEN bit 24, PITIEN bit 25
inline constexpr std::uint32_t kPitPivr = 0x08;  // CPIV 19:0, PICNT 31:20; reading resets PICNT
inline constexpr std::uint32_t kPitPiir = 0x0C;  // the same without the reset
inline constexpr std::uint32_t kPitPivMax = 0xFFFFFu;
inline constexpr std::uint32_t kPitEnable = 1u << 24;

// --- WDT, 0xFFFFFE40 (datasheet "Watchdog Timer (WDT)"): 12-bit counter at slow clock / 128 ----
inline constexpr std::uint32_t kWdt = 0xFFFFFE40u;
inline constexpr std::uint32_t kWdtCr = 0x00;  // KEY 0xA5 bits 31:24, WDRSTT bit 0
inline constexpr std::uint32_t kWdtMr = 0x04;  // write-once: WDV 11:0, WDRSTEN 13, WDDIS 15, WDD 27:16,
                                               // WDDBGHLT 28, WDIDLEHLT 29
inline constexpr std::uint32_t kWdtCrRestart = (0xA5u << 24) | 1u;
inline constexpr std::uint32_t kWdtMrRstEn = 1u << 13;
inline constexpr std::uint32_t kWdtMrDisable = 1u << 15;
inline constexpr std::uint32_t kWdtMrDbgHalt = 1u << 28;
inline constexpr std::uint32_t kWdtMrIdleHalt = 1u << 29;

// --- RTC, 0xFFFFFEB0 (datasheet "Real-time Clock (RTC)"): BCD time of day ------------------------
inline constexpr std::uint32_t kRtc = 0xFFFFFEB0u;
inline constexpr std::uint32_t kRtcMr = 0x04;      // HRMOD bit 0: 12-hour mode
inline constexpr std::uint32_t kRtcTimr = 0x08;    // SEC 6:0, MIN 14:8, HOUR 21:16, AMPM 22 (BCD)
inline constexpr std::uint32_t kRtcTimalr = 0x10;  // same fields + SECEN 7, MINEN 15, HOUREN 23
inline constexpr std::uint32_t kRtcSr = 0x18;      // ALARM bit 1
inline constexpr std::uint32_t kRtcSccr = 0x1C;    // ALRCLR bit 1
inline constexpr std::uint32_t kRtcIer = 0x20;     // ALREN bit 1
inline constexpr std::uint32_t kRtcIdr = 0x24;
inline constexpr std::uint32_t kRtcAlarm = 1u << 1;

// --- MPDDRC, 0xFFFFEA00 (datasheet "Multi-port DDR-SDRAM Controller (MPDDRC)") -------------------
inline constexpr std::uint32_t kMpddrc = 0xFFFFEA00u;
inline constexpr std::uint32_t kMpddrcLpr = 0x1C;  // LPCB bits 1:0 (1 = self-refresh)

// Memory map pieces for the MMU (BOARDS.md).
inline constexpr std::uint32_t kSramBase = 0x00300000u;
// --- GMAC, 0xF0028000 (BOARDS.md; datasheet "Gigabit Ethernet MAC (GMAC)"), peripheral id 34 --
inline constexpr std::uint32_t kGmac = 0xF0028000u;
inline constexpr std::uint32_t kIdGmac = 34;
inline constexpr std::uint32_t kPmcPcer1 = 0x100;  // peripheral clock enable, IDs 32..63
inline constexpr std::uint32_t kGmacUsrioRgmii = 1u << 0;  // GMAC_UR: RGMII (not GMII/MII)
// The PHY's MDIO address: 7 as on Microchip's SAMA5D3 Xplained (Linux at91-sama5d3_xplained.dts,
// ethernet-phy@7 under macb0); a board with its PHY strapped elsewhere changes this line.
inline constexpr std::uint8_t kGmacPhyAddress = 7;

inline constexpr std::uint32_t kPeripheralBase = 0xF0000000u;
inline constexpr std::uint32_t kPeripheralSize = 0x10000000u;

// A PIO line.
struct Pin {
  std::uint32_t controller;  // 0 = PIOA .. 4 = PIOE
  std::uint32_t line;        // 0..31
  constexpr std::uint32_t base() const { return kPioA + controller * kPioStride; }
  constexpr std::uint32_t mask() const { return 1u << line; }
  constexpr std::uint32_t id() const { return kIdPioA + controller; }
};

// Board bring-up pieces, called from lxg_board_early_init (board.cpp).
void dbgu_init(std::uint32_t mck_hz);
void dbgu_drain();                  // waits until the last character has left the shifter
std::uint32_t mck_hz();             // master clock from the PMC registers
std::uint32_t mck_hz_on_slow_clock();  // what MCK becomes when MCKR.CSS selects the slow clock
void pit_init(std::uint32_t mck_hz);
// Folds the PIT into the 64-bit clock; `ticks_at_slow_rate` of the ticks since the last fold
// were counted while MCK ran from the slow clock (standby).
void pit_fold(std::uint32_t ticks_at_slow_rate);
std::uint32_t pit_ticks_since_fold(std::uint32_t piir);
void power_init();

}  // namespace lxg::sama5d3
