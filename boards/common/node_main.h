// The node application on the boards: after the power-on self-test, the portable state machine
// (lxguard/app/node.h) over the board's HAL, in a loop until the board says the run is over
// (never on the SAMA5D3). Returns the board's count of failed checks of the run.
#pragma once

#include <cstdint>

namespace lxg {
class Pipeline;
}

namespace lxg::fw {

std::uint32_t run_node_application(Pipeline& pipeline);

}  // namespace lxg::fw
