// The Wi-Fi module's UART on the SAMA5D3 node: USART1 at 0xF0020000 (peripheral ID 13), TXD1 on
// PB29 and RXD1 on PB28, both peripheral function A (Linux sama5d3.dtsi, pinctrl_usart1;
// datasheet DS60001609 "Universal Synchronous Asynchronous Receiver Transmitter (USART)" and
// the PIO multiplexing table). The ESP32's UART0 (ESP-AT's command port: GPIO1 TX, GPIO3 RX
// on ESP32 modules) crosses over to it: ESP TX -> PB28, ESP RX <- PB29, 3.3 V levels, common
// ground. The ESP32's EN (reset) pin is not driven by this firmware: resets are AT+RST.
//
// Polled, byte by byte from the holding register. Known limit, not hidden: the USART holds one
// received character, so a main loop that does not poll within one character time (87 us at
// 115200 baud) loses bytes (counted by the driver as garbled lines and timeouts, never silent).
// The node needs the USART's receiver on a DMA channel or its RXRDY interrupt into a ring
// before it runs beside the pipeline; that is not done here and cannot be tested without the board.
#include "boards/common/wifi_uart.h"
#include "boards/sama5d3/sama5d3.h"

namespace lxg::fw {
namespace {

using sama5d3::reg;
constexpr std::uint32_t kUsart1 = 0xF0020000u;
constexpr std::uint32_t kIdUsart1 = 13;
constexpr std::uint32_t kUsCr = 0x00;    // RSTRX bit 2, RSTTX bit 3, RXEN bit 4, TXEN bit 6, RSTSTA bit 8
constexpr std::uint32_t kUsMr = 0x04;    // USART_MODE 3:0, USCLKS 5:4, CHRL 7:6, PAR 11:9, NBSTOP 13:12
constexpr std::uint32_t kUsCsr = 0x14;   // RXRDY bit 0, TXRDY bit 1, OVRE bit 5
constexpr std::uint32_t kUsRhr = 0x18;
constexpr std::uint32_t kUsThr = 0x1C;
constexpr std::uint32_t kUsBrgr = 0x20;  // CD 15:0: baud = MCK / (16 x CD)
constexpr std::uint32_t kCrReset = (1u << 2) | (1u << 3) | (1u << 8);
constexpr std::uint32_t kCrEnable = (1u << 4) | (1u << 6);
constexpr std::uint32_t kMr8N1 = (3u << 6) | (4u << 9);  // normal mode, MCK, 8 bits, no parity, 1 stop
constexpr std::uint32_t kCsrRxRdy = 1u << 0, kCsrTxRdy = 1u << 1;
constexpr std::uint32_t kBaud = 115200;
// PIOB: disable PIO control of PB28/PB29 and select peripheral A (ABCDSR1 = ABCDSR2 = 0).
constexpr std::uint32_t kPioB = sama5d3::kPioA + 1 * sama5d3::kPioStride;
constexpr std::uint32_t kPioPdr = 0x04, kPioAbcdsr1 = 0x70, kPioAbcdsr2 = 0x74;
constexpr std::uint32_t kPins = (1u << 28) | (1u << 29);

class Usart1 final : public ByteStream {
 public:
  std::size_t read(MutableByteSpan buf) override {
    std::size_t n = 0;
    while (n < buf.size() && (reg(kUsart1 + kUsCsr) & kCsrRxRdy) != 0)
      buf[n++] = static_cast<std::uint8_t>(reg(kUsart1 + kUsRhr));
    return n;
  }
  std::size_t write(ByteSpan data) override {
    std::size_t n = 0;
    while (n < data.size() && (reg(kUsart1 + kUsCsr) & kCsrTxRdy) != 0) reg(kUsart1 + kUsThr) = data[n++];
    return n;
  }
};

Usart1 g_usart1;

}  // namespace

void wifi_uart_init() {
  reg(sama5d3::kPmc + sama5d3::kPmcPcer0) = 1u << kIdUsart1;
  reg(kPioB + kPioAbcdsr1) = reg(kPioB + kPioAbcdsr1) & ~kPins;
  reg(kPioB + kPioAbcdsr2) = reg(kPioB + kPioAbcdsr2) & ~kPins;
  reg(kPioB + kPioPdr) = kPins;
  reg(kUsart1 + kUsCr) = kCrReset;
  reg(kUsart1 + kUsMr) = kMr8N1;
  reg(kUsart1 + kUsBrgr) = (sama5d3::mck_hz() + 8 * kBaud) / (16 * kBaud);  // rounded
  reg(kUsart1 + kUsCr) = kCrEnable;
}

ByteStream& wifi_uart() { return g_usart1; }

}  // namespace lxg::fw
