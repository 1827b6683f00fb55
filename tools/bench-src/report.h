// bench.json and the table `make bench` prints (keys: tools/bench-src/README.md).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lxg::bench {

using ojson = nlohmann::ordered_json;

// What tools/bench measured outside the host bench, one "KEY VALUE..." per line (README.md).
class Facts {
 public:
  bool load(const std::string& path);
  std::optional<std::string> text(const std::string& key) const;
  std::optional<double> number(const std::string& key) const;
  // Whitespace-separated numbers of a key ("arm.<dataset>.<stage>" lines).
  std::optional<std::vector<double>> numbers(const std::string& key) const;

 private:
  std::map<std::string, std::string> values_;
};

// Assumptions of the ARM projection and the targets.
inline constexpr double kClockMhz = 528.0;
inline constexpr double kAssumedCpi = 1.5;  // a Cortex-A5 with its caches on
inline constexpr double kTargetTotalInstructions = 3e6;
// The default mode's whole sweep (learned, range gate, filters, chain, message): issue 18.
inline constexpr double kTargetDefaultInstructions = 1.5e6;
inline constexpr double kTargetImageChainInstructions = 2e6;
inline constexpr double kTargetIngestInstructionsPerPacket = 12000;
inline constexpr double kTargetSpeedupVsOpenCv = 2.0;
// The sama5d3 image's static RAM (data + bss, stacks and the MMU table included): issue 16.
inline constexpr double kTargetStaticRamBytes = 1048576;    // 1 MiB
inline constexpr double kMoonshotStaticRamBytes = 524288;   // 512 KiB

// Adds "image_chain" (raster + detect) and "total" (pipeline + message) to a per-frame object.
template <typename Json>
void derive_totals(Json* per_frame) {
  Json& p = *per_frame;
  p["image_chain"] = p["raster"].template get<double>() + p["detect"].template get<double>();
  p["total"] = p["pipeline"].template get<double>() + p["message"].template get<double>();
}

// datasets: the {"name", "dataset"} objects bench-host run wrote, in column order.
ojson build_report(const std::vector<ojson>& datasets, const Facts& facts);
std::string format_table(const ojson& bench);

}  // namespace lxg::bench
