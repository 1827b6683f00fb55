#include "boards/common/node_main.h"

#include "boards/common/board.h"
#include "boards/common/print.h"
#include "boards/common/stacks.h"
#include "lxguard/app/node.h"

namespace lxg::fw {

std::uint32_t run_node_application(Pipeline& pipeline) {
  static Node node(pipeline);  // static: its console line buffer alone is 16 KB
  node.boot(board_node_params());
  while (!board_node_run_over(node)) node.step();
  const std::uint32_t failed = board_node_run_report(node);
  print_svc_stack("app ", ", self-checks and node run");
  print_mode_stacks();
  return failed;
}

}  // namespace lxg::fw
