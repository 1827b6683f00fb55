// Replaying a capture's Ethernet frames at the recorded pace (or faster, or at a fixed rate),
// for `lxguard replay`: the frames go one per UDP datagram into QEMU's `-netdev dgram`, which
// hands each to the emulated GEM as a frame from the wire (BOARDS.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lxg::tools {

struct ReplayFrame {
  std::vector<std::uint8_t> bytes;  // the whole Ethernet frame as captured
  std::uint64_t timestamp_ns = 0;
};

// Every Ethernet frame of a pcap or pcapng file, in file order. False with *error ("PATH:
// reason") when the file cannot be read, is not a capture, holds no frame, or ends inside a
// record; frames the capture snapped (cut short) are refused too, as the node would see them
// as broken packets that the lidar never sent.
bool load_capture_frames(const std::string& path, std::vector<ReplayFrame>* out, std::string* error);

struct ReplayPace {
  double speed = 1.0;            // > 0: the recorded intervals divided by this
  double rate_pps = 0;           // > 0: a fixed rate instead of the recorded intervals
  std::uint32_t loops = 1;       // the capture this many times, back to back
  std::uint64_t gap_after = 0;   // > 0: stop after this many frames sent...
  std::uint32_t gap_ms = 0;      // ...for this long, then go on (a lidar that falls silent)
};

// When to send each frame, in microseconds from the first: loops x frames entries. Between two
// loops the capture's mean interval. Timestamps that go backwards count as no interval.
std::vector<std::uint64_t> replay_schedule_us(const std::vector<ReplayFrame>& frames, const ReplayPace& pace);

}  // namespace lxg::tools
