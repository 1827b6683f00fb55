// The UART each board wires to its Wi-Fi module (an ESP32 running ESP-AT), as the portable
// ESP-AT driver's non-blocking byte stream. boards/common/esp_uplink.cpp builds hal/uplink.h on
// it; each board implements these two functions next to its other drivers:
//   zynq-qemu: UART1 (0xE0001000), QEMU's second -serial (boards/zynq-qemu/wifi_uart.cpp)
//   sama5d3:   USART1 (0xF0020000), TXD1 PB29 / RXD1 PB28, receive by DMA into a ring
//              (boards/sama5d3/wifi_usart.cpp, boards/common/hdmac_rx.h)
#pragma once

#include "lxguard/link/esp_at.h"

namespace lxg::fw {

// Configures the UART for the module: 115200 baud 8N1 (ESP-AT's default), receiver and
// transmitter on. Idempotent.
void wifi_uart_init();
// The stream; valid for the program's life. Not ISR-safe.
ByteStream& wifi_uart();

#if defined(LXG_BOARD_SAMA5D3)
// The SAMA5D3's receive path (USART1 into a DMA ring, wifi_usart.cpp): what it lost, for a
// status report. Counts since boot.
struct WifiUartRxStats {
  bool dma = false;                    // the ring runs (false: init failed, polled fallback)
  std::uint32_t ring_overruns = 0;     // the ring filled and the DMA stopped
  std::uint32_t usart_overruns = 0;    // USART OVRE seen: characters lost while it was stopped
  std::uint32_t bus_errors = 0;        // the DMAC stopped on an AHB error
  std::uint32_t dma_init_failures = 0;
};
WifiUartRxStats wifi_uart_rx_stats();
#endif

}  // namespace lxg::fw
