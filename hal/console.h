// Text console for logs and the boot banner: the SAMA5D3 DBGU (115200 8N1, the serial port
// AT91Bootstrap also prints on), the Zynq UART0 under QEMU (captured by the boot test), or a
// captured string in the host simulation.
//
// Blocking and polled: console_write returns once every byte is in the UART's transmit FIFO,
// which at 115200 baud costs ~87 us per byte. Keep logging out of the per-frame hot path.
//
// Threading: may be called from fault handlers (it takes no locks and allocates nothing), but
// it is not reentrant: output from an interrupt that preempts a write interleaves with it.
#pragma once

#include <cstddef>
#include <cstring>

namespace hal {

// Writes `len` bytes of `text` (not necessarily NUL-terminated) as they are; "\n" is sent as
// "\r\n" on the serial boards so that terminals show lines. Never fails.
void console_write(const char* text, std::size_t len);

// Writes a NUL-terminated string.
inline void console_print(const char* text) { console_write(text, std::strlen(text)); }

}  // namespace hal
