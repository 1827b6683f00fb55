// The node application on a real capture: its Ethernet frames fed at their capture times
// through the simulated HAL give, line for line, the sweep reports `lxguard run` prints for the
// same capture and config (the node's console prints the same bytes: report_line.h).
#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "hal/host/sim_hal.h"
#include "lxguard/app/node.h"
#include "lxguard/ingest/capture.h"
#include "tests/host/cli_helpers.h"
#include "tests/support/lidar_test_data.h"
#include "tests/support/node_world.h"
#include "tools/lib/config_json.h"

namespace {

lxg::Pipeline& pipeline() {
  static lxg::Pipeline p;
  return p;
}

std::vector<std::string> frame_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l))
    if (l.rfind("{\"frame\"", 0) == 0) out.push_back(l);
  return out;
}

// Boots a node with a bundle of `config_path` (no model: it calibrates as lxguard run does),
// asserts the approach input, then replays every frame of `capture` at its capture time and
// lets the lidar fall silent. With gap_after > 0 the lidar is silent for 1 s after that many
// frames (the node flushes the sweep it was collecting), then streams on. Returns the console.
std::string node_on_capture(const std::string& capture, const std::string& config_path,
                            std::size_t gap_after = 0) {
  lxgtest::BundleSpec spec;
  std::string error;
  REQUIRE(lxg::tools::load_config_file(config_path, &spec.config, &error));
  lxgtest::World w(pipeline());
  w.streaming = false;  // the capture is the lidar
  w.power_on(lxgtest::make_bundle(spec));
  w.set_approach(true);
  w.run_for(1000);  // standby -> warmup: the lidar is powered
  REQUIRE(w.node().mode() == lxg::NodeMode::kWarmup);

  const std::vector<std::uint8_t> file = lxgtest::read_file(capture);
  lxg::CaptureReader reader;
  REQUIRE(reader.open(lxg::ByteSpan(file.data(), file.size())).is_ok());
  lxg::CaptureRecord rec;
  bool first = true;
  std::uint64_t t0_ns = 0, start_us = 0;
  std::size_t frames = 0;
  while (reader.next(&rec).is_ok()) {
    if (first) {
      t0_ns = rec.timestamp_ns;
      start_us = w.now();
      first = false;
    }
    const std::uint64_t at = start_us + (rec.timestamp_ns - t0_ns) / 1000u;
    if (at > w.now()) hal::sim::advance_us(at - w.now());
    CHECK(hal::sim::inject_frame(rec.data) == hal::sim::InjectResult::kQueued);
    w.node().step();
    if (++frames == gap_after) {
      w.run_for(1000000);
      CHECK(w.node().fault() == lxg::FaultCode::kLidarSilent);
      start_us += 1000000;  // the rest of the capture, as recorded, after the silence
    }
  }
  CHECK(frames > 900);
  w.run_for(1000000);  // the capture ends: the lidar is silent, the last sweep is flushed
  CHECK(w.node().fault() == lxg::FaultCode::kLidarSilent);
  return hal::sim::console_output();
}

void same_as_lxguard_run(const std::string& capture, const std::string& config, std::size_t gap_after = 0) {
  const auto node = frame_lines(node_on_capture(capture, config, gap_after));
  const std::string flush = gap_after ? " --flush-after " + std::to_string(gap_after) : "";
  const auto run = lxg::test::run(lxg::test::kLxguard + " run --pcap " + capture + " --config " + config + flush);
  REQUIRE(run.status == 0);
  const auto host = frame_lines(run.out);
  REQUIRE(host.size() >= 10);
  CHECK(node.size() == host.size());
  for (std::size_t i = 0; i < node.size() && i < host.size(); ++i) {
    INFO("sweep " << i);
    CHECK(node[i] == host[i]);
  }
}

}  // namespace

TEST_CASE("node on a real capture: veloview frames through the HAL give lxguard run's sweep lines") {
  same_as_lxguard_run(lxgtest::kVeloview, "tests/data/calib/veloview.json");
}

TEST_CASE("node on a real capture: vlp16-go frames through the HAL give lxguard run's sweep lines") {
  same_as_lxguard_run(lxgtest::kGoPcap, "tests/data/calib/vlp16-go.json");
}

// lxguard run --flush-after N is what the node does when its lidar falls silent after N frames
// (the e2e suite replays vlp16-go into the emulated node so, and compares with it).
TEST_CASE("node on a real capture: a silence after 500 frames gives lxguard run --flush-after 500's lines") {
  same_as_lxguard_run(lxgtest::kGoPcap, "tests/data/calib/vlp16-go.json", 500);
  const auto plain = frame_lines(lxg::test::run(lxg::test::kLxguard + " run --pcap " + lxgtest::kGoPcap +
                                                " --config tests/data/calib/vlp16-go.json").out);
  const auto split = frame_lines(lxg::test::run(lxg::test::kLxguard + " run --pcap " + lxgtest::kGoPcap +
                                                " --config tests/data/calib/vlp16-go.json --flush-after 500").out);
  CHECK(split.size() == plain.size() + 1);  // the sweep the silence cut is two
}
