// The Wi-Fi module's UART on the emulated board: Cadence UART1 at 0xE0001000 (Zynq-7000 TRM
// UG585 B.33, same registers as UART0), which QEMU's xilinx-zynq-a9 wires to its second
// -serial (BOARDS.md). Polled: QEMU holds incoming bytes in the chardev while the 64-byte RX
// FIFO is full, so a slow poll delays the module's answers but loses nothing here.
#include "boards/common/wifi_uart.h"
#include "boards/zynq-qemu/zynq.h"

namespace lxg::fw {
namespace {

using zynq::reg;
constexpr std::uint32_t kUart1 = 0xE0001000u;
constexpr std::uint32_t kSrRxEmpty = 1u << 1;

class Uart1 final : public ByteStream {
 public:
  std::size_t read(MutableByteSpan buf) override {
    std::size_t n = 0;
    while (n < buf.size() && (reg(kUart1 + zynq::kUartSr) & kSrRxEmpty) == 0)
      buf[n++] = static_cast<std::uint8_t>(reg(kUart1 + zynq::kUartFifo));
    return n;
  }
  std::size_t write(ByteSpan data) override {
    std::size_t n = 0;
    while (n < data.size() && (reg(kUart1 + zynq::kUartSr) & zynq::kUartSrTxFull) == 0) reg(kUart1 + zynq::kUartFifo) = data[n++];
    return n;
  }
};

Uart1 g_uart1;

}  // namespace

void wifi_uart_init() {
  // The emulator ignores the baud rate generator; a real Zynq would need BAUDGEN/BAUDDIV for
  // 115200 from its UART reference clock.
  reg(kUart1 + zynq::kUartMr) = zynq::kUartMr8N1;
  reg(kUart1 + zynq::kUartCr) = zynq::kUartCrEnable;
}

ByteStream& wifi_uart() { return g_uart1; }

}  // namespace lxg::fw
