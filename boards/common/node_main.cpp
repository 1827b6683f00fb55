#include "boards/common/node_main.h"

#include "boards/common/board.h"
#include "boards/common/print.h"
#include "lxguard/app/node.h"

extern "C" char __svc_stack_bottom[], __svc_stack_top[];

namespace lxg::fw {

std::uint32_t run_node_application(Pipeline& pipeline) {
  static Node node(pipeline);  // static: its console line buffer alone is 16 KB
  node.boot(board_node_params());
  while (!board_node_run_over(node)) node.step();
  const std::uint32_t failed = board_node_run_report(node);
  const auto* p = reinterpret_cast<const std::uint32_t*>(__svc_stack_bottom);
  const auto* top = reinterpret_cast<const std::uint32_t*>(__svc_stack_top);
  while (p < top && *p == 0x5AA5F00Du) ++p;  // STACK_PAINT in startup.S
  print("app stack: ");
  print_u32(static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(top) - reinterpret_cast<std::uintptr_t>(p)));
  print(" of ");
  print_u32(static_cast<std::uint32_t>(__svc_stack_top - __svc_stack_bottom));
  print(" SVC stack bytes used, self-checks and node run\n");
  return failed;
}

}  // namespace lxg::fw
