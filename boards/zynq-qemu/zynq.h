// Registers of the QEMU 7.2 `xilinx-zynq-a9` machine that the zynq-qemu board uses.
// Addresses from BOARDS.md (checked against QEMU's hw/arm/xilinx_zynq.c); register layouts
// from the Zynq-7000 TRM (UG585) appendix B and the Cortex-A9 MPCore TRM, as cited per use.
#pragma once

#include <cstdint>

namespace lxg::zynq {

inline volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(static_cast<std::uintptr_t>(address));
}

// Cadence UART0 (BOARDS.md; UG585 B.33 "UART Controller").
inline constexpr std::uint32_t kUart0 = 0xE0000000u;
inline constexpr std::uint32_t kUartCr = 0x00;    // control: RXEN bit 2, TXEN bit 4
inline constexpr std::uint32_t kUartMr = 0x04;    // mode: PAR bits 5:3 = 0b100 no parity, 8 data, 1 stop
inline constexpr std::uint32_t kUartSr = 0x2C;    // channel status: TXFULL bit 4
inline constexpr std::uint32_t kUartFifo = 0x30;  // TX/RX FIFO
inline constexpr std::uint32_t kUartCrEnable = 0x14;  // RXEN | TXEN (BOARDS.md)
inline constexpr std::uint32_t kUartMr8N1 = 0x20;
inline constexpr std::uint32_t kUartSrTxFull = 1u << 4;

// Cortex-A9 private timer (BOARDS.md: 0xF8F00600; Cortex-A9 MPCore TRM 4.1, "Private timer and
// watchdog registers"): a 32-bit down-counter.
inline constexpr std::uint32_t kPrivateTimer = 0xF8F00600u;
inline constexpr std::uint32_t kTimerLoad = 0x00;
inline constexpr std::uint32_t kTimerCounter = 0x04;
inline constexpr std::uint32_t kTimerControl = 0x08;  // enable bit 0, auto-reload bit 1, prescaler 15:8
inline constexpr std::uint32_t kTimerEnable = 1u << 0;
inline constexpr std::uint32_t kTimerAutoReload = 1u << 1;
// QEMU clocks the timer at 10 ns x (prescaler + 1) per tick (hw/timer/arm_mptimer.c,
// timerblock_scale), so prescaler 99 gives 1 tick per microsecond. A real Zynq runs it from
// CPU_3x2x (333 MHz) instead: this board is the emulator, not the silicon.
inline constexpr std::uint32_t kTimerPrescalerFor1MHz = 99;

// GEM0, the Cadence GEM that QEMU's machine wires to the first -net nic (BOARDS.md; UG585
// B.18). Its PHY answers at MDIO address 7 (BOARDS.md). MDC is divided from cpu_1x, 111 MHz on
// the Zynq's usual 666 MHz CPU clock (UG585 16.2.6), QEMU has no MDC timing.
inline constexpr std::uint32_t kGem0 = 0xE000B000u;
inline constexpr std::uint8_t kGem0PhyAddress = 7;
inline constexpr std::uint32_t kCpu1xHz = 111'111'111u;

// Peripheral space mapped as Device (UART, GEM, SLCR, MPCore private region, OCM).
inline constexpr std::uint32_t kPeripheralBase = 0xE0000000u;
inline constexpr std::uint32_t kPeripheralSize = 0x20000000u;

// Board bring-up pieces (uart.cpp, timer.cpp), called from lxg_board_early_init.
void uart_init();
void timer_init();
bool timer_running();  // the timer holds the configuration timer_init wrote

}  // namespace lxg::zynq
