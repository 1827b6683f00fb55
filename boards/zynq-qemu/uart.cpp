// hal/console.h on the Cadence UART0, polled.
#include "boards/zynq-qemu/zynq.h"
#include "boards/common/serial.h"
#include "hal/console.h"

namespace lxg::zynq {

void uart_init() {
  reg(kUart0 + kUartMr) = kUartMr8N1;
  reg(kUart0 + kUartCr) = kUartCrEnable;
}

namespace {
void uart_put(char c) {
  while (reg(kUart0 + kUartSr) & kUartSrTxFull) {
  }
  reg(kUart0 + kUartFifo) = static_cast<std::uint8_t>(c);
}
}  // namespace

}  // namespace lxg::zynq

namespace hal {

void console_write(const char* text, std::size_t len) { lxg::fw::write_crlf(text, len, lxg::zynq::uart_put); }

}  // namespace hal
