// The Wi-Fi module's UART on the SAMA5D3 node: USART1 at 0xF0020000 (peripheral ID 13), TXD1 on
// PB29 and RXD1 on PB28, both peripheral function A (Linux sama5d3.dtsi, pinctrl_usart1;
// datasheet DS60001609 "Universal Synchronous Asynchronous Receiver Transmitter (USART)" and
// the PIO multiplexing table). The ESP32's UART0 (ESP-AT's command port: GPIO1 TX, GPIO3 RX
// on ESP32 modules) crosses over to it: ESP TX -> PB28, ESP RX <- PB29, 3.3 V levels, common
// ground. The ESP32's EN (reset) pin is not driven by this firmware: resets are AT+RST.
//
// Receive: DMA, not polling. The USART holds one received character, so a main loop busy for more
// than a character time (87 us at 115200 baud; a sweep's pipeline step takes 10-20 ms) lost bytes
// when RHR was polled. Now channel 0 of DMAC0 moves each character from RHR into a 2 KiB ring in
// the uncached DMA window as it arrives (boards/common/hdmac_rx.h: a circular chain of four
// 512-byte items, Stop On Done, read by DADDR), and read() copies what has accumulated. Sizing:
// the ring holds at least 3 x 512 + 1 = 1537 characters without loss, 133 ms at 115200 baud:
// 2.6 times a 50 ms main-loop step (576 characters), and a whole 1472-byte datagram's +IPD.
// A longer stall fills the ring; the DMA then stops rather than overwrite unread bytes, the ring
// counts an overrun and the USART's OVRE flag counts the characters lost meanwhile (rx_stats()).
// The ESP-AT driver sees the gap as a garbled or missing answer: the command times out and is
// retried, a cut +IPD payload fails the session's authentication; nothing is silent.
// Transmit stays polled (TXRDY): the driver writes what the USART takes and comes back.
//
// DMAC facts used here: DMAC0 at 0xFFFFE600, peripheral ID 30 (sama5d3.dtsi dma0, "clocks =
// <&pmc PMC_TYPE_PERIPHERAL 30>"); USART1's RX is DMAC0's hardware handshaking interface 6 with
// the peripheral on AHB-Lite interface 2 and memory on interface 0 (sama5d3.dtsi usart1: "dmas =
// <&dma0 2 AT91_DMA_CFG_PER_ID(5)>, <&dma0 2 (AT91_DMA_CFG_PER_ID(6) | AT91_DMA_CFG_FIFOCFG_ASAP)>;
// dma-names = "tx", "rx"", decoded by at_hdmac.c at_dma_xlate: per_if = cell & 0xff, mem_if =
// cell >> 16). Registers and bits: boards/common/hdmac_rx.h.
//
// Not run: there is no SAMA5D3 board here and QEMU has no SAMA5D3 model, so this file is built
// and symbol-checked only; the ring's logic is tested on the host against a fake DMAC
// (tests/test_hdmac_rx.cpp). Before trusting it on the board, check with a logic analyser or a
// loopback (ESP32 absent, TXD1 wired to RXD1) that a long burst arrives whole across a 100 ms
// busy loop, and that a 300 ms busy loop reports one overrun and resumes.
#include "boards/common/hdmac_rx.h"
#include "boards/common/mmu.h"
#include "boards/common/print.h"
#include "boards/common/wifi_uart.h"
#include "boards/sama5d3/sama5d3.h"

namespace lxg::fw {
namespace {

using sama5d3::reg;
constexpr std::uint32_t kUsart1 = 0xF0020000u;
constexpr std::uint32_t kIdUsart1 = 13;
constexpr std::uint32_t kUsCr = 0x00;    // RSTRX bit 2, RSTTX bit 3, RXEN bit 4, TXEN bit 6, RSTSTA bit 8
constexpr std::uint32_t kUsMr = 0x04;    // USART_MODE 3:0, USCLKS 5:4, CHRL 7:6, PAR 11:9, NBSTOP 13:12
constexpr std::uint32_t kUsCsr = 0x14;   // RXRDY bit 0, TXRDY bit 1, OVRE bit 5 (cleared by CR.RSTSTA)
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

// DMAC0 (sama5d3.dtsi dma0 and its clock; see the header comment).
constexpr std::uint32_t kDmac0 = 0xFFFFE600u;
constexpr std::uint32_t kIdDmac0 = 30;
constexpr std::uint32_t kRxChannel = 0;
constexpr std::uint32_t kRxHandshake = 6;  // USART1 RX
constexpr std::uint32_t kRxPeripheralIf = 2, kRxMemoryIf = 0;
constexpr std::uint32_t kCsrOvre = 1u << 5;
constexpr std::uint32_t kCrRstSta = 1u << 8;
constexpr std::size_t kRxSegments = 4;
constexpr std::uint32_t kRxSegmentBytes = 512;

// Written by the DMAC behind the CPU: in the uncached DMA window (mmu.h), as eth_gem.cpp's ring.
hdmac::Lli g_rx_lli[kRxSegments] LXG_DMA_BUFFER;
std::uint8_t g_rx_ring[kRxSegments * kRxSegmentBytes] LXG_DMA_BUFFER;
hdmac::RxRing g_rx;
WifiUartRxStats g_stats;

// Counts and clears the USART's receive overrun (characters lost while the DMA was stopped).
void take_overrun() {
  if ((reg(kUsart1 + kUsCsr) & kCsrOvre) == 0) return;
  ++g_stats.usart_overruns;
  reg(kUsart1 + kUsCr) = kCrRstSta;
}

// Before the channel restarts after an overrun: the character left in RHR is from the far side
// of the gap; reading it drops it and re-arms RXRDY, so the handshake starts from a clean edge.
void before_restart(void*) {
  take_overrun();
  if ((reg(kUsart1 + kUsCsr) & kCsrRxRdy) != 0) {
    const std::uint32_t stale = reg(kUsart1 + kUsRhr);  // the read is what drops it
    static_cast<void>(stale);
  }
}

class Usart1 final : public ByteStream {
 public:
  std::size_t read(MutableByteSpan buf) override {
    take_overrun();
    if (g_rx.initialised()) return g_rx.read(buf);
    // The channel did not start (init refused): the old polled path, which loses characters
    // under load; wifi_uart_init reported it and rx_stats().dma is false.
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
  reg(sama5d3::kPmc + sama5d3::kPmcPcer0) = (1u << kIdUsart1) | (1u << kIdDmac0);
  reg(kPioB + kPioAbcdsr1) = reg(kPioB + kPioAbcdsr1) & ~kPins;
  reg(kPioB + kPioAbcdsr2) = reg(kPioB + kPioAbcdsr2) & ~kPins;
  reg(kPioB + kPioPdr) = kPins;
  reg(kUsart1 + kUsCr) = kCrReset;
  reg(kUsart1 + kUsMr) = kMr8N1;
  reg(kUsart1 + kUsBrgr) = (sama5d3::mck_hz() + 8 * kBaud) / (16 * kBaud);  // rounded
  // The channel waits on the handshake before the receiver is enabled, so the first character
  // already goes to the ring.
  hdmac::RxRingParams p;
  p.regs = reinterpret_cast<volatile std::uint32_t*>(static_cast<std::uintptr_t>(kDmac0));
  p.channel = kRxChannel;
  p.source_address = kUsart1 + kUsRhr;
  p.handshake_id = kRxHandshake;
  p.peripheral_if = kRxPeripheralIf;
  p.memory_if = kRxMemoryIf;
  p.descriptors = g_rx_lli;
  p.segments = kRxSegments;
  p.ring = g_rx_ring;
  p.segment_bytes = kRxSegmentBytes;
  p.before_restart = before_restart;
  const Status s = g_rx.init(p);
  if (!s.is_ok()) {
    ++g_stats.dma_init_failures;
    print("wifi usart: ");
    print(s.reason());
    print("; receiving polled (characters lost under load)\n");
  }
  reg(kUsart1 + kUsCr) = kCrEnable;
}

WifiUartRxStats wifi_uart_rx_stats() {
  WifiUartRxStats out = g_stats;
  const hdmac::RxRingStats r = g_rx.stats();
  out.dma = g_rx.initialised();
  out.ring_overruns = r.overruns;
  out.bus_errors = r.bus_errors;
  return out;
}

ByteStream& wifi_uart() { return g_usart1; }

}  // namespace lxg::fw
