// hal/console.h on the SAMA5D3 Debug Unit (datasheet "Debug Unit (DBGU)"), polled.
//
// AT91Bootstrap has already set up the DBGU pins (PB30/PB31, peripheral A) and 115200 8N1 for
// its own messages; the firmware keeps that configuration and only programs the baud rate if
// nobody did (BRGR.CD = 0, e.g. an image loaded over JTAG).
#include "boards/sama5d3/sama5d3.h"
#include "boards/common/serial.h"
#include "hal/console.h"

namespace lxg::sama5d3 {

void dbgu_init(std::uint32_t mck) {
  reg(kPmc + kPmcPcer0) = 1u << kIdDbgu;  // peripheral clock (harmless if already on)
  if ((reg(kDbgu + kDbguBrgr) & 0xFFFFu) == 0 && mck != 0) {
    constexpr std::uint32_t kBaud = 115200;
    reg(kDbgu + kDbguMr) = kDbguMrNoParity;
    reg(kDbgu + kDbguBrgr) = (mck + 8u * kBaud) / (16u * kBaud);  // rounded CD
  }
  reg(kDbgu + kDbguCr) = kDbguCrTxEn | kDbguCrRxEn;
}

void dbgu_drain() {
  while ((reg(kDbgu + kDbguSr) & kDbguSrTxEmpty) == 0) {
  }
}

namespace {
void dbgu_put(char c) {
  while ((reg(kDbgu + kDbguSr) & kDbguSrTxRdy) == 0) {
  }
  reg(kDbgu + kDbguThr) = static_cast<std::uint8_t>(c);
}
}  // namespace

}  // namespace lxg::sama5d3

namespace hal {

void console_write(const char* text, std::size_t len) { lxg::fw::write_crlf(text, len, lxg::sama5d3::dbgu_put); }

}  // namespace hal
