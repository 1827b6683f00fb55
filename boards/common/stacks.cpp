#include "boards/common/stacks.h"

#include <cstddef>

#include "boards/common/print.h"

// linker/armv7a-sections.ld: the stacks lie back to back, each mode's above the previous one's top.
extern "C" char __svc_stack_bottom[], __svc_stack_top[], __irq_stack_top[], __fiq_stack_top[],
    __abt_stack_top[], __und_stack_top[], __sys_stack_top[];

namespace lxg::fw {
namespace {

constexpr std::uint32_t kStackPaint = 0x5AA5F00Du;  // STACK_PAINT in startup.S

std::uint32_t used_bytes(const char* bottom, const char* top) {
  const auto* p = reinterpret_cast<const std::uint32_t*>(bottom);
  const auto* end = reinterpret_cast<const std::uint32_t*>(top);
  while (p < end && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(end) - reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace

std::uint32_t svc_stack_used_bytes() { return used_bytes(__svc_stack_bottom, __svc_stack_top); }
std::uint32_t svc_stack_size_bytes() { return static_cast<std::uint32_t>(__svc_stack_top - __svc_stack_bottom); }

void print_svc_stack(const char* prefix, const char* suffix) {
  print(prefix);
  print("stack: ");
  print_u32(svc_stack_used_bytes());
  print(" of ");
  print_u32(svc_stack_size_bytes());
  print(" SVC stack bytes used");
  print(suffix);
  print("\n");
}

void print_mode_stacks() {
  struct ModeStack {
    const char* name;
    const char* bottom;
    const char* top;
  };
  const ModeStack stacks[] = {{"irq", __svc_stack_top, __irq_stack_top},
                              {"fiq", __irq_stack_top, __fiq_stack_top},
                              {"abt", __fiq_stack_top, __abt_stack_top},
                              {"und", __abt_stack_top, __und_stack_top},
                              {"sys", __und_stack_top, __sys_stack_top}};
  print("mode stacks: ");
  for (std::size_t i = 0; i < sizeof stacks / sizeof stacks[0]; ++i) {
    if (i > 0) print(", ");
    print(stacks[i].name);
    print(" ");
    print_u32(used_bytes(stacks[i].bottom, stacks[i].top));
    print(" of ");
    print_u32(static_cast<std::uint32_t>(stacks[i].top - stacks[i].bottom));
  }
  print(" bytes used\n");
}

}  // namespace lxg::fw
