// Named scenarios: who uses the crossing, when, how. Each builds a World on the level
// crossing of site.cpp from a seed (Stream::kScenario), for a capture of a given length.
//
// Every scenario keeps the CR free of targets for the first clear_s seconds (default 5 s), so
// the golden background frame (the paper's frame 5, or any of 1..23 at 600 rpm) is clean;
// targets then enter and leave the CR, some stop and go.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tools/lib/sim/simulator.h"

namespace lxg::sim {

struct ScenarioInfo {
  const char* name;
  const char* summary;
};
const std::vector<ScenarioInfo>& scenario_list();

// The world of scenario `name`; nullopt (and *error) for an unknown name.
std::optional<World> build_world(const std::string& name, std::uint64_t seed, double duration_s,
                                 double clear_s, std::string* error);

}  // namespace lxg::sim
