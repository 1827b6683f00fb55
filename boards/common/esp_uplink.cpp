// hal/uplink.h on the boards: the portable ESP-AT driver (lxguard/link/esp_at.h) over the
// board's Wi-Fi UART (wifi_uart.h), timed by hal::clock_now_us. One driver instance, static.
#include <cstring>

#include "boards/common/wifi_uart.h"
#include "hal/clock.h"
#include "hal/uplink.h"
#include "lxguard/link/esp_at.h"

namespace {
lxg::EspAt g_esp;  // ~12 KiB of queues, in .bss
static_assert(hal::kMaxUplinkBytes == lxg::kEspMaxDatagramBytes, "the HAL and the driver agree on the datagram size");
}  // namespace

namespace hal {

Status uplink_init(const UplinkSettings& settings) {
  lxg::EspAtConfig c;
  static_assert(sizeof c.ssid == sizeof settings.ssid && sizeof c.passphrase == sizeof settings.passphrase);
  std::memcpy(c.ssid, settings.ssid, sizeof c.ssid);
  std::memcpy(c.passphrase, settings.passphrase, sizeof c.passphrase);
  c.train_ip = settings.train_ip;
  c.train_port = settings.train_port;
  c.local_port = settings.local_port;
  Status st = lxg::validate(c);
  if (!st.is_ok()) return st;
  lxg::fw::wifi_uart_init();
  return g_esp.init(c, &lxg::fw::wifi_uart(), clock_now_us());
}

void uplink_poll() { g_esp.poll(clock_now_us()); }

Status uplink_send(ByteSpan message) { return g_esp.send(message); }

bool uplink_ready() { return g_esp.ready(); }

Status uplink_receive(MutableByteSpan buf, std::size_t* len) { return g_esp.receive(buf, len); }

lxg::LinkStatus uplink_status() { return g_esp.status(); }

}  // namespace hal
