// The node's receive path end to end, as the emulator test drives it until the node
// application's state machine (issue 13) takes over the main loop: Ethernet frames through
// hal::eth_* (the GEM driver on the boards) into lxg::Pipeline with the default config, one
// JSON line per sweep on the console, in the fields and order of `lxguard run` for the fields
// both print (frame, t_us, state, alarm, fault, objects: id, box_px, bbox_mm, centroid_mm,
// size_mm, velocity_mm_s, points), so a script can compare them with the host frame by frame.
//
// It stops when the stream has been silent for idle_stop_ms (node clock) after at least one
// frame: the sweep being collected is flushed (as `lxguard run` does at the end of a file), then
// one "eth: ..." line gives the driver's and the parser's counters.
//
// parse_eth_node_options reads "config-at=0xADDRESS" from the board's command line.
#pragma once

#include <cstdint>

namespace lxg::fw {

// Silence: when no frame has come for silence_fault_ms after at least one did, it prints
// "eth-node: FAULT lidar_silent: no frame for N ms (node clock)" once, and "eth-node: recovered:
// frames again after N ms" at the next frame. (The node application's state machine will report
// this as its FAULT state; this loop only proves the path sees the stream stop and resume.)
struct EthNodeOptions {
  std::uint32_t silence_fault_ms = 250;  // the VLP-16 sends every 1.33 ms: 250 ms is a dead lidar
  // Where a config blob (`lxguard config --blob`) was placed in RAM before boot (QEMU:
  // -device loader,file=BLOB,addr=...), or 0 for the default config. Until the site bundle
  // (issue 13) carries it, this is how a test gives the node the host's config.
  std::uint32_t config_blob_address = 0;
  std::uint32_t idle_stop_ms = 3000;
  std::uint32_t first_frame_timeout_ms = 120000;  // no frame at all: a failed run
};

EthNodeOptions parse_eth_node_options(const char* command_line);

// 0 after a stream ended by silence; 1 when eth_init or the pipeline's configuration failed or
// no frame came within first_frame_timeout_ms (the reason is printed).
int run_eth_node(const EthNodeOptions& options);

}  // namespace lxg::fw
