#include "boards/common/print.h"

#include "hal/console.h"

namespace lxg::fw {

void print(const char* text) { hal::console_print(text); }

void print_u64(std::uint64_t v) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  char out[20];
  for (int i = 0; i < n; ++i) out[i] = digits[n - 1 - i];
  hal::console_write(out, static_cast<std::size_t>(n));
}

void print_u32(std::uint32_t v) { print_u64(v); }

void print_i32(std::int32_t v) {
  if (v < 0) {
    print("-");
    // Negate in 64 bits: -INT32_MIN does not fit in 32.
    print_u64(static_cast<std::uint64_t>(-static_cast<std::int64_t>(v)));
  } else {
    print_u64(static_cast<std::uint64_t>(v));
  }
}

void print_hex32(std::uint32_t v) {
  static constexpr char kHex[] = "0123456789abcdef";
  char out[10] = {'0', 'x'};
  for (int i = 0; i < 8; ++i) out[2 + i] = kHex[(v >> (28 - 4 * i)) & 0xFu];
  hal::console_write(out, sizeof out);
}

bool SelfCheck::expect(bool ok, const char* name) {
  print("check ");
  print(name);
  print(ok ? ": ok\n" : ": FAIL\n");
  ++(ok ? passed_ : failed_);
  return ok;
}

}  // namespace lxg::fw
