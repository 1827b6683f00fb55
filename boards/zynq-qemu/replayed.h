// The zynq-qemu node fed a capture replayed into GEM0 (-append lidar=gem; tests/e2e/): the
// board's side of the run around the node application, in place of the emulated crossing's
// script (crossing.cpp), which drives the boot test and the qemu-node suite.
//
//   train-approach input  asserted for the whole run: a train is near while the capture plays,
//                         so the node leaves STANDBY at once and stays awake through a silence
//   the run               over once the lidar has been silent for 3 s of node time after it
//                         streamed ("replay-stop-ms=N" on the command line: N ms) (the replay ended; the node has reported it), or when no
//                         frame came within kFirstFrameTimeoutUs; without a valid bundle after
//                         kNoBundleRunUs
//   the report            "eth: rx_frames N, rx_overrun N, ..." (the driver's counters, which
//                         tests/e2e/compare-reports reads), the node's busy time per sweep, then
//                         the board's checks of the run ("app-check: N passed, N failed")
//
// Busy time per sweep: eth.cpp calls replay_receive_call() at every hal::eth_receive and
// replay_frame_received() when one returned a frame; the node time from a frame's return to the
// next receive call is the node's work on that frame (the Pipeline, and the sweep's report,
// alert and console line when the frame completed one). Summed per sweep completed by a frame,
// it leaves out the polling of an idle ring. Under QEMU's -icount shift=0 one microsecond of
// node time is exactly 1000 guest instructions, so this is the instructions the node spends per
// sweep, counted in place.
#pragma once

#include <cstdint>

namespace lxg {
class Node;
}

namespace lxg::fw {

// True when the command line picks GEM0 ("lidar=gem"); read once.
bool lidar_is_gem();

void replay_receive_call();
void replay_frame_received();

bool replay_run_over(const Node& node);
std::uint32_t replay_run_report(const Node& node);

}  // namespace lxg::fw
