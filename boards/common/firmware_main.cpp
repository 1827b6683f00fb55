// The firmware's main for both boards: the banner, then self-checks of the startup, the MMU,
// the FPU and the portable core as built by arm-none-eabi for this board, then one run of the
// whole pipeline on a synthetic stream (pipeline_check.h), then the SVC stack's high-water mark
// (the stack is painted at reset, startup.S), then, when every check passed, the node
// application (node_main.h), which runs until the board says the run is over: never on the
// SAMA5D3; on zynq-qemu once its emulated crossing played out (boards/zynq-qemu/crossing.cpp).
// Returns the number of failed checks (self-test and run), which the board's exit reports
// (zynq-qemu: as QEMU's exit status, read by tools/qemu-boot-test). A failed self-test never
// starts the application: the node stays silent, which the train treats as an alarm.
#include <cstdint>
#include <cstring>

#include "boards/common/board.h"
#include "boards/common/mmu.h"
#include "boards/common/node_main.h"
#include "boards/common/pipeline_check.h"
#include "boards/common/print.h"
#include "boards/common/stacks.h"
#include "hal/clock.h"
#include "lxguard/base/fixed.h"
#include "lxguard/base/static_vector.h"
#include "lxguard/base/status.h"
#include "lxguard/app/pipeline.h"
#include "lxguard/base/version.h"

extern "C" char __bss_start[], __bss_end[];
extern "C" char __dma_start[], __dma_end[], __svc_guard_start[], __svc_guard_end[];
extern "C" char __svc_stack_bottom[], __svc_stack_top[];

namespace {

// Startup probes: one initialised datum, one zero-initialised array, one object with a
// constructor that runs from .init_array (not constinit: that is the point).
std::uint32_t g_data_probe = 0xC0FFEE11u;
std::uint32_t g_bss_probe[16];
struct CtorProbe {
  CtorProbe() : value(0x600DF00Du) {}
  volatile std::uint32_t value;
};
CtorProbe g_ctor_probe;

lxg::Pipeline g_pipeline;  // the node's (several MB): the self-test runs it first

bool bss_probe_ok() {
  const auto p = reinterpret_cast<std::uintptr_t>(g_bss_probe);
  if (p < reinterpret_cast<std::uintptr_t>(__bss_start) || p + sizeof g_bss_probe > reinterpret_cast<std::uintptr_t>(__bss_end))
    return false;
  for (std::uint32_t v : g_bss_probe)
    if (v != 0) return false;
  return true;
}

bool mmu_identity_ok() {
  std::uint32_t pa = 0;
  const auto va = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&g_data_probe));
  return lxg::arm::mmu_translate(va, &pa) && pa == va;
}

bool mmu_null_page_unmapped() {
  std::uint32_t pa = 0;
  return !lxg::arm::mmu_translate(0, &pa) && !lxg::arm::mmu_translate(0xFFCu, &pa);
}

// The DMA window is mapped in 4 KiB pages (second-level tables, mmu.cpp): each of its pages and
// the RAM pages on either side of it (cached, in the same sections) translate to themselves.
bool mmu_dma_window_ok() {
  const auto start = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__dma_start));
  const auto end = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__dma_end));
  if (start >= end || (start | end) & (lxg::arm::kPageBytes - 1u)) return false;
  for (std::uint32_t va = start - lxg::arm::kPageBytes; va <= end; va += lxg::arm::kPageBytes) {
    std::uint32_t pa = 0;
    if (!lxg::arm::mmu_translate(va + 4u, &pa) || pa != va + 4u) return false;
  }
  return true;
}

// The guard page below the SVC stack aborts any access (an overflow is a reported fault); the
// stack's first word above it is mapped.
bool mmu_stack_guard_ok() {
  const auto start = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__svc_guard_start));
  const auto end = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__svc_guard_end));
  std::uint32_t pa = 0;
  return end > start && !lxg::arm::mmu_translate(start, &pa) && !lxg::arm::mmu_translate(end - 4u, &pa) &&
         lxg::arm::mmu_translate(end, &pa) && pa == end;
}

#if defined(LXG_FW_FAULT_INJECTION)
// Recursion that outgrows the SVC stack (the bound only keeps -Winfinite-recursion quiet).
__attribute__((noinline)) std::uint32_t overflow_stack(std::uint32_t depth) {
  volatile std::uint8_t frame[256];
  frame[0] = static_cast<std::uint8_t>(depth);
  if (depth > 1000000u) return frame[0];
  return overflow_stack(depth + 1) + frame[0];
}
#endif

// Volatile inputs keep the compiler from folding the arithmetic: these run on the target FPU.
bool fpu_ok() {
  volatile double a = 1.5, b = 2.25, c = -0.125;
  volatile float f = 3.0f;
  const double product = a * b;       // 3.375, exact
  const double quotient = a / b;      // 2/3
  const double fused = a * b + c;     // would be a vfma without -ffp-contract=off (zynq-qemu)
  const float sq = f * f;
  return product == 3.375 && quotient > 0.6666666666 && quotient < 0.6666666667 && fused == 3.25 &&
         sq == 9.0f && static_cast<std::int32_t>(a * -4.0) == -6;
}

bool fixed_ok() {
  volatile std::int32_t minus5 = -5, big = 40000;
  volatile std::int16_t most_negative = -32768;
  return lxg::round_shift(static_cast<std::int32_t>(minus5), 1) == -2 &&  // floor(-4 / 2)
         lxg::round_shift(static_cast<std::int32_t>(big), 4) == 2500 &&
         lxg::saturate_cast<std::int16_t>(static_cast<std::int32_t>(big)) == 32767 &&
         lxg::saturate_cast<std::uint8_t>(static_cast<std::int32_t>(minus5)) == 0 &&
         lxg::mul_q15(most_negative, most_negative) == 32767;
}

bool static_vector_ok() {
  lxg::StaticVector<std::uint16_t, 3> v;
  for (std::uint16_t i = 1; i <= 3; ++i)
    if (!v.push_back(i).is_ok()) return false;
  const lxg::Status full = v.push_back(4);
  return full.code() == lxg::StatusCode::kResourceExhausted && v.size() == 3 && v.dropped() == 1 && v.back() == 3;
}

bool status_ok() {
  const lxg::Status s(lxg::StatusCode::kMalformed, "fw: probe");
  const lxg::Result<int> r(s);
  return !s.is_ok() && !r.is_ok() && r.status().code() == lxg::StatusCode::kMalformed &&
         lxg::Status().reason()[0] == 'o' && lxg::status_code_name(s.code())[0] == 'm';
}

bool clock_ok() {
  const std::uint64_t t0 = hal::clock_now_us();
  hal::clock_delay_us(2000);
  const std::uint64_t t1 = hal::clock_now_us();
  std::uint64_t last = t1;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t t = hal::clock_now_us();
    if (t < last) return false;
    last = t;
  }
  return t1 - t0 >= 2000 && t1 - t0 < 2'000'000;
}

}  // namespace

int main() {
  using namespace lxg::fw;
#if defined(LXG_FW_FAULT_INJECTION)
  const char* injection = board_test_injection();
  const auto inject = [injection](const char* mode) { return std::strcmp(injection, mode) == 0; };
#else
  constexpr auto inject = [](const char*) { return false; };
#endif
  if (!inject("no-banner")) {
    print("lxguard ");
    print(lxg::kVersion);
    print(" firmware, board ");
    print(board_name());
    print("\n");
  }
  if (inject("hang"))
    for (;;) {
    }
  if (inject("null-deref")) {
    volatile std::uintptr_t null_address = 0;  // volatile: a real load, not a compiler trap
    print_u32(*reinterpret_cast<volatile std::uint32_t*>(null_address));
  }

#if defined(LXG_FW_FAULT_INJECTION)
  if (inject("stack-overflow")) print_u32(overflow_stack(0));
#endif

  SelfCheck checks;
  if (inject("fail-check")) checks.expect(false, "test: injected failure");
  checks.expect(g_data_probe == 0xC0FFEE11u, "startup: .data initialised");
  checks.expect(bss_probe_ok(), "startup: .bss zeroed");
  checks.expect(g_ctor_probe.value == 0x600DF00Du, "startup: static constructors ran");
  checks.expect(mmu_identity_ok(), "mmu: RAM identity-mapped");
  checks.expect(mmu_null_page_unmapped(), "mmu: null page unmapped");
  checks.expect(mmu_dma_window_ok(), "mmu: DMA window mapped in pages");
  checks.expect(mmu_stack_guard_ok(), "mmu: SVC stack guard page unmapped");
  checks.expect(fpu_ok(), "fpu: double and float arithmetic");
  checks.expect(fixed_ok(), "core: fixed-point rounding and saturation");
  checks.expect(static_vector_ok(), "core: static_vector full policy");
  checks.expect(status_ok(), "core: status and result");
  checks.expect(clock_ok(), "clock: monotonic, delay waits");
  board_self_checks(checks);
  // Last, so that the stack high-water mark below includes the pipeline's deepest calls.
  pipeline_self_checks(checks, g_pipeline);

  print_svc_stack("", "");
  print_mode_stacks();
  print("self-check: ");
  print_u32(checks.passed());
  print(" passed, ");
  print_u32(checks.failed());
  print(" failed\n");
  if (checks.failed() != 0) return static_cast<int>(checks.failed());
  // The node application, which never returns on the real board.
  return static_cast<int>(run_node_application(g_pipeline));
}
