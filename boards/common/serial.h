// Shared by the boards' polled UART consoles: hal::console_write's "\n" -> "\r\n" rule.
#pragma once

#include <cstddef>

namespace lxg::fw {

// Sends `len` bytes through `put(char)`, a CR before each LF so serial terminals start lines.
template <typename Put>
void write_crlf(const char* text, std::size_t len, Put put) {
  for (std::size_t i = 0; i < len; ++i) {
    if (text[i] == '\n') put('\r');
    put(text[i]);
  }
}

}  // namespace lxg::fw
