// A synthetic level crossing for `make bench`, used until (and beside) `lxguard sim`: a VLP-16
// at 600 rpm, strongest return, ray-cast against a few boxes on flat ground, written as a classic
// pcap of Ethernet/IPv4/UDP frames from 192.168.1.201 to port 2368 (what the default config
// expects).
//
// The scene, in the sensor frame (metres; the sensor 1.85 m above the road, so the road itself
// lies under the default CR floor at z = -1.7 and drops out, as in the paper): two rails along
// x across the whole CR, fence posts behind the track, a relay hut, barrier posts, scattered
// debris on the ground (a few points each) - about 500 CR points per frame - and, from frame 6
// on, up to three moving targets (up to ~1,100 CR points per frame with them): two pedestrians crossing the track in opposite
// directions and a car driving over the crossing. Frames 0..5 are empty, so the default
// background.frame (5) is a clean golden background. Deterministic (fixed seed).
#pragma once

#include <cstdint>
#include <vector>

namespace lxg::bench {

struct SynthOptions {
  int rotations = 40;                      // 600 rpm: 10 rotations per second
  std::uint32_t start_us = 1000000000u;    // lidar time of the first packet
  std::uint32_t seed = 7;
};

std::vector<std::uint8_t> synth_crossing_pcap(const SynthOptions& options);

}  // namespace lxg::bench
