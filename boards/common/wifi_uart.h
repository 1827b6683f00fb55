// The UART each board wires to its Wi-Fi module (an ESP32 running ESP-AT), as the portable
// ESP-AT driver's non-blocking byte stream. boards/common/esp_uplink.cpp builds hal/uplink.h on
// it; each board implements these two functions next to its other drivers:
//   zynq-qemu: UART1 (0xE0001000), QEMU's second -serial (boards/zynq-qemu/wifi_uart.cpp)
//   sama5d3:   USART1 (0xF0020000), TXD1 PB29 / RXD1 PB28 (boards/sama5d3/wifi_usart.cpp)
#pragma once

#include "lxguard/link/esp_at.h"

namespace lxg::fw {

// Configures the UART for the module: 115200 baud 8N1 (ESP-AT's default), receiver and
// transmitter on. Idempotent.
void wifi_uart_init();
// The stream; valid for the program's life. Not ISR-safe.
ByteStream& wifi_uart();

}  // namespace lxg::fw
