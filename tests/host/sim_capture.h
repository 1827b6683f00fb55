// A simulated capture for host tests, made once per test run with `lxguard sim` in the build
// folder (deterministic for its options, so every run gets the same bytes).
#pragma once

#include <catch2/catch.hpp>

#include <map>
#include <string>

#include "tests/host/cli_helpers.h"

namespace lxg::test {

struct SimCapture {
  std::string pcap, labels;
};

// `name` names the files; `sim_options` are lxguard sim's options other than --out.
inline const SimCapture& sim_capture(const std::string& name, const std::string& sim_options) {
  static std::map<std::string, SimCapture> made;
  auto it = made.find(name);
  if (it != made.end()) return it->second;
  const std::string prefix = std::string(LXG_BUILD_DIR) + "/test-sim-" + name;
  const Ran r = run(kLxguard + " sim " + sim_options + " --out " + prefix);
  INFO(r.out);
  REQUIRE(r.status == 0);
  return made[name] = SimCapture{prefix + ".pcap", prefix + ".labels.jsonl"};
}

// 60 sweeps of the busy crossing at 300 rpm, targets from the second second on.
inline const SimCapture& busy60() {
  return sim_capture("busy60", "--scenario busy --seed 3 --frames 60 --clear-s 1 --rpm 300");
}

}  // namespace lxg::test
