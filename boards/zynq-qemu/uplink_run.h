// The emulated board's long uplink run (tests/firmware/test-uplink-e2e): "uplink-run=SECONDS" on
// QEMU's command line (-append) keeps a train near the crossing for SECONDS of the node's clock
// (crossing.cpp: the approach input up, the lidar streaming throughout), so that the node
// application monitors while `lxguard esp-sim` breaks its Wi-Fi link. Each second it prints the
// sweeps done, the time the link was down and its state ("uplink-run: t_s=..."), and at the end
// a summary and the checks of the run.
#pragma once

#include <cstdint>

namespace lxg {
class Node;
}

namespace lxg::fw {

class SelfCheck;

// SECONDS from the command line; 0 when the word is absent (the crossing's normal script).
std::uint32_t uplink_run_seconds();
// Called every main-loop iteration (board_node_run_over): the per-second lines; true at the end.
bool uplink_run_over(const Node& node);
// The summary and the run's checks into `checks`.
void uplink_run_report(const Node& node, SelfCheck& checks);

}  // namespace lxg::fw
