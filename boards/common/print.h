// Console formatting for the firmware without printf (which would pull in newlib's stdio,
// its buffers and malloc). Every function writes through hal::console_write.
#pragma once

#include <cstdint>

namespace lxg::fw {

void print(const char* text);
void print_u32(std::uint32_t v);
void print_u64(std::uint64_t v);
void print_i32(std::int32_t v);
void print_hex32(std::uint32_t v);  // "0x" and 8 hex digits

// Counts pass/fail of named checks and prints one line each ("check NAME: ok" / "FAIL").
class SelfCheck {
 public:
  bool expect(bool ok, const char* name);
  std::uint32_t passed() const { return passed_; }
  std::uint32_t failed() const { return failed_; }

 private:
  std::uint32_t passed_ = 0;
  std::uint32_t failed_ = 0;
};

}  // namespace lxg::fw
